"""``choreo.live``: a dance made while the song plays, as an iterator of frames: the same dance
as the CLI's ``choreo live SONG --simulate``, made as the song is heard, and its bad input."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest

import choreo
from conftest import choreo_cli
from tiny_data import write_wav

RATE = 22_050


@pytest.fixture
def clicks(tmp_path: Path) -> Path:
    """10 s of clicks at 120 bpm."""
    signal = np.zeros(10 * RATE, dtype=np.float32)
    for start in range(RATE // 2, len(signal) - 2000, RATE // 2):
        signal[start : start + 2000] = 0.8 * np.exp(-np.arange(2000) / 300.0)
    path = tmp_path / "clicks.wav"
    write_wav(path, signal, RATE)
    return path


def test_the_frames_are_the_cli_live_dance_made_as_the_song_is_heard(
    clicks: Path, tmp_path: Path
) -> None:
    dance = choreo.live(clicks, seed=2)
    assert dance.heard_s == 0.0
    first = next(dance)
    # The first frame is made from the first block heard, not from the whole song.
    assert 0.0 < dance.heard_s < 0.1
    frames = np.stack([first, *dance])
    assert frames.dtype == np.float64
    assert frames.shape == (10 * 26 + 1, len(dance.skeleton.channel_names))
    assert dance.heard_s == pytest.approx(10.0)
    assert 100 < dance.tempo_bpm < 140
    assert dance.fps == 26.0
    assert next(iter(dance), None) is None  # an iterator: used up
    written = tmp_path / "cli.bvh"
    subprocess.run(
        [str(choreo_cli()), "live", str(clicks), "--simulate", "--seed", "2", "-o", str(written)],
        check=True,
        capture_output=True,
    )
    cli = choreo.read_bvh(written)
    assert cli.channel_names == dance.skeleton.channel_names
    # The BVH text has 6 decimals.
    np.testing.assert_allclose(frames, cli.channel_values, atol=1e-5)
    # It dances: the root travels, and another seed is another dance.
    assert np.abs(frames[-1, :3] - frames[0, :3]).max() > 5.0
    other = np.stack(list(choreo.live(clicks, seed=3)))
    assert np.abs(other - frames).max() > 1.0


def test_bad_input_is_a_clear_error(clicks: Path, tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="metre"):
        choreo.live(clicks, metre=5)
    with pytest.raises(choreo.AudioFileNotFoundError, match="nothing.wav"):
        choreo.live(tmp_path / "nothing.wav")
    with pytest.raises(ValueError, match="path"):
        choreo.live(42)  # type: ignore[arg-type]
    with pytest.raises(choreo.ModelError):
        choreo.live(clicks, model=tmp_path)
