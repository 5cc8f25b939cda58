"""Motion.retarget as a user meets it: the shared Bandai-Namco dance put on the shared Mixamo
rig (given as a path or as a Motion), a joint map, and bad skeletons as ValueError."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import choreo
from conftest import data_dir

DANCE = "bvh/bandai-namco/dataset-1_dance-short_normal_001.bvh"
MIXAMO = "bvh/misc/freebvh.bvh"


def _angle_degrees(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    b = b / np.linalg.norm(b, axis=-1, keepdims=True)
    return np.degrees(np.arccos(np.clip((a * b).sum(axis=-1), -1.0, 1.0)))


def test_a_dance_on_the_mixamo_rig_keeps_its_limb_directions() -> None:
    data = data_dir()
    dance = choreo.read_bvh(data / DANCE)
    rig = choreo.read_bvh(data / MIXAMO)
    on_rig = dance.retarget(data / MIXAMO)
    assert on_rig.joint_names == rig.joint_names
    assert on_rig.frame_count == dance.frame_count
    assert on_rig.fps == pytest.approx(dance.fps)
    # A Motion works as the skeleton too, and gives the same dance.
    np.testing.assert_array_equal(dance.retarget(rig).channel_values, on_rig.channel_values)

    # The forearms point where the source's point (both skeletons are Y up, facing +Z).
    source, target = dance.positions(), on_rig.positions()
    s = [dance.joint_names.index(n) for n in ("LowerArm_L", "Hand_L")]
    t = [on_rig.joint_names.index(n) for n in ("mixamorig:LeftForeArm", "mixamorig:LeftHand")]
    errors = _angle_degrees(source[:, s[1]] - source[:, s[0]], target[:, t[1]] - target[:, t[0]])
    assert errors.mean() < 0.1, errors.mean()


def test_a_map_and_bad_skeletons() -> None:
    data = data_dir()
    dance = choreo.read_bvh(data / DANCE)
    text = (data / MIXAMO).read_text()
    renamed = choreo.Motion.from_bvh_string(text.replace("mixamorig:LeftFoot", "Pied_Gauche"))
    with pytest.raises(ValueError, match=r"the target skeleton has no joint for left foot \("):
        dance.retarget(renamed)
    on_renamed = dance.retarget(renamed, map={"Pied_Gauche": "Foot_L"})
    assert "Pied_Gauche" in on_renamed.joint_names
    with pytest.raises(ValueError, match='names source joint "Nope"'):
        dance.retarget(renamed, map={"Pied_Gauche": "Nope"})
    with pytest.raises(choreo.BvhFileNotFoundError):
        dance.retarget(Path("/nonexistent/rig.bvh"))
    with pytest.raises(TypeError, match="a choreo.Motion or the path"):
        dance.retarget(3)  # type: ignore[arg-type]
