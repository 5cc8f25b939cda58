"""`Model.generate(area=, keys=)` (issue 24): the root stays inside the floor rectangle, the
dance passes through a key pose at its time, and bad staging raises errors naming the
argument."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import choreo
from tiny_data import write_wav

RATE = 22_050


@pytest.fixture(scope="module")
def model() -> choreo.Model:
    return choreo.Model.default()


@pytest.fixture
def clicks(tmp_path: Path) -> Path:
    """12 s of clicks at 120 bpm."""
    signal = np.zeros(12 * RATE, dtype=np.float32)
    for start in range(RATE // 2, len(signal) - 2000, RATE // 2):
        signal[start : start + 2000] = 0.8 * np.exp(-np.arange(2000) / 300.0) * np.sign(
            np.sin(np.arange(2000))
        )
    path = tmp_path / "clicks.wav"
    write_wav(path, signal, RATE)
    return path


def test_the_root_stays_inside_the_area(model: choreo.Model, clicks: Path) -> None:
    free = model.generate(clicks, seed=1).positions()[:, 0, :]
    assert np.abs(free[:, [0, 2]] - free[0, [0, 2]]).max() > 50.0
    root = model.generate(clicks, seed=1, area=(1, 1)).positions()[:, 0, :]
    offsets = np.abs(root[:, [0, 2]] - root[0, [0, 2]])
    assert offsets.max() <= 50.0


def test_a_key_pose_is_met_at_its_time(model: choreo.Model, clicks: Path) -> None:
    source = model.generate(clicks, seed=2)
    dance = model.generate(clicks, seed=0, keys=[(6.0, source, 40)])
    frame = round(6.0 * dance.fps)
    got, want = dance.quaternions[frame, 1:], source.quaternions[40, 1:]
    # Same rotations up to sign (every joint below the root; the root keeps its own heading).
    closeness = np.abs(np.sum(got * want, axis=1))
    assert closeness.min() > 0.9999
    before = model.generate(clicks, seed=0).quaternions[frame, 1:]
    assert np.abs(np.sum(before * want, axis=1)).min() < 0.999


def _facing(quaternion: np.ndarray) -> float:
    """Degrees about the up axis that a root rotation ``(x, y, z, w)`` faces, 0 facing +z:
    where it turns +z."""
    x, y, z, w = (float(v) for v in quaternion)
    return math.degrees(math.atan2(2 * (x * z + w * y), 1 - 2 * (x * x + y * y)))


def _wrapped(degrees: float) -> float:
    return (degrees + 180.0) % 360.0 - 180.0


def test_a_key_position_and_heading_are_met_at_its_time(
    model: choreo.Model, clicks: Path
) -> None:
    source = model.generate(clicks, seed=2)
    posed = model.generate(clicks, seed=0, keys=[(6.0, source, 40)])
    frame = round(6.0 * posed.fps)
    root = posed.positions()[:, 0, :]
    # Metres from where the dance starts (the skeleton's units are centimetres).
    there = (root[frame, [0, 2]] - root[0, [0, 2]]) / 100.0
    asked = (float(there[0]) + 0.3, float(there[1]) - 0.2)
    heading = _wrapped(_facing(posed.quaternions[frame, 0]) + 90.0)
    placed = model.generate(clicks, seed=0, keys=[(6.0, source, 40, asked, heading)])
    table = model.generate(
        clicks,
        seed=0,
        keys=[
            {"time": 6.0, "pose": source, "frame": 40, "position": list(asked), "heading": heading}
        ],
    )
    # The dict is the same key as the tuple.
    np.testing.assert_array_equal(placed.quaternions, table.quaternions)
    np.testing.assert_array_equal(placed.positions(), table.positions())
    root = placed.positions()[:, 0, :]
    got = (root[frame, [0, 2]] - root[0, [0, 2]]) / 100.0
    assert math.hypot(*(got - np.array(asked))) < 0.03, (got, asked)
    assert abs(_wrapped(_facing(placed.quaternions[frame, 0]) - heading)) < 3.0
    # Either may be left out: None keeps where the dance has the root, or its facing.
    facing_only = model.generate(clicks, seed=0, keys=[(6.0, source, 40, None, heading)])
    np.testing.assert_allclose(facing_only.positions()[:, 0, :], posed.positions()[:, 0, :])
    assert abs(_wrapped(_facing(facing_only.quaternions[frame, 0]) - heading)) < 3.0


def test_bad_staging_is_refused_naming_the_argument(
    model: choreo.Model, clicks: Path, two_joints: str, tmp_path: Path
) -> None:
    with pytest.raises(choreo.ModelInputError, match="area=.*one step"):
        model.generate(clicks, area=(0.1, 0.1))
    pose = model.generate(clicks)
    with pytest.raises(ValueError, match="keys.*past the song's end"):
        model.generate(clicks, keys=[(60.0, pose, 0)])
    with pytest.raises(ValueError, match="keys.*closer than one beat"):
        model.generate(clicks, keys=[(3.0, pose, 0), (3.1, pose, 1)])
    other = tmp_path / "other.bvh"
    other.write_text(two_joints)
    with pytest.raises(choreo.ModelInputError, match=r"keys\[0\].*another skeleton"):
        model.generate(clicks, keys=[(3.0, other, 0)])
    with pytest.raises(choreo.ModelInputError, match=r"keys\[0\].*past the file's end"):
        model.generate(clicks, keys=[(3.0, pose, 10_000)])
    with pytest.raises(choreo.ModelInputError, match=r"keys\[0\]: position"):
        model.generate(clicks, keys=[(3.0, pose, 0, (1.0,), None)])
    with pytest.raises(choreo.ModelInputError, match=r"keys\[0\]: heading"):
        model.generate(clicks, keys=[(3.0, pose, 0, None, float("nan"))])
    with pytest.raises(choreo.ModelInputError, match=r'keys\[0\]: unknown field "angle"'):
        model.generate(clicks, keys=[{"time": 3.0, "pose": pose, "angle": 90.0}])
    with pytest.raises(choreo.ModelInputError, match=r"keys\[1\]: pose must be given"):
        model.generate(clicks, keys=[(3.0, pose), {"time": 6.0}])
