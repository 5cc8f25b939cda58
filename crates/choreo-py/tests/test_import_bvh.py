"""choreo.import_bvh_pairs as a user meets it: the shared Mixamo dance beside a song becomes a
data set on the built-in model's skeleton (or another), at the frame rate asked for, with a
joint map for names the table does not know; bad options fail and write nothing."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import choreo
from conftest import data_dir
from tiny_data import SAMPLE_RATE, tone, write_wav

MIXAMO = "bvh/misc/freebvh.bvh"
# The built-in model's 17 joints (models/builtin/snapshots/builtin/skeleton.bvh).
LIBRARY_JOINTS = [
    "Hips", "Spine", "Neck", "RightShoulder", "RightArm", "RightForeArm", "RightHand",
    "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand", "RightUpLeg", "RightLeg",
    "RightFoot", "LeftUpLeg", "LeftLeg", "LeftFoot",
]  # fmt: skip


def _pairs(folder: Path, bvh_text: str) -> Path:
    """``folder/dance.bvh`` holding ``bvh_text`` beside a 4 s ``dance.wav``."""
    folder.mkdir()
    (folder / "dance.bvh").write_text(bvh_text)
    write_wav(folder / "dance.wav", tone(4 * SAMPLE_RATE, 220.0))
    return folder


def test_a_mixamo_dance_imports_onto_the_library_skeleton_at_the_rate_asked_for(
    tmp_path: Path,
) -> None:
    source = choreo.read_bvh(data_dir() / MIXAMO)
    pairs = _pairs(tmp_path / "pairs", (data_dir() / MIXAMO).read_text())
    rows = choreo.import_bvh_pairs(pairs, tmp_path / "data", fps=50.0)
    assert [row["name"] for row in rows] == ["dance"]
    row = rows[0]
    assert row["source_frames"] == source.frame_count
    assert row["source_fps"] == pytest.approx(source.fps)
    # 69 frames at 30 fps are 2.3 s: 115 frames at 50 fps.
    assert row["frames"] == round(source.frame_count / source.fps * 50.0) == 115
    assert row["split"] == "train" and row["style"] is None
    imported = choreo.read_bvh(tmp_path / "data" / "dance.bvh")
    assert imported.joint_names == LIBRARY_JOINTS
    assert imported.fps == pytest.approx(50.0)
    assert imported.frame_count == 115
    assert "dance.bvh" in (tmp_path / "data" / "dataset.toml").read_text()


def test_a_map_another_skeleton_and_bad_options(tmp_path: Path) -> None:
    text = (data_dir() / MIXAMO).read_text()
    pairs = _pairs(tmp_path / "pairs", text.replace("mixamorig:LeftFoot", "Pied_Gauche"))
    # Without a map nothing names the left foot; nothing is written.
    with pytest.raises(choreo.DatasetError, match="dance.bvh.*no joint for left foot"):
        choreo.import_bvh_pairs(pairs, tmp_path / "unmapped")
    assert not (tmp_path / "unmapped").exists()
    rows = choreo.import_bvh_pairs(pairs, tmp_path / "mapped", map={"LeftFoot": "Pied_Gauche"})
    # 69 frames at 1 / 0.0333333 fps are 2.29999 s: 57 frames at 25 fps.
    source = choreo.read_bvh(pairs / "dance.bvh")
    assert rows[0]["frames"] == round(source.frame_count / source.fps * 25.0) == 57

    # Onto the Mixamo rig itself (a Motion or a path), at the source's own rate (no
    # resampling): its own joints and frames, the legs' ratio 1.
    rig = choreo.read_bvh(data_dir() / MIXAMO)
    for skeleton in (rig, data_dir() / MIXAMO):
        out = tmp_path / f"onto-{type(skeleton).__name__}"
        rows = choreo.import_bvh_pairs(
            pairs, out, fps=source.fps, skeleton=skeleton, map={"mixamorig:LeftFoot": "Pied_Gauche"}
        )
        assert rows[0]["leg_ratio"] == pytest.approx(1.0)
        imported = choreo.read_bvh(out / "dance.bvh")
        assert imported.joint_names == rig.joint_names
        assert imported.frame_count == source.frame_count
    # The left shin points where the source's does, at every frame.
    s = [source.joint_names.index(n) for n in ("mixamorig:LeftLeg", "Pied_Gauche")]
    t = [imported.joint_names.index(n) for n in ("mixamorig:LeftLeg", "mixamorig:LeftFoot")]
    a = source.positions()[:, s[1]] - source.positions()[:, s[0]]
    b = imported.positions()[:, t[1]] - imported.positions()[:, t[0]]
    cosine = (a * b).sum(-1) / np.linalg.norm(a, axis=-1) / np.linalg.norm(b, axis=-1)
    assert np.degrees(np.arccos(np.clip(cosine, -1, 1))).mean() < 2.0

    with pytest.raises(choreo.DatasetError, match="invalid frame rate 0"):
        choreo.import_bvh_pairs(pairs, tmp_path / "zero", fps=0.0)
    with pytest.raises(choreo.DatasetError, match='names source joint "Nope"'):
        choreo.import_bvh_pairs(pairs, tmp_path / "nope", map={"LeftFoot": "Nope"})
    with pytest.raises(TypeError, match="a choreo.Motion or the path"):
        choreo.import_bvh_pairs(pairs, tmp_path / "three", skeleton=3)  # type: ignore[arg-type]
    for name in ("zero", "nope", "three"):
        assert not (tmp_path / name).exists()
