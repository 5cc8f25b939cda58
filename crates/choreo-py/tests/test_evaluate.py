"""``choreo.evaluate``: the dance-metric table of ``choreo eval`` on the imported shared data,
with its progress reports, without holding the GIL."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest

import choreo
from conftest import data_dir
from test_gil import MIN_TICKS, ticks_during


@pytest.fixture(scope="module")
def imported(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The shared Dance-with-Melody data as a BVH data set (about a second)."""
    out = tmp_path_factory.mktemp("dwm") / "dwm"
    choreo.import_dance_with_melody(data_dir() / "dance-with-melody", out)
    return out


def numbers(value: Any) -> list[float]:
    """Every number in a nest of dicts and lists."""
    if isinstance(value, bool):
        return []
    if isinstance(value, (int, float)):
        return [float(value)]
    if isinstance(value, dict):
        return [n for v in value.values() for n in numbers(v)]
    if isinstance(value, list):
        return [n for v in value for n in numbers(v)]
    return []


def test_evaluate_returns_the_dance_table_of_the_validation_songs(imported: Path) -> None:
    reports: list[tuple[int, int, str]] = []
    result: dict[str, Any] = {}

    def run() -> None:
        result.update(
            choreo.evaluate(
                imported,
                split="val",
                stretch_test=False,
                progress=lambda done, total, what: reports.append((done, total, what)),
            )
        )

    ticks, seconds = ticks_during(run)
    # The work runs without the GIL: another thread keeps ticking.
    assert ticks >= MIN_TICKS, (ticks, seconds)

    assert result["split"] == "val"
    table = result["table"]
    assert len(table["songs"]) == 4
    rows = {row["name"]: row for row in table["rows"]}
    for name in ("ground truth", "choreography", "thesis"):
        row = rows[name]
        assert row["songs_available"] == 4, name
        mean = row["mean"]
        for key in ("mean_joint_speed", "speed_ratio", "mean_pose_distance", "jerk"):
            assert isinstance(mean[key], float) and math.isfinite(mean[key]), (name, key)
        assert all(math.isfinite(n) for n in numbers(row)), name
    assert rows["ground truth"]["mean"]["speed_ratio"] == pytest.approx(1.0)
    assert "random real motion" in rows and "mean pose" in rows
    assert [n["song"] for n in result["novelty"]] == [s["name"] for s in table["songs"]]

    # Progress: counted pieces, in order, ending with all of them done.
    assert reports, "no progress report"
    done = [d for d, _, _ in reports]
    assert done == sorted(done)
    last_done, last_total, _ = reports[-1]
    assert last_done == last_total > 0
    assert any("choreography: " in what for _, _, what in reports)
    assert all(what.startswith("val: ") for _, _, what in reports)


def test_evaluate_stops_when_progress_raises(imported: Path) -> None:
    class Stop(Exception):
        pass

    calls = []

    def progress(done: int, total: int, what: str) -> None:
        calls.append(what)
        if len(calls) == 3:
            raise Stop(what)

    with pytest.raises(Stop):
        choreo.evaluate(imported, stretch_test=False, progress=progress)
    assert len(calls) == 3


def test_evaluate_refuses_an_unknown_split(imported: Path) -> None:
    with pytest.raises(ValueError, match="'train', 'val' or 'all'"):
        choreo.evaluate(imported, split="test")  # type: ignore[arg-type]
