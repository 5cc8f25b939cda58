"""The shipped type stubs match the real signatures (mypy's stubtest), and the docstrings
that ``help()`` shows carry their units and shapes."""

from __future__ import annotations

import subprocess
import sys

import pytest

import choreo


def test_stubs_match_the_module() -> None:
    pytest.importorskip("mypy")
    result = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "choreo"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stdout + result.stderr


def test_package_ships_its_stubs() -> None:
    from importlib.resources import files

    package = files("choreo")
    assert package.joinpath("py.typed").is_file()
    assert package.joinpath("__init__.pyi").is_file()


@pytest.mark.parametrize(
    "function, words",
    [
        (choreo.audio_features, ["Parameters", "sr : int", "Hz", "shape=(frames,", "float32"]),
        (choreo.load_audio, ["Returns", "shape=(n,)", "Hz"]),
        (choreo.time_stretch, ["rate : float", "faster"]),
        (choreo.beat_track, ["tempo : float", "beats per minute", "512 samples"]),
        (choreo.rhythm, ["beats_per_bar", "time_signature", "seconds", "Hz"]),
        (choreo.Model.generate, ["shape=(frames, feature_dim)", "ceil(n * fps / sr)", "Hz"]),
        (choreo.Model.load, ["Parameters", "ModelFileNotFoundError"]),
        (choreo.evaluate, ["split : {'train', 'val'}", "degrees", "'mse'", "baselines"]),
        (choreo.import_dance_with_melody, ["25 fps", "dataset.toml", "17-joint"]),
    ],
)
def test_docstrings_state_units_and_shapes(function, words: list[str]) -> None:
    text = function.__doc__ or ""
    for word in words:
        assert word in text, (function.__name__, word)
    # help() shows the real signature with its defaults, librosa style.
    assert function.__text_signature__ is not None


def test_train_documents_its_progress_and_ctrl_c() -> None:
    import inspect

    text = choreo.train.__doc__ or ""
    for word in ["progress(step, total, metrics)", "KeyboardInterrupt", "resume", "Returns"]:
        assert word in text, word
    parameters = inspect.signature(choreo.train).parameters
    assert list(parameters) == [
        "data_dir", "out_dir", "config", "method", "progress", "resume", "max_steps",
    ]
    assert parameters["progress"].kind is inspect.Parameter.KEYWORD_ONLY
    assert parameters["progress"].default is True
