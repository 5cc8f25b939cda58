"""Careless and hostile input through Python: outputs that are FIFOs or devices, tampered
model directories, and audio arguments out of range. Each is an exception naming the input,
or works; none aborts, hangs or crashes the interpreter."""

from __future__ import annotations

import json
import math
import os
import shutil
import stat
import threading
import wave
from pathlib import Path

import numpy as np
import pytest

import choreo

BUILTIN_LIBRARY = Path(__file__).resolve().parents[3] / "models" / "builtin" / "choreography"


def builtin_copy(tmp_path: Path) -> Path:
    """A model directory holding a copy of the built-in choreography library."""
    model = tmp_path / "model"
    shutil.copytree(BUILTIN_LIBRARY, model / "choreography")
    return model


def click_song(path: Path, seconds: float = 6.0, sr: int = 22_050) -> Path:
    """Clicks at 120 bpm as a 16-bit WAV."""
    samples = np.zeros(int(seconds * sr), dtype=np.float32)
    for beat in range(int(seconds * 2)):
        start = beat * sr // 2
        n = np.arange(600)
        samples[start : start + 600] = 0.8 * np.sin(n * 0.35) * np.exp(-n / 120.0)
    with wave.open(str(path), "wb") as out:
        out.setnchannels(1)
        out.setsampwidth(2)
        out.setframerate(sr)
        out.writeframes((samples * 32767).astype("<i2").tobytes())
    return path


def test_write_bvh_streams_into_a_fifo(tmp_path: Path, two_joints: str) -> None:
    fifo = tmp_path / "dance.bvh"
    os.mkfifo(fifo)
    received: list[bytes] = []
    reader = threading.Thread(target=lambda: received.append(fifo.read_bytes()))
    reader.start()
    choreo.Motion.from_bvh_string(two_joints).write_bvh(fifo)
    # Checked before waiting: a FIFO replaced by a file would leave the reader waiting.
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    reader.join()
    assert received[0].startswith(b"HIERARCHY")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dance.bvh"]


def test_write_bvh_writes_into_a_character_device(tmp_path: Path, two_joints: str) -> None:
    device = tmp_path / "null"
    try:
        os.mknod(device, stat.S_IFCHR | 0o666, os.makedev(1, 3))
    except PermissionError:
        pytest.skip("mknod needs root")
    choreo.Motion.from_bvh_string(two_joints).write_bvh(device)
    assert stat.S_ISCHR(os.lstat(device).st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["null"]


def test_write_bvh_refuses_a_folder_naming_it(tmp_path: Path, two_joints: str) -> None:
    with pytest.raises(choreo.BvhError, match="a folder") as raised:
        choreo.Motion.from_bvh_string(two_joints).write_bvh(tmp_path)
    assert str(tmp_path) in str(raised.value)


@pytest.mark.parametrize("sr", [-1, 0, 2**40])
def test_beat_track_refuses_a_sample_rate_out_of_range_naming_sr(sr: int) -> None:
    for call in (
        lambda: choreo.beat_track(np.zeros(22_050), sr=sr),
        lambda: choreo.audio_features(np.zeros(22_050), sr=sr),
    ):
        with pytest.raises(ValueError, match=rf"sr = {sr}\b.*between 4000 and 384000 Hz"):
            call()


def test_beat_track_and_audio_features_refuse_nan_samples_alike() -> None:
    signal = np.zeros(22_050, dtype=np.float32)
    signal[100] = math.nan
    with pytest.raises(ValueError, match="y = a signal whose sample 100 is NaN"):
        choreo.beat_track(signal, sr=22_050)
    with pytest.raises(ValueError, match="path_or_array = a signal whose sample 100 is NaN"):
        choreo.audio_features(signal, sr=22_050)
    signal[100] = math.inf
    with pytest.raises(ValueError, match="sample 100 is inf"):
        choreo.beat_track(signal, sr=22_050)


def test_a_fifo_in_a_model_directory_is_refused_without_waiting(tmp_path: Path) -> None:
    model = builtin_copy(tmp_path)
    rotations = model / "choreography" / "rotations.npy"
    rotations.unlink()
    os.mkfifo(rotations)
    with pytest.raises(choreo.ModelError, match="not a regular file") as raised:
        choreo.Model.load(model)
    assert str(rotations) in str(raised.value)


def test_a_npy_header_declaring_4_gib_is_an_exception(tmp_path: Path) -> None:
    model = builtin_copy(tmp_path)
    rotations = model / "choreography" / "rotations.npy"
    rotations.write_bytes(b"\x93NUMPY\x03\x00\xff\xff\xff\xff{'descr': '<i2'")
    with pytest.raises(choreo.ModelError, match="4294967295") as raised:
        choreo.Model.load(model)
    assert str(rotations) in str(raised.value)


def test_a_library_of_dead_ends_dances_instead_of_an_internal_error(tmp_path: Path) -> None:
    model = builtin_copy(tmp_path)
    library = model / "choreography" / "library.json"
    content = json.loads(library.read_text())
    content["graph"]["edges"] = [[] for _ in content["graph"]["edges"]]
    library.write_text(json.dumps(content))
    dance = choreo.Model.load(model).generate(click_song(tmp_path / "clicks.wav"))
    assert dance.quaternions.shape[0] > 0
    assert np.isfinite(dance.quaternions).all()


def test_a_folder_without_a_model_names_both_generators(tmp_path: Path) -> None:
    with pytest.raises(choreo.ModelError) as raised:
        choreo.Model.load(tmp_path)
    message = str(raised.value)
    assert str(tmp_path) in message
    assert "library.json" in message and "MODEL" in message, message
