"""Showing a player page: inline in a notebook, or in the web browser from a terminal."""

from __future__ import annotations

import html
import os
import tempfile
import webbrowser


def iframe(page: str, width: int, height: int) -> str:
    """``page`` inside an ``<iframe srcdoc>``, so that its style and script stay its own in a
    notebook (several players per notebook, no restyled notebook)."""
    # The page's own body padding (12 px) and controls (about 40 px) come around the canvas.
    return (
        f'<iframe srcdoc="{html.escape(page, quote=True)}" '
        f'width="{width + 30}" height="{height + 70}" '
        'style="border: none; max-width: 100%;" title="choreo dance"></iframe>'
    )


def show_page(page: str, width: int, height: int) -> str | None:
    """Displays the page inline under IPython; elsewhere writes it to a temporary file, opens
    it in the web browser and returns the file's path."""
    try:
        from IPython import get_ipython
        from IPython.display import HTML, display
    except ImportError:
        get_ipython = None
    if get_ipython is not None and get_ipython() is not None:
        # In a <div>: IPython warns about HTML that starts with <iframe>, but srcdoc is meant.
        display(HTML(f"<div>{iframe(page, width, height)}</div>"))
        return None
    descriptor, path = tempfile.mkstemp(prefix="choreo-dance-", suffix=".html")
    with os.fdopen(descriptor, "w", encoding="utf-8") as file:
        file.write(page)
    webbrowser.open("file://" + path)
    return path
