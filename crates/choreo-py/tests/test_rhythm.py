"""choreo.rhythm: beats, metre and downbeats of signals with a known rhythm."""

from __future__ import annotations

import wave

import numpy as np
import pytest

import choreo


def accented_clicks(sr: int, bpm: float, per_bar: int, seconds: float) -> tuple[np.ndarray, np.ndarray]:
    """Clicks on every beat, the first of every bar louder and with a low tone under it."""
    y = np.zeros(int(sr * seconds), dtype=np.float32)
    period = 60.0 / bpm
    times = np.arange(0.25, seconds - 0.5, period)
    rng = np.random.default_rng(1)
    for i, t in enumerate(times):
        start = int(t * sr)
        n = np.arange(1000)
        burst = rng.uniform(-1, 1, 1000) * np.exp(-n / 80)
        if i % per_bar == 0:
            tone = 0.8 * np.sin(2 * np.pi * 80 * np.arange(sr // 4) / sr) * np.exp(-np.arange(sr // 4) / (sr * 0.08))
            y[start : start + len(tone)] += tone
            y[start : start + 1000] += 0.9 * burst
        else:
            y[start : start + 1000] += 0.4 * burst
    return y, times[::per_bar]


@pytest.mark.parametrize("per_bar", [3, 4])
def test_metre_and_downbeats_of_accented_clicks(per_bar: int) -> None:
    sr = 22_050
    y, downbeats = accented_clicks(sr, 100.0, per_bar, 40.0)
    found = choreo.rhythm(y, sr=sr)
    assert found["tempo_bpm"] == pytest.approx(100.0, rel=0.02)
    assert found["beats_per_bar"] == per_bar
    assert found["time_signature"] == f"{per_bar}/4"
    assert found["beats"].dtype == np.float64
    # Every found downbeat is an accented click (within 30 ms), after the first 5 s.
    later = found["downbeats"][found["downbeats"] > 5.0]
    assert len(later) >= len(downbeats[downbeats > 5.0]) - 2
    assert np.abs(later[:, None] - downbeats[None, :]).min(axis=1).max() < 0.03
    assert 0.0 < found["metre_confidence"] < 1.0
    assert found["warnings"] == []


def test_a_file_gives_what_its_samples_give(tmp_path) -> None:
    sr = 22_050
    y, _ = accented_clicks(sr, 120.0, 4, 20.0)
    path = tmp_path / "clicks.wav"
    with wave.open(str(path), "wb") as out:
        out.setnchannels(1)
        out.setsampwidth(2)
        out.setframerate(sr)
        out.writeframes((np.clip(y, -1, 1) * 32767).astype("<i2").tobytes())
    from_file = choreo.rhythm(path)
    from_samples = choreo.rhythm(y, sr=sr)
    assert from_file["beats_per_bar"] == from_samples["beats_per_bar"] == 4
    np.testing.assert_allclose(from_file["beats"], from_samples["beats"], atol=0.03)


def test_silence_has_no_beat_and_says_so() -> None:
    with pytest.warns(UserWarning, match="no steady beat"):
        found = choreo.rhythm(np.zeros(22_050 * 5, dtype=np.float32), sr=22_050)
    assert found["tempo_bpm"] == 0.0
    assert len(found["beats"]) == 0 and len(found["downbeats"]) == 0
    assert found["warnings"]


def test_bad_input_is_a_value_error_naming_it() -> None:
    y = np.zeros(22_050, dtype=np.float32)
    y[100] = np.nan
    with pytest.raises(ValueError, match="y: sample 100 is NaN"):
        choreo.rhythm(y, sr=22_050)
    with pytest.raises(ValueError, match="sr"):
        choreo.rhythm(np.zeros(1000, dtype=np.float32), sr=10)
    with pytest.raises(choreo.AudioFileNotFoundError):
        choreo.rhythm("/does/not/exist.wav")
