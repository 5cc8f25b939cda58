"""The audio functions against librosa, the reference the thesis used."""

from __future__ import annotations

import wave
from pathlib import Path

import numpy as np
import pytest

import choreo

librosa = pytest.importorskip("librosa")


def librosa_stft755(y: np.ndarray, sr: int = 16_000, fps: int = 26) -> np.ndarray:
    """Design §3 written with librosa: slice i starts at floor(i * sr / fps), is
    floor(sr / fps) samples long (zero-padded), and gives |stft(n_fft=300, hop=150)| flattened."""
    slice_len = sr // fps
    frames = -(-len(y) * fps // sr)
    padded = np.concatenate([y, np.zeros(slice_len, dtype=y.dtype)])
    rows = []
    for i in range(frames):
        start = i * sr // fps
        piece = padded[start : start + slice_len]
        rows.append(np.abs(librosa.stft(piece, n_fft=300, hop_length=150)).reshape(-1))
    return np.stack(rows)


def test_features_equal_librosa_on_a_shared_song(song: Path) -> None:
    y, sr = choreo.load_audio(song, sr=16_000)
    assert sr == 16_000 and y.dtype == np.float32 and y.ndim == 1
    assert 200 < len(y) / sr < 210  # the 204 s waltz

    features = choreo.audio_features(song)
    assert features.dtype == np.float32
    assert features.shape == (-(-len(y) * 26 // 16_000), 755)
    # From the file or from its samples: the same numbers.
    np.testing.assert_array_equal(features, choreo.audio_features(y))

    expected = librosa_stft755(y)
    relative = np.abs(features - expected).max() / np.abs(expected).max()
    assert relative < 1e-4, relative


def test_load_audio_mixes_and_resamples_like_librosa(tmp_path: Path) -> None:
    # A stereo 44.1 kHz WAV whose channels differ: mono is their mean, then 16 kHz.
    sr = 44_100
    t = np.arange(sr * 3) / sr
    left = 0.5 * np.sin(2 * np.pi * 440 * t)
    right = 0.3 * np.sin(2 * np.pi * 1234 * t)
    frames = (np.stack([left, right], axis=1) * 32767).round().astype("<i2")
    path = tmp_path / "stereo.wav"
    with wave.open(str(path), "wb") as file:
        file.setnchannels(2)
        file.setsampwidth(2)
        file.setframerate(sr)
        file.writeframes(frames.tobytes())

    ours, our_sr = choreo.load_audio(path, sr=16_000)
    theirs, _ = librosa.load(path, sr=16_000)
    assert our_sr == 16_000 and ours.shape == theirs.shape
    # Design §3: within 1e-3 relative RMS of librosa's soxr_hq resampler.
    rms = np.sqrt(np.mean((ours - theirs) ** 2)) / np.sqrt(np.mean(theirs**2))
    assert rms < 1e-3, rms


def test_load_audio_keeps_the_native_rate(song: Path) -> None:
    y, sr = choreo.load_audio(song, sr=None)
    assert sr == 44_100
    assert 200 < len(y) / sr < 210


def test_feature_parameters_change_the_shape() -> None:
    y = np.random.default_rng(1).standard_normal(22_050).astype(np.float32)
    features = choreo.audio_features(y, sr=22_050, fps=30, n_fft=512, hop_length=256)
    # floor(22050 / 30) = 735 samples per slice -> 1 + 735 // 256 = 3 STFT frames of 257 bins.
    assert features.shape == (30, 257 * 3)
    expected = np.abs(librosa.stft(y[735:1470], n_fft=512, hop_length=256)).reshape(-1)
    np.testing.assert_allclose(features[1], expected, rtol=0, atol=1e-4 * expected.max())


def test_time_stretch_equals_librosa() -> None:
    sr = 22_050
    t = np.arange(sr * 2) / sr
    y = (np.sin(2 * np.pi * 440 * t) * np.exp(-t)).astype(np.float32)
    for rate in (0.8, 1.25):
        ours = choreo.time_stretch(y, rate)
        theirs = librosa.effects.time_stretch(y, rate=rate)
        assert ours.shape == theirs.shape == (round(len(y) / rate),)
        assert np.abs(ours - theirs).max() / np.abs(theirs).max() < 1e-3


def test_beat_track_finds_the_clicks_and_librosas_tempo() -> None:
    sr = 22_050
    clicks = np.zeros(sr * 20, dtype=np.float32)
    clicks[:: sr // 2] = 1.0  # a click every 0.5 s: 120 BPM
    tempo, beats = choreo.beat_track(clicks, sr=sr)
    their_tempo, _ = librosa.beat.beat_track(y=clicks, sr=sr)
    # librosa's tempo is a whole autocorrelation lag (117.5 bpm here); ours is the beats' own.
    assert tempo == pytest.approx(float(np.atleast_1d(their_tempo)[0]), rel=0.05)
    assert tempo == pytest.approx(120.0, abs=0.5)
    assert beats.dtype == np.int64

    tempo_again, times = choreo.beat_track(clicks, sr=sr, units="time")
    assert tempo_again == tempo
    # The times lie between the analysis frames (placed on the onsets), each within half a
    # frame of its frame index.
    assert times.shape == beats.shape
    assert np.abs(times - beats * 512 / sr).max() <= 0.5 * 512 / sr + 1e-9
    # Every beat is a click (within 30 ms: the analysis frames are 23 ms apart).
    click_times = np.arange(0, 20, 0.5)
    assert len(times) >= 36
    assert np.abs(times[:, None] - click_times[None, :]).min(axis=1).max() < 0.03