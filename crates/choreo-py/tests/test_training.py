"""Training and evaluation on a tiny data set written by the test itself, progress reports,
and Ctrl-C (SIGINT) during training; the choreography library trained on the imported shared
data, and the choice of method."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import threading
from pathlib import Path

import numpy as np
import pytest

import choreo
from conftest import choreo_cli, data_dir
from test_gil import MIN_TICKS, ticks_during
from tiny_data import (
    FPS,
    JOINTS,
    SAMPLE_RATE,
    TINY_CONFIG,
    TINY_CONFIG_TOML,
    tone,
    write_tiny_dataset,
    write_wav,
)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_tiny_dataset(tmp_path_factory.mktemp("tiny-data"))


@pytest.fixture(scope="module")
def trained(tiny: Path, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict, list]:
    """A model trained on the tiny data set, its summary and every progress report."""
    out = tmp_path_factory.mktemp("tiny-model")
    reports: list[tuple[int, int, dict]] = []
    summary = choreo.train(
        tiny, out, TINY_CONFIG, progress=lambda step, total, m: reports.append((step, total, m))
    )
    return out, summary, reports


def test_training_writes_a_model_that_loads_and_dances(
    tiny: Path, trained: tuple[Path, dict, list]
) -> None:
    out, summary, _ = trained
    # Two training sequences, one per batch, three epochs.
    assert summary["steps"] == 6
    assert summary["epochs"] == 3
    assert summary["model_dir"] == str(out)
    assert [row["step"] for row in summary["history"]] == [1, 2, 3, 4, 5, 6]
    assert math.isfinite(summary["best_val_loss"])
    model = choreo.Model.load(out)
    assert model.path == out
    assert model.joint_names == JOINTS
    assert model.feature_dim == 755
    assert model.fps == FPS
    assert model.config["model"]["hidden"] == 8
    assert model.config["training"]["windows"]["length"] == 0
    motion = model.generate(tiny / "c.wav")
    assert motion.quaternions.shape == (2 * FPS, 2, 4)
    assert motion.joint_names == JOINTS
    header = (out / "loss_history.csv").read_text().splitlines()[0]
    assert header == "step,epoch,train_loss,val_loss"


def test_progress_reports_increasing_steps(trained: tuple[Path, dict, list]) -> None:
    _, _, reports = trained
    steps = [step for step, _, metrics in reports if metrics["event"] == "step"]
    assert steps == [1, 2, 3, 4, 5, 6]
    all_steps = [step for step, _, _ in reports]
    assert all_steps == sorted(all_steps)
    assert {total for _, total, _ in reports} == {6}
    epoch_ends = [m for _, _, m in reports if m["event"] == "epoch_end"]
    assert [m["epoch"] for m in epoch_ends] == [1, 2, 3]  # epochs done after each
    assert all(math.isfinite(m["val_loss"]) and m["val_loss"] > 0 for m in epoch_ends)
    assert reports[-1][2]["event"] == "finished"
    first = reports[0][2]
    assert set(first) == {
        "event", "epoch", "epochs", "batch", "batches_per_epoch",
        "train_loss", "val_loss", "elapsed_s", "eta_s",
    }
    assert first["batches_per_epoch"] == 2 and first["epochs"] == 3


def test_a_toml_config_file_equals_the_dict(tiny: Path, tmp_path: Path) -> None:
    config_path = tmp_path / "tiny.toml"
    config_path.write_text(TINY_CONFIG_TOML)
    from_file = choreo.train(tiny, tmp_path / "a", config_path, progress=False, max_steps=2)
    from_dict = choreo.train(tiny, tmp_path / "b", TINY_CONFIG, progress=False, max_steps=2)
    assert from_file["steps"] == from_dict["steps"] == 2
    assert choreo.Model.load(tmp_path / "a").config == choreo.Model.load(tmp_path / "b").config
    # Same seed, same data: the same losses.
    assert from_file["history"] == from_dict["history"]


def test_a_partial_toml_trains_as_the_cli_does(tiny: Path, tmp_path: Path) -> None:
    """One reader for both front ends: the same partial file gives the same model directory
    config and the same losses through Python and through `choreo train`."""
    config_path = tmp_path / "partial.toml"
    config_path.write_text(
        "[model]\nhidden = 8\nlstm_layers = 1\n[training]\nepochs = 2\n"
        "early_stopping_patience = 0\n[training.windows]\nlength = 0\nbatch_size = 1\n"
    )
    choreo.train(tiny, tmp_path / "py", config_path, progress=False, max_steps=2)
    subprocess.run(
        [str(choreo_cli()), "train", str(tiny), "-o", str(tmp_path / "cli"),
         "--config", str(config_path), "--max-steps", "2"],
        check=True,
        capture_output=True,
    )
    py, cli = choreo.Model.load(tmp_path / "py"), choreo.Model.load(tmp_path / "cli")
    assert py.config == cli.config
    assert py.config["fps"] == 26.0 and py.config["training"]["learning_rate"] == 0.006
    history = [(d / "loss_history.csv").read_text() for d in (tmp_path / "py", tmp_path / "cli")]
    assert history[0] == history[1] and history[0].count("\n") >= 2


def test_a_misspelt_key_in_a_toml_file_names_its_line(tiny: Path, tmp_path: Path) -> None:
    config_path = tmp_path / "typo.toml"
    config_path.write_text("[training]\nepochs = 1\nbogus = 1\n")
    with pytest.raises(ValueError, match=r'typo.toml.*line 3: unknown key "training.bogus"'):
        choreo.train(tiny, tmp_path / "m", config_path, progress=False)
    assert not (tmp_path / "m").exists()
    result = subprocess.run(
        [str(choreo_cli()), "train", str(tiny), "-o", str(tmp_path / "m"), "--config",
         str(config_path)],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 1
    assert 'line 3: unknown key "training.bogus"' in result.stderr


def test_bad_configs_are_value_errors(tiny: Path, tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r'unknown key "training.epoch"'):
        choreo.train(tiny, tmp_path / "m", {"training": {"epoch": 3}}, progress=False)
    with pytest.raises(ValueError, match="learning_rate must be positive"):
        choreo.train(tiny, tmp_path / "m", {"training": {"learning_rate": -1.0}}, progress=False)
    with pytest.raises(FileNotFoundError):
        choreo.train(tiny, tmp_path / "m", tmp_path / "missing.toml", progress=False)
    with pytest.raises(TypeError, match="config"):
        choreo.train(tiny, tmp_path / "m", 42, progress=False)  # type: ignore[arg-type]


def test_a_missing_data_set(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        choreo.train(tmp_path / "no-data", tmp_path / "m", TINY_CONFIG, progress=False)


# The thesis network, then the choreography library: both open the data set the same way.
BOTH_METHODS = [{"config": TINY_CONFIG}, {}]


def test_a_missing_data_set_folder_is_a_dataset_file_not_found_error(tmp_path: Path) -> None:
    missing = tmp_path / "no-data"
    for arguments in BOTH_METHODS:
        with pytest.raises(choreo.DatasetFileNotFoundError) as raised:
            choreo.train(missing, tmp_path / "m", progress=False, **arguments)
        assert isinstance(raised.value, FileNotFoundError)
        assert isinstance(raised.value, choreo.DatasetError)
        assert raised.value.filename == str(missing)
    with pytest.raises(choreo.DatasetFileNotFoundError):
        choreo.import_dance_with_melody(missing, tmp_path / "imported")


@pytest.mark.parametrize("listed", ["a.bvh", "b.wav"])
def test_a_file_the_manifest_lists_that_is_missing(tmp_path: Path, listed: str) -> None:
    data = write_tiny_dataset(tmp_path / "data")
    (data / listed).unlink()
    for arguments in BOTH_METHODS:
        with pytest.raises(choreo.DatasetFileNotFoundError) as raised:
            choreo.train(data, tmp_path / "m", progress=False, **arguments)
        assert isinstance(raised.value, FileNotFoundError)
        assert raised.value.filename == str(data / listed)


def test_a_malformed_manifest_is_a_dataset_error(tmp_path: Path) -> None:
    data = write_tiny_dataset(tmp_path / "data")
    (data / "dataset.toml").write_text('[[pair]\nmotion = "a.bvh"\n')
    for arguments in BOTH_METHODS:
        with pytest.raises(choreo.DatasetError, match=r"dataset\.toml.*line 1") as raised:
            choreo.train(data, tmp_path / "m", progress=False, **arguments)
        assert not isinstance(raised.value, FileNotFoundError)


def test_a_broken_bvh_file_of_a_data_set_is_a_bvh_error(tmp_path: Path) -> None:
    """The data set's own class is for its folder and manifest; its motion keeps BvhError,
    with the file and the line."""
    data = write_tiny_dataset(tmp_path / "data")
    (data / "a.bvh").write_text("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 zero\n}\n")
    with pytest.raises(choreo.BvhError) as raised:
        choreo.train(data, tmp_path / "m", TINY_CONFIG, progress=False)
    assert not isinstance(raised.value, choreo.DatasetError)
    assert raised.value.path == str(data / "a.bvh")
    assert raised.value.line == 4


def test_progress_true_without_tqdm_draws_a_text_bar(
    tiny: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    monkeypatch.setitem(sys.modules, "tqdm", None)
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    choreo.train(tiny, tmp_path / "m", TINY_CONFIG, progress=True, max_steps=3)
    err = capsys.readouterr().err
    assert "3/3" in err and "[" + "#" * 30 + "]" in err
    assert "loss" in err and err.endswith("\n")


def test_progress_true_with_tqdm_draws_its_bar(
    tiny: Path, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    pytest.importorskip("tqdm")
    choreo.train(tiny, tmp_path / "m", TINY_CONFIG, progress=True, max_steps=3)
    err = capsys.readouterr().err
    # tqdm's own format: "train: 100%|##########| 3/3 [elapsed<left, rate, postfix]".
    assert "train: 100%" in err and "| 3/3 [" in err
    assert "epoch 2/3 loss" in err


def test_an_exception_in_the_callback_stops_training(tiny: Path, tmp_path: Path) -> None:
    class Stop(Exception):
        pass

    def callback(step: int, total: int, metrics: dict) -> None:
        if step == 2:
            raise Stop("enough")

    with pytest.raises(Stop, match="enough"):
        choreo.train(tiny, tmp_path / "m", TINY_CONFIG, progress=callback)
    assert checkpoint_step(tmp_path / "m") == 2
    choreo.Model.load(tmp_path / "m")


def checkpoint_step(model_dir: Path) -> int:
    """The step of the snapshot that ``CHECKPOINT`` names (the layout of a model directory:
    ``CHECKPOINT`` holds a snapshot name, ``snapshots/<name>/progress.json`` its state)."""
    name = (model_dir / "CHECKPOINT").read_text().strip()
    progress = json.loads((model_dir / "snapshots" / name / "progress.json").read_text())
    return progress["step"]


CHILD = textwrap.dedent(
    """
    import signal
    import sys
    import choreo

    # A child of a shell's background job inherits SIGINT ignored (POSIX), and Python keeps it
    # ignored then: Ctrl-C's own handler, so that the test does not depend on how it started.
    signal.signal(signal.SIGINT, signal.default_int_handler)

    data, out, config = sys.argv[1], sys.argv[2], eval(sys.argv[3])
    def report(step, total, metrics):
        if metrics["event"] == "step":
            print(f"step {step}", flush=True)
    choreo.train(data, out, config, progress=report)
    print("finished without an interrupt", flush=True)
    """
)


def test_sigint_stops_training_with_a_checkpoint_that_resumes(tiny: Path, tmp_path: Path) -> None:
    out = tmp_path / "interrupted"
    config = {**TINY_CONFIG, "training": {**TINY_CONFIG["training"], "epochs": 100_000}}
    child = subprocess.Popen(
        [sys.executable, "-c", CHILD, str(tiny), str(out), repr(config)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )
    assert child.stdout is not None and child.stderr is not None
    # A child that hangs before its first line must not hang the test.
    watchdog = threading.Timer(300, child.kill)
    watchdog.start()
    try:
        printed = [child.stdout.readline()]
        if not printed[0].startswith("step "):
            child.wait()
            pytest.fail(f"no progress line: {printed} {child.stderr.read()}")
        child.send_signal(signal.SIGINT)
        rest, stderr = child.communicate(timeout=120)
    finally:
        watchdog.cancel()
        child.kill()
    printed += rest.splitlines()
    assert "KeyboardInterrupt" in stderr, stderr
    assert "finished without an interrupt" not in rest
    # An uncaught KeyboardInterrupt ends Python by SIGINT (the shell shows 130).
    assert child.returncode in (-signal.SIGINT, 130), (child.returncode, stderr)

    last_printed = int(printed[-1].split()[1])
    saved = checkpoint_step(out)
    # Stopped at the next step after the signal, and that step is in the checkpoint.
    assert last_printed <= saved <= last_printed + 1
    model = choreo.Model.load(out)
    assert model.joint_names == JOINTS

    steps: list[int] = []
    summary = choreo.train(
        tiny,
        out,
        resume=True,
        max_steps=saved + 2,
        progress=lambda step, total, m: steps.append(step) if m["event"] == "step" else None,
    )
    assert steps == [saved + 1, saved + 2]
    assert summary["steps"] == saved + 2
    assert [row["step"] for row in summary["history"]] == list(range(1, saved + 3))


def test_evaluate_reports_every_sequence_and_split(
    tiny: Path, trained: tuple[Path, dict, list]
) -> None:
    out, _, _ = trained
    report = choreo.evaluate(tiny, model=out, mse=True, split="all")
    assert set(report) == {"sequences", "train", "validation"}
    assert [(s["name"], s["split"]) for s in report["sequences"]] == [
        ("a", "train"), ("b", "train"), ("c", "val"),
    ]
    values_per_frame = 4 * len(JOINTS)
    for scores in [s["scores"] for s in report["sequences"]] + [report["train"], report["validation"]]:
        assert set(scores) == {"frames", "model", "mean_pose", "nearest_neighbour"}
        for name in ("model", "mean_pose", "nearest_neighbour"):
            metric = scores[name]
            assert set(metric) == {"mse", "sse", "angle_deg"}
            assert all(math.isfinite(value) for value in metric.values())
            # MSE is the SSE per value; angles are between 0 and 180 degrees.
            expected_sse = metric["mse"] * scores["frames"] * values_per_frame
            assert metric["sse"] == pytest.approx(expected_sse, rel=1e-9)
            assert 0.0 <= metric["angle_deg"] <= 180.0
    assert report["train"]["frames"] == 2 * 2 * FPS
    assert report["validation"]["frames"] == 2 * FPS
    # The same model object, or its directory: the same report.
    assert choreo.evaluate(tiny, model=choreo.Model.load(out), mse=True, split="all") == report

    val_only = choreo.evaluate(tiny, model=out, split="val", mse=True)
    assert [s["name"] for s in val_only["sequences"]] == ["c"]
    assert val_only["train"] is None
    assert val_only["validation"] == report["validation"]
    with pytest.raises(ValueError, match="split"):
        choreo.evaluate(tiny, model=out, split="test", mse=True)  # type: ignore[arg-type]


def test_evaluate_refuses_data_of_another_skeleton(tiny: Path) -> None:
    # The built-in model has 17 joints (68 quaternion values a frame), the tiny data set 2.
    with pytest.raises(choreo.ModelInputError, match="expected 68, found 416 values over 52 frames"):
        choreo.evaluate(tiny, mse=True)


def test_evaluate_needs_a_training_pair(tiny: Path, tmp_path: Path, trained) -> None:
    only_val = tmp_path / "only-val"
    only_val.mkdir()
    manifest = f'[[pair]]\nmotion = "{tiny / "c.bvh"}"\naudio = "{tiny / "c.wav"}"\nsplit = "val"\n'
    (only_val / "dataset.toml").write_text(manifest)
    with pytest.raises(choreo.ModelError, match="no pair of the training split"):
        choreo.evaluate(only_val, model=trained[0], mse=True)


def test_import_dance_with_melody_gives_the_builtin_models_skeleton(tmp_path: Path) -> None:
    source = data_dir() / "dance-with-melody"
    sequences = choreo.import_dance_with_melody(source, tmp_path / "dwm")
    assert len(sequences) == len([p for p in source.iterdir() if p.name.startswith("DANCE_")])
    assert sum(s["split"] == "val" for s in sequences) == 4
    names = [s["name"] for s in sequences]
    assert names.index("DANCE_W_3") < names.index("DANCE_W_10")  # sorted by number
    first = sequences[0]
    motion = choreo.read_bvh(tmp_path / "dwm" / f"{first['name']}.bvh")
    assert motion.frame_count == first["frames"]
    assert motion.fps == pytest.approx(25.0)
    assert motion.rotating_joints == choreo.Model.default().joint_names
    assert (tmp_path / "dwm" / "dataset.toml").is_file()


@pytest.fixture(scope="module")
def imported(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The shared Dance-with-Melody data as a BVH data set (about a second)."""
    out = tmp_path_factory.mktemp("dwm") / "dwm"
    choreo.import_dance_with_melody(data_dir() / "dance-with-melody", out)
    return out


@pytest.fixture(scope="module")
def choreography(
    imported: Path, tmp_path_factory: pytest.TempPathFactory
) -> tuple[Path, dict, list, int]:
    """The choreography library trained on the imported data (about 10 s), its summary, every
    progress report and the ticks another thread made meanwhile."""
    out = tmp_path_factory.mktemp("choreography-model")
    reports: list[tuple[int, int]] = []
    result: dict = {}

    def run() -> None:
        result.update(
            choreo.train(imported, out, progress=lambda done, total: reports.append((done, total)))
        )

    ticks, _ = ticks_during(run)
    return out, result, reports, ticks


def test_choreography_training_builds_a_library_that_loads_and_travels(
    choreography: tuple[Path, dict, list, int], tmp_path: Path
) -> None:
    out, summary, _, ticks = choreography
    # The analysis runs without the GIL: another thread keeps ticking.
    assert ticks >= MIN_TICKS, ticks
    assert (out / "choreography" / "library.json").is_file()
    assert set(summary) == {
        "method", "model_dir", "units", "edges", "jumps",
        "reachable", "can_continue", "largest_component",
    }
    assert summary["method"] == "choreography"
    assert summary["model_dir"] == str(out)
    assert summary["units"] > 1000
    assert summary["edges"] >= summary["units"] - 1 and 0 < summary["jumps"] <= summary["edges"]
    for share in ("reachable", "can_continue", "largest_component"):
        assert 0.0 < summary[share] <= 1.0, share

    model = choreo.Model.load(out)
    assert model.method == "choreography"
    assert model.path == out
    song = tmp_path / "tone.wav"
    write_wav(song, tone(4 * SAMPLE_RATE, 440.0))
    motion = model.generate(song)
    assert motion.frame_count == math.ceil(4 * model.fps)
    # Real motion with its root translation: the dancer moves over the floor.
    root = motion.positions()[:, 0]
    assert np.linalg.norm(root[:, [0, 2]] - root[:1, [0, 2]], axis=1).max() > 1.0


def test_choreography_progress_counts_the_dances_to_the_end(
    choreography: tuple[Path, dict, list, int],
) -> None:
    _, _, reports, _ = choreography
    assert reports, "no progress report"
    total = reports[0][1]
    assert total > 1
    assert {t for _, t in reports} == {total}
    assert [done for done, _ in reports] == list(range(1, total + 1))
    assert reports[-1] == (total, total)


@pytest.mark.parametrize(
    "arguments, named",
    [
        ({"config": TINY_CONFIG}, "config"),
        ({"resume": True}, "resume"),
        ({"max_steps": 3}, "max_steps"),
        ({"config": TINY_CONFIG, "max_steps": 3}, "config, max_steps"),
    ],
)
def test_thesis_only_arguments_refuse_the_choreography_method(
    tiny: Path, tmp_path: Path, arguments: dict, named: str
) -> None:
    with pytest.raises(ValueError, match=f"{named} train the thesis network"):
        choreo.train(tiny, tmp_path / "m", method="choreography", progress=False, **arguments)
    assert not (tmp_path / "m").exists()


def test_an_unknown_method(tiny: Path, tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="unknown method"):
        choreo.train(tiny, tmp_path / "m", method="bogus", progress=False)  # type: ignore[arg-type]


def test_a_missing_data_set_for_the_choreography_library(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        choreo.train(tmp_path / "no-data", tmp_path / "m", progress=False)


def test_choreography_progress_true_draws_a_bar(
    tiny: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    # Two training dances of the tiny data set: a library of a few units, in a blink.
    monkeypatch.setitem(sys.modules, "tqdm", None)
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    choreo.train(tiny, tmp_path / "text", method="choreography", progress=True)
    err = capsys.readouterr().err
    assert "[" + "#" * 30 + "] 2/2 dances analysed" in err and err.endswith("\n")
    monkeypatch.undo()
    pytest.importorskip("tqdm")
    choreo.train(tiny, tmp_path / "tqdm", progress=True)
    err = capsys.readouterr().err
    assert "analyse: 100%" in err and "| 2/2 [" in err
    assert choreo.Model.load(tmp_path / "tqdm").method == "choreography"


def test_an_exception_in_the_choreography_callback_writes_nothing(
    tiny: Path, tmp_path: Path
) -> None:
    class Stop(Exception):
        pass

    calls: list[int] = []

    def callback(done: int, total: int) -> None:
        calls.append(done)
        raise Stop("enough")

    with pytest.raises(Stop, match="enough"):
        choreo.train(tiny, tmp_path / "m", progress=callback)
    assert calls == [1]  # not called again after the stop
    assert not (tmp_path / "m" / "choreography").exists()
