"""The shipped type stubs match the real signatures (mypy's stubtest), and the docstrings
that ``help()`` shows carry their units and shapes."""

from __future__ import annotations

import subprocess
import sys

import pytest

import choreo


def test_stubs_match_the_module() -> None:
    pytest.importorskip("mypy")
    result = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "choreo"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stdout + result.stderr


def test_package_ships_its_stubs() -> None:
    from importlib.resources import files

    package = files("choreo")
    assert package.joinpath("py.typed").is_file()
    assert package.joinpath("__init__.pyi").is_file()


@pytest.mark.parametrize(
    "function, words",
    [
        (choreo.audio_features, ["Parameters", "sr : int", "Hz", "shape=(frames,", "float32"]),
        (choreo.load_audio, ["Returns", "shape=(n,)", "Hz"]),
        (choreo.time_stretch, ["rate : float", "faster"]),
        (choreo.beat_track, ["tempo : float", "beats per minute", "512 samples"]),
    ],
)
def test_docstrings_state_units_and_shapes(function, words: list[str]) -> None:
    text = function.__doc__ or ""
    for word in words:
        assert word in text, (function.__name__, word)
    # help() shows the real signature with its defaults, librosa style.
    assert function.__text_signature__ is not None
