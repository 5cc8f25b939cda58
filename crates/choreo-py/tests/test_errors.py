"""Each kind of bad input raises its own exception class, with a message that says what was
expected; a panic in the Rust core becomes an exception, not a crash."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import choreo


def test_exception_hierarchy() -> None:
    for error in (choreo.BvhError, choreo.AudioError, choreo.ModelError):
        assert issubclass(error, choreo.ChoreoError)
    assert issubclass(choreo.BvhFileNotFoundError, choreo.BvhError)
    assert issubclass(choreo.BvhFileNotFoundError, FileNotFoundError)
    assert issubclass(choreo.AudioFileNotFoundError, choreo.AudioError)
    assert issubclass(choreo.AudioFileNotFoundError, FileNotFoundError)
    assert issubclass(choreo.ModelFileNotFoundError, FileNotFoundError)


def test_data_set_errors_have_their_own_classes() -> None:
    assert issubclass(choreo.DatasetError, choreo.ModelError)
    assert issubclass(choreo.DatasetFileNotFoundError, choreo.DatasetError)
    assert issubclass(choreo.DatasetFileNotFoundError, FileNotFoundError)
    assert {"DatasetError", "DatasetFileNotFoundError"} <= set(choreo.__all__)


def test_missing_bvh_file(tmp_path: Path) -> None:
    missing = tmp_path / "missing.bvh"
    with pytest.raises(choreo.BvhFileNotFoundError) as raised:
        choreo.read_bvh(missing)
    assert isinstance(raised.value, FileNotFoundError)
    assert raised.value.filename == str(missing)
    assert raised.value.path == str(missing)


def test_malformed_bvh_text_names_the_line() -> None:
    text = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 zero\n}\n"
    with pytest.raises(choreo.BvhError) as raised:
        choreo.Motion.from_bvh_string(text)
    assert not isinstance(raised.value, FileNotFoundError)
    assert raised.value.line == 4
    assert raised.value.path is None
    assert "zero" in str(raised.value)


def test_malformed_bvh_file_names_the_file(tmp_path: Path, two_joints: str) -> None:
    path = tmp_path / "cut.bvh"
    # One value short in the last frame.
    path.write_text(two_joints.rstrip()[: -len(" 0")] + "\n")
    with pytest.raises(choreo.BvhError) as raised:
        choreo.read_bvh(path)
    assert raised.value.path == str(path)
    assert str(path) in str(raised.value)
    assert "Frames: 2" in str(raised.value)


def test_missing_audio_file(tmp_path: Path) -> None:
    missing = tmp_path / "song.mp3"
    for call in (choreo.load_audio, choreo.audio_features):
        with pytest.raises(choreo.AudioFileNotFoundError) as raised:
            call(missing)
        assert isinstance(raised.value, FileNotFoundError)
        assert raised.value.filename == str(missing)


def test_a_file_that_is_not_audio(tmp_path: Path) -> None:
    path = tmp_path / "song.mp3"
    path.write_text("this is text, not a song\n" * 20)
    with pytest.raises(choreo.AudioError) as raised:
        choreo.audio_features(path)
    assert not isinstance(raised.value, FileNotFoundError)
    assert str(path) in str(raised.value)


def test_wrong_array_shape() -> None:
    with pytest.raises(ValueError, match=r"expected an array of shape \(samples,\), got shape \(2, 100\)"):
        choreo.audio_features(np.zeros((2, 100)))
    with pytest.raises(ValueError, match="shape"):
        choreo.time_stretch(np.float32(1.0), 1.5)
    motion = choreo.Motion.from_bvh_string(
        "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
        "End Site\n{\nOFFSET 0 1 0\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n"
    )
    with pytest.raises(ValueError, match=r"\(frames, joints=1, 4\), got shape \(3, 2, 4\)"):
        motion.with_quaternions(np.zeros((3, 2, 4)))


def test_wrong_dtype() -> None:
    with pytest.raises(ValueError, match="complex128"):
        choreo.audio_features(np.zeros(1000, dtype=np.complex128))
    with pytest.raises(ValueError, match="real numbers"):
        choreo.time_stretch(np.array(["a", "b"]), 1.0)
    with pytest.raises(ValueError, match="real numbers"):
        choreo.beat_track(np.zeros(100, dtype=bool), sr=22050)


def test_integer_and_strided_input_is_converted() -> None:
    signal = (np.sin(np.arange(32_000) * 0.2) * 1000).astype(np.int16)
    as_float = signal.astype(np.float32)
    np.testing.assert_array_equal(choreo.audio_features(signal), choreo.audio_features(as_float))
    doubled = np.repeat(as_float, 2)[::2]
    assert not doubled.flags.c_contiguous
    np.testing.assert_array_equal(choreo.audio_features(doubled), choreo.audio_features(as_float))


def test_out_of_range_parameters_are_value_errors(two_joints: str) -> None:
    motion = choreo.Motion.from_bvh_string(two_joints)
    with pytest.raises(ValueError, match="frame rate"):
        motion.resample(0)
    with pytest.raises(ValueError, match="rotation order"):
        motion.reorder("XXY")
    with pytest.raises(ValueError, match="rate"):
        choreo.time_stretch(np.zeros(100), 0.0)
    with pytest.raises(ValueError, match="fps"):
        choreo.audio_features(np.zeros(100), fps=0)
    with pytest.raises(ValueError, match="units"):
        choreo.beat_track(np.zeros(100), units="beats")


def test_a_panic_in_the_core_is_an_exception() -> None:
    with pytest.raises(choreo.ChoreoError, match="internal error.*deliberate"):
        choreo._choreo._panic_for_tests("deliberate")
    # The interpreter is still fine.
    assert choreo.audio_features(np.zeros(16_000)).shape == (26, 755)


def test_a_broken_skeleton_in_a_model_directory_names_its_file_and_line(tmp_path: Path) -> None:
    """The model's skeleton.bvh is parsed when the model loads: its BVH error reaches Python
    with the real file and line, not an invented name."""
    import shutil

    builtin = Path(__file__).resolve().parents[3] / "models" / "builtin"
    model = tmp_path / "model"
    shutil.copytree(builtin / "snapshots" / "builtin", model / "snapshots" / "builtin")
    shutil.copy(builtin / "MODEL", model / "MODEL")
    skeleton = model / "snapshots" / "builtin" / "skeleton.bvh"
    lines = skeleton.read_text().splitlines(keepends=True)
    offset = next(i for i, line in enumerate(lines) if line.strip().startswith("OFFSET"))
    lines[offset] = "\tOFFSET 0.0 zero 0.0\n"
    skeleton.write_text("".join(lines))
    with pytest.raises(choreo.ModelError) as raised:
        choreo.Model.load(model, method="thesis")
    message = str(raised.value)
    assert f"{skeleton}:{offset + 1}:" in message
    assert raised.value.path == str(skeleton)
    assert raised.value.line == offset + 1
    # Its causes come along: the thesis network's error, then the BVH reader's, each naming
    # the file and line, as the `causes` list and as Python's own `__cause__` chain.
    place = f"{skeleton}:{offset + 1}:"
    assert len(raised.value.causes) >= 2, raised.value.causes
    assert all(place in cause for cause in raised.value.causes), raised.value.causes
    chained = []
    cause = raised.value.__cause__
    while cause is not None:
        assert isinstance(cause, choreo.ChoreoError)
        chained.append(str(cause))
        cause = cause.__cause__
    assert chained == raised.value.causes
