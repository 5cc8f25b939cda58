"""Motion.write_gltf as a user meets it: a .glb or .gltf with the skeleton as a skin, one
animation keyed at every frame and a skinned body; bad targets raise the package's
exceptions, naming the file, and leave nothing behind."""

from __future__ import annotations

import base64
import json
import struct
from pathlib import Path

import numpy as np
import pytest

import choreo
from conftest import data_dir

COMPONENTS = {5123: np.uint16, 5125: np.uint32, 5126: np.float32}
WIDTHS = {"SCALAR": 1, "VEC3": 3, "VEC4": 4, "MAT4": 16}


def read_glb(path: Path) -> tuple[dict, bytes]:
    """The JSON and the binary chunk of a GLB file, parsed by hand (the container's spec)."""
    data = path.read_bytes()
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    assert (magic, version, length) == (b"glTF", 2, len(data))
    json_length, json_type = struct.unpack_from("<I4s", data, 12)
    assert json_type == b"JSON"
    document = json.loads(data[20 : 20 + json_length])
    bin_start = 20 + json_length
    bin_length, bin_type = struct.unpack_from("<I4s", data, bin_start)
    assert bin_type == b"BIN\0"
    return document, data[bin_start + 8 : bin_start + 8 + bin_length]


def accessor(document: dict, buffer: bytes, index: int) -> np.ndarray:
    """An accessor's values, one row per element."""
    spec = document["accessors"][index]
    view = document["bufferViews"][spec["bufferView"]]
    width = WIDTHS[spec["type"]]
    values = np.frombuffer(
        buffer,
        dtype=COMPONENTS[spec["componentType"]],
        count=spec["count"] * width,
        offset=view.get("byteOffset", 0) + spec.get("byteOffset", 0),
    )
    return values.reshape(spec["count"], width)


@pytest.fixture
def cmu() -> choreo.Motion:
    return choreo.read_bvh(data_dir() / "bvh" / "misc" / "cmu_01_01.bvh")


def test_a_glb_holds_the_skeleton_its_motion_and_a_skinned_body(cmu: choreo.Motion, tmp_path: Path) -> None:
    path = tmp_path / "dance.glb"
    cmu.write_gltf(path, scale=0.5)
    document, buffer = read_glb(path)

    names = [node.get("name") for node in document["nodes"]]
    assert names[: len(cmu.joint_names)] == cmu.joint_names
    (skin,) = document["skins"]
    assert skin["joints"] == list(range(len(cmu.joint_names)))
    assert len(accessor(document, buffer, skin["inverseBindMatrices"])) == len(cmu.joint_names)

    (animation,) = document["animations"]
    for sampler in animation["samplers"]:
        assert sampler["interpolation"] == "LINEAR"
        times = accessor(document, buffer, sampler["input"])[:, 0]
        assert len(times) == len(cmu) == len(accessor(document, buffer, sampler["output"]))
        np.testing.assert_allclose(times, np.arange(len(cmu)) * cmu.frame_time, rtol=1e-6)

    # The root's translation track is the root's world position, at the scale asked for.
    (root_track,) = [c for c in animation["channels"] if c["target"] == {"node": 0, "path": "translation"}]
    track = accessor(document, buffer, animation["samplers"][root_track["sampler"]]["output"])
    np.testing.assert_allclose(track, cmu.positions()[:, 0] * 0.5, rtol=0, atol=1e-4)

    # The body: weights that sum to 1 over joints of the skin.
    (mesh,) = document["meshes"]
    attributes = mesh["primitives"][0]["attributes"]
    weights = accessor(document, buffer, attributes["WEIGHTS_0"])
    joints = accessor(document, buffer, attributes["JOINTS_0"])
    assert len(weights) > 0 and "NORMAL" in attributes
    np.testing.assert_allclose(weights.sum(axis=1), 1.0, atol=1e-6)
    assert joints.max() < len(cmu.joint_names)


def test_without_a_scale_the_unit_is_guessed_from_the_figures_height(cmu: choreo.Motion, tmp_path: Path) -> None:
    # CMU's BVH files are in its ASF unit, 1/0.45 inch; the Mixamo rig in centimetres.
    assert cmu.gltf_scale() == pytest.approx(0.0254 / 0.45)
    assert choreo.read_bvh(data_dir() / "bvh" / "misc" / "freebvh.bvh").gltf_scale() == 0.01
    path = tmp_path / "dance.glb"
    cmu.write_gltf(path)
    document, buffer = read_glb(path)
    (animation,) = document["animations"]
    (root_track,) = [c for c in animation["channels"] if c["target"] == {"node": 0, "path": "translation"}]
    track = accessor(document, buffer, animation["samplers"][root_track["sampler"]]["output"])
    np.testing.assert_allclose(track, cmu.positions()[:, 0] * 0.0254 / 0.45, rtol=0, atol=1e-5)


def test_a_gltf_embeds_its_buffer_and_mesh_false_leaves_the_body_out(cmu: choreo.Motion, tmp_path: Path) -> None:
    path = tmp_path / "dance.gltf"
    cmu.write_gltf(path, mesh=False)
    document = json.loads(path.read_text())
    (buffer,) = document["buffers"]
    prefix = "data:application/octet-stream;base64,"
    assert buffer["uri"].startswith(prefix)
    assert len(base64.b64decode(buffer["uri"][len(prefix) :])) == buffer["byteLength"]
    assert "meshes" not in document
    assert len(document["skins"][0]["joints"]) == len(cmu.joint_names)
    assert list(tmp_path.iterdir()) == [path], "one file, no .bin beside it"


def test_bad_targets_raise_the_packages_exceptions_and_leave_nothing(two_joints: str, tmp_path: Path) -> None:
    motion = choreo.Motion.from_bvh_string(two_joints)
    missing = tmp_path / "missing" / "dance.glb"
    with pytest.raises(FileNotFoundError, match="missing/dance.glb") as error:
        motion.write_gltf(missing)
    assert isinstance(error.value, choreo.ChoreoError)

    with pytest.raises(ValueError, match=r"dance\.obj: expected a \.glb or \.gltf file name"):
        motion.write_gltf(tmp_path / "dance.obj")
    with pytest.raises(ValueError, match="the scale is -1"):
        motion.write_gltf(tmp_path / "dance.glb", scale=-1.0)

    (tmp_path / "taken.glb").mkdir()
    with pytest.raises(choreo.ChoreoError, match="taken.glb"):
        motion.write_gltf(tmp_path / "taken.glb")

    empty = choreo.Motion.from_bvh_string(two_joints.replace("Frames: 2", "Frames: 0").rsplit("0.04\n", 1)[0] + "0.04\n")
    with pytest.raises(choreo.BvhError, match="no frames"):
        empty.write_gltf(tmp_path / "empty.glb")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["taken.glb"]
