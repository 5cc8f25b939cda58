"""Shared fixtures: where the shared data lives, and a tiny BVH file written by hand."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

# crates/choreo-py/tests -> the workspace root -> its sibling shared/data.
DEFAULT_DATA = Path(__file__).resolve().parents[3] / ".." / "shared" / "data"


def data_dir() -> Path:
    """The shared data folder (env CHOREO_DATA), skipping the test where it is missing outside
    CI and failing it in CI (CI=true)."""
    folder = Path(os.environ.get("CHOREO_DATA", DEFAULT_DATA)).resolve()
    if not folder.is_dir():
        message = f"skipped: shared data not found at {folder} (set CHOREO_DATA)"
        if os.environ.get("CI") == "true":
            pytest.fail(message)
        pytest.skip(message)
    return folder


def choreo_cli() -> Path:
    """The `choreo` command-line binary (env CHOREO_BIN, set by scripts/python-tests.sh),
    skipping the test where it is missing outside CI and failing it in CI (CI=true)."""
    binary = Path(os.environ.get("CHOREO_BIN", "/nonexistent/choreo"))
    if not binary.is_file():
        message = f"skipped: the choreo binary not found at {binary} (set CHOREO_BIN)"
        if os.environ.get("CI") == "true":
            pytest.fail(message)
        pytest.skip(message)
    return binary


def shared_bvh_files() -> list[Path]:
    folder = Path(os.environ.get("CHOREO_DATA", DEFAULT_DATA)).resolve() / "bvh"
    return sorted(folder.rglob("*.bvh"))


@pytest.fixture
def data() -> Path:
    return data_dir()


@pytest.fixture
def song(data: Path) -> Path:
    """A 204 s waltz (44.1 kHz stereo MP3)."""
    return data / "dance-with-melody" / "DANCE_W_3" / "audio.mp3"


# A root at (1, 2, 3) that turns 90 degrees about Z in frame 1, with one child one unit up
# along Y and an end site one unit further. Frame 0 is the rest pose.
TWO_JOINTS = """HIERARCHY
ROOT Hips
{
  OFFSET 1 2 3
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 1 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 1 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.04
0 0 0 0 0 0 0 0 0
0 0 0 90 0 0 0 0 0
"""


@pytest.fixture
def two_joints() -> str:
    return TWO_JOINTS
