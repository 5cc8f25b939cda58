"""choreo.Motion as a user meets it: read, inspect, edit and write BVH files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import choreo
from conftest import data_dir, shared_bvh_files

# `None` stands for "no shared files": the test then skips (or fails in CI) with a message.
BVH_FILES = shared_bvh_files() or [None]


@pytest.mark.parametrize("path", BVH_FILES, ids=lambda path: path.name if path else "missing")
def test_read_write_read_keeps_every_shared_file(path: Path | None, tmp_path: Path) -> None:
    if path is None:
        data_dir()
    original = choreo.read_bvh(path)
    copy_path = tmp_path / "copy.bvh"
    original.write_bvh(copy_path)
    copy = choreo.read_bvh(copy_path)

    assert copy.joint_names == original.joint_names
    assert copy.parents == original.parents
    assert copy.channel_names == original.channel_names
    assert copy.frame_count == original.frame_count > 0
    assert copy.frame_time == pytest.approx(original.frame_time, rel=1e-12)
    # Six decimals are written: every value within half a unit of the sixth (ties and the
    # binary representation of the decimals add a little).
    np.testing.assert_allclose(copy.channel_values, original.channel_values, rtol=0, atol=6e-7)
    # The text form reads back to the same file.
    assert choreo.Motion.from_bvh_string(copy.to_bvh_string()).to_bvh_string() == copy.to_bvh_string()


def test_forward_kinematics_of_a_hand_written_file(two_joints: str) -> None:
    motion = choreo.Motion.from_bvh_string(two_joints)
    assert motion.joint_names == ["Hips", "Spine"]
    assert motion.parents == [-1, 0]
    assert motion.fps == pytest.approx(25.0)
    assert len(motion) == 2
    assert motion.duration == pytest.approx(0.08)

    positions = motion.positions()
    assert positions.shape == (2, 2, 3) and positions.dtype == np.float32
    # Rest pose: the spine one unit above the root offset; then the root turns 90 degrees
    # about Z and carries the spine to -X.
    np.testing.assert_allclose(positions[0], [[1, 2, 3], [1, 3, 3]], atol=1e-6)
    np.testing.assert_allclose(positions[1], [[1, 2, 3], [0, 2, 3]], atol=1e-6)

    quaternions = motion.quaternions
    assert quaternions.shape == (2, 2, 4) and quaternions.dtype == np.float32
    half = np.sqrt(0.5)
    np.testing.assert_allclose(quaternions[1, 0], [0, 0, half, half], atol=1e-6)
    np.testing.assert_allclose(quaternions[:, 1], [[0, 0, 0, 1], [0, 0, 0, 1]], atol=1e-6)


def test_quaternions_are_unit_and_hemisphere_continuous(data: Path) -> None:
    motion = choreo.read_bvh(data / "bvh" / "misc" / "cmu_01_01.bvh")
    quaternions = motion.quaternions.astype(np.float64)
    assert quaternions.shape == (motion.frame_count, len(motion.rotating_joints), 4)
    np.testing.assert_allclose(np.linalg.norm(quaternions, axis=-1), 1.0, atol=1e-6)
    assert (np.sum(quaternions[1:] * quaternions[:-1], axis=-1) >= 0).all()


def test_resample_center_and_reorder(data: Path) -> None:
    motion = choreo.read_bvh(data / "bvh" / "misc" / "cmu_01_01.bvh")
    assert motion.fps == pytest.approx(120, rel=1e-4)

    resampled = motion.resample(26)
    assert resampled.fps == pytest.approx(26)
    assert resampled.frame_count == round(motion.frame_count / 120 * 26)
    # Output frame 6 shows time 6/26 s, source frame 27.69: between frames 27 and 28.
    low, high = motion.positions()[27], motion.positions()[28]
    middle = resampled.positions()[6]
    assert np.all(np.minimum(low, high) - 1e-3 <= middle) and np.all(middle <= np.maximum(low, high) + 1e-3)

    centred = motion.center()
    position_columns = [n for n, name in enumerate(centred.channel_names) if "position" in name]
    assert position_columns and not centred.channel_values[:, position_columns].any()

    # A change of rotation order keeps the pose: world positions are the same.
    reordered = centred.reorder("xyz")
    for joint in reordered.rotating_joints:
        axes = [name.split(".")[1] for name in reordered.channel_names
                if name.startswith(joint + ".") and name.endswith("rotation")]
        assert axes == ["Xrotation", "Yrotation", "Zrotation"]
    np.testing.assert_allclose(reordered.positions(), centred.positions(), atol=1e-3)


def test_with_quaternions_rebuilds_the_pose(data: Path) -> None:
    motion = choreo.read_bvh(data / "bvh" / "misc" / "cmu_01_01.bvh").center()
    rebuilt = motion.with_quaternions(motion.quaternions.tolist(), order="ZXY")
    assert rebuilt.frame_count == motion.frame_count
    assert rebuilt.fps == pytest.approx(motion.fps)
    assert all(name.endswith(("Zrotation", "Xrotation", "Yrotation", "position"))
               for name in rebuilt.channel_names)
    np.testing.assert_allclose(rebuilt.positions(), motion.positions(), atol=1e-2)


def test_repr_names_frames_and_joints(two_joints: str) -> None:
    text = repr(choreo.Motion.from_bvh_string(two_joints))
    assert "2 frames" in text and "2 joints" in text and "25 fps" in text
