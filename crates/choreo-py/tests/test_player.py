"""The notebook player (``Motion._repr_html_``) in a real browser: the figure is drawn and it
moves while the player plays."""

from __future__ import annotations

import io
import json
import os
import time
import wave
from pathlib import Path

import numpy as np
import pytest

import choreo
from browser import Browser, find_chromium

FIND_PLAYER = """(() => {
  const frame = document.querySelector('iframe');
  const page = frame && frame.contentDocument;
  return page && page.readyState === 'complete' && page.querySelector('.choreo-canvas') ? true : null;
})()"""

PLAYER = "document.querySelector('iframe').contentDocument"


def figure_pixels(png: bytes, colour: str) -> np.ndarray:
    """Mask of the pixels drawn in the figure's colour (anti-aliased edges included)."""
    from PIL import Image

    pixels = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    target = np.array([int(colour[i : i + 2], 16) for i in (1, 3, 5)])
    return np.abs(pixels - target).max(axis=-1) < 48


@pytest.fixture
def chromium() -> str:
    path = find_chromium()
    if path is None:
        message = "skipped: chromium not installed (apt-get install -y chromium)"
        if os.environ.get("CI") == "true":
            pytest.fail(message)
        pytest.skip(message)
    return path


def test_repr_html_plays_in_headless_chromium(data: Path, chromium: str, tmp_path: Path) -> None:
    pytest.importorskip("PIL")
    motion = choreo.read_bvh(data / "bvh" / "bandai-namco" / "dataset-1_dance-short_normal_001.bvh")
    page = motion._repr_html_()
    assert page.startswith("<iframe") and "http://" not in page and "https://" not in page
    path = tmp_path / "player.html"
    path.write_text(page, encoding="utf-8")

    with Browser(chromium) as browser:
        browser.open(path.as_uri())
        browser.wait_for(FIND_PLAYER)
        settings = json.loads(browser.evaluate(f"{PLAYER}.querySelector('.choreo-data').textContent"))
        colour = settings["figures"][0]["colour"]
        assert settings["figures"][0]["frames"] == motion.frame_count
        clip = browser.evaluate(f"""(() => {{
          const outer = document.querySelector('iframe').getBoundingClientRect();
          const inner = {PLAYER}.querySelector('.choreo-canvas').getBoundingClientRect();
          return {{x: outer.x + inner.x, y: outer.y + inner.y, width: inner.width, height: inner.height}};
        }})()""")
        assert clip["width"] >= 300 and clip["height"] >= 200

        browser.evaluate(f"{PLAYER}.querySelector('.choreo-play').click()")
        time.sleep(0.5)
        first = figure_pixels(browser.screenshot(clip), colour)
        time.sleep(1.5)
        second = figure_pixels(browser.screenshot(clip), colour)
        assert browser.evaluate(f"{PLAYER}.querySelector('.choreo-play').textContent") == "Pause"

    # A stick figure of 30-odd bones is some hundreds of pixels; the background and floor grid
    # are other colours.
    assert first.sum() > 200 and second.sum() > 200, (first.sum(), second.sum())
    # Two seconds of dance later the figure stands elsewhere.
    assert (first != second).sum() > 100, (first != second).sum()


def write_tone(path: Path, seconds: float = 1.0, sr: int = 8000) -> None:
    samples = (np.sin(2 * np.pi * 440 * np.arange(int(sr * seconds)) / sr) * 12000).astype("<i2")
    with wave.open(str(path), "wb") as file:
        file.setnchannels(1)
        file.setsampwidth(2)
        file.setframerate(sr)
        file.writeframes(samples.tobytes())


def test_to_html_embeds_the_song(two_joints: str, tmp_path: Path) -> None:
    motion = choreo.Motion.from_bvh_string(two_joints)
    song = tmp_path / "tone.wav"
    write_tone(song)
    page = motion.to_html(audio=song, width=320, height=240)
    assert page.startswith("<!DOCTYPE html>")
    assert 'width="320"' in page and 'height="240"' in page
    assert "<audio" in page and "data:audio/wav;base64," in page
    assert "<audio" not in motion.to_html()
    with pytest.raises(choreo.AudioFileNotFoundError):
        motion.to_html(audio=tmp_path / "missing.wav")


def test_show_outside_a_notebook_writes_and_opens_the_page(
    two_joints: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    opened: list[str] = []
    monkeypatch.setattr("webbrowser.open", lambda url: opened.append(url) or True)
    motion = choreo.Motion.from_bvh_string(two_joints)
    path = motion.show()
    try:
        assert path is not None and opened == ["file://" + path]
        assert Path(path).read_text(encoding="utf-8") == motion.to_html()
    finally:
        if path:
            os.unlink(path)
