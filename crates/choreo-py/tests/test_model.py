"""The model as a user meets it: the built-in models (the default choreography generator and
the thesis network) dance to a song, the thesis network to its features too, and bad input
raises the model's exceptions."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest

import choreo
from tiny_data import SAMPLE_RATE, tone, write_wav

# The built-in model's own files, in the repository.
BUILTIN = Path(__file__).resolve().parents[3] / "models" / "builtin"


@pytest.fixture(scope="module")
def model() -> choreo.Model:
    """The thesis network."""
    return choreo.Model.default(method="thesis")


@pytest.fixture(scope="module")
def choreography() -> choreo.Model:
    """The default generator."""
    return choreo.Model.default()


@pytest.fixture
def song(tmp_path: Path) -> tuple[Path, int]:
    """A tone that is not a whole number of frames long: 2 s + 123 samples at 16 kHz."""
    samples = 2 * SAMPLE_RATE + 123
    path = tmp_path / "tone.wav"
    write_wav(path, tone(samples, 440.0))
    return path, samples


def builtin_skeleton() -> choreo.Motion:
    header = (BUILTIN / "snapshots" / "builtin" / "skeleton.bvh").read_text()
    return choreo.Motion.from_bvh_string(header + "MOTION\nFrames: 0\nFrame Time: 0.04\n")


def test_the_builtin_model_describes_itself(model: choreo.Model) -> None:
    config_text = (BUILTIN / "config.toml").read_text()
    assert "fps = 26.0" in config_text
    assert model.fps == 26.0
    assert model.feature_dim == 755
    assert model.joint_names == builtin_skeleton().joint_names
    assert len(model.joint_names) == 17
    assert model.path is None
    config = model.config
    assert config["fps"] == 26.0
    assert config["model"]["joints"] == 17
    assert config["model"]["hidden"] == 300
    assert "learning_rate" in config["training"]
    assert "built-in" in repr(model)


def test_generate_from_a_song(model: choreo.Model, song: tuple[Path, int]) -> None:
    path, samples = song
    motion = model.generate(path)
    frames = math.ceil(samples * 26 / SAMPLE_RATE)
    assert frames == 53
    assert motion.frame_count == frames
    assert motion.fps == pytest.approx(26.0)
    assert motion.joint_names == model.joint_names
    quaternions = motion.quaternions
    assert quaternions.shape == (frames, 17, 4)
    assert quaternions.dtype == np.float32
    np.testing.assert_allclose(np.linalg.norm(quaternions, axis=2), 1.0, atol=1e-4)
    # A dance, not a statue: the joints turn over the song.
    assert np.abs(np.diff(quaternions, axis=0)).max() > 1e-3
    # Pose only: no root translation.
    positions = motion.positions()
    np.testing.assert_allclose(positions[:, 0], positions[:1, 0].repeat(frames, axis=0))


def test_generate_from_features_equals_generate_from_the_song(
    model: choreo.Model, song: tuple[Path, int]
) -> None:
    path, _ = song
    features = choreo.audio_features(path, fps=26)
    from_features = model.generate(features)
    from_song = model.generate(path)
    assert from_features.frame_count == from_song.frame_count
    np.testing.assert_array_equal(from_features.quaternions, from_song.quaternions)
    assert from_features.to_bvh_string() == from_song.to_bvh_string()
    # float64 and a strided view convert without changing the result.
    doubled = np.repeat(features.astype(np.float64), 2, axis=0)[::2]
    np.testing.assert_array_equal(model.generate(doubled).quaternions, from_song.quaternions)


def test_wrong_feature_dimension_is_a_model_error(model: choreo.Model) -> None:
    with pytest.raises(choreo.ModelError, match=r"feature_dim=755.*got shape \(10, 100\)") as raised:
        model.generate(np.zeros((10, 100), dtype=np.float32))
    assert isinstance(raised.value, choreo.ModelInputError)
    assert isinstance(raised.value, ValueError)
    with pytest.raises(ValueError, match=r"\(frames, feature_dim\), got shape \(755,\)"):
        model.generate(np.zeros(755, dtype=np.float32))
    with pytest.raises(ValueError, match="real numbers"):
        model.generate(np.zeros((3, 755), dtype=np.complex64))


def test_a_missing_model_directory(tmp_path: Path) -> None:
    missing = tmp_path / "no-model-here"
    with pytest.raises(choreo.ModelFileNotFoundError) as raised:
        choreo.Model.load(missing)
    assert isinstance(raised.value, FileNotFoundError)
    assert isinstance(raised.value, choreo.ModelError)
    assert raised.value.filename == str(missing)


def test_a_directory_that_is_not_a_model(tmp_path: Path) -> None:
    (tmp_path / "MODEL").write_text("snapshot-that-is-not-there\n")
    with pytest.raises(choreo.ModelFileNotFoundError, match="config.toml"):
        choreo.Model.load(tmp_path)


def test_a_missing_song(model: choreo.Model, tmp_path: Path) -> None:
    with pytest.raises(choreo.AudioFileNotFoundError):
        model.generate(tmp_path / "song.mp3")


def test_dance_with_the_default_generator_travels_and_follows_the_seed(
    song: tuple[Path, int],
) -> None:
    path, samples = song
    motion = choreo.dance(path)
    frames = math.ceil(samples * 26 / SAMPLE_RATE)
    assert motion.frame_count == frames
    assert motion.fps == pytest.approx(26.0)
    assert motion.quaternions.shape == (frames, 17, 4)
    # Real motion with its root translation: the dancer moves over the floor.
    root = motion.positions()[:, 0]
    assert np.linalg.norm(root[:, [0, 2]] - root[:1, [0, 2]], axis=1).max() > 1.0
    same = choreo.dance(path, seed=0)
    np.testing.assert_array_equal(same.quaternions, motion.quaternions)
    # The seed weighs in as a small variation term: not every seed changes the chosen path
    # on a 2 s song, but some do.
    assert any(
        not np.array_equal(choreo.dance(path, seed=seed).quaternions, motion.quaternions)
        for seed in range(1, 9)
    )


def test_dance_with_the_thesis_method_is_the_models_dance(
    model: choreo.Model, song: tuple[Path, int]
) -> None:
    path, _ = song
    thesis = choreo.dance(path, method="thesis")
    np.testing.assert_allclose(thesis.quaternions, model.generate(path).quaternions, atol=1e-6)
    with pytest.raises(ValueError, match="unknown method"):
        choreo.dance(path, method="bogus")


def root_travel(motion: choreo.Motion) -> float:
    """The farthest the root gets from where it starts, over the floor (x, z)."""
    root = motion.positions()[:, 0]
    return float(np.linalg.norm(root[:, [0, 2]] - root[:1, [0, 2]], axis=1).max())


def test_the_default_model_is_the_choreography_generator(choreography: choreo.Model) -> None:
    assert choreography.method == "choreography"
    assert choreo.Model.default(method="thesis").method == "thesis"
    assert choreography.fps == 26.0
    assert choreography.joint_names == builtin_skeleton().joint_names
    assert choreography.feature_dim is None
    assert choreography.config is None
    assert choreography.path is None
    assert "built-in" in repr(choreography)
    assert "choreography" in repr(choreography)
    assert "thesis" in repr(choreo.Model.default(method="thesis"))


def test_the_choreography_generator_travels_and_follows_the_seed(
    choreography: choreo.Model, song: tuple[Path, int]
) -> None:
    path, samples = song
    motion = choreography.generate(path)
    frames = math.ceil(samples * 26 / SAMPLE_RATE)
    assert motion.frame_count == frames
    assert motion.fps == pytest.approx(26.0)
    assert motion.joint_names == choreography.joint_names
    quaternions = motion.quaternions
    assert quaternions.shape == (frames, 17, 4)
    np.testing.assert_allclose(np.linalg.norm(quaternions, axis=2), 1.0, atol=1e-4)
    # Real motion with its root translation: the dancer moves over the floor.
    assert root_travel(motion) > 1.0
    # The same seed, the same dance; another seed, another dance (the seed weighs in as a
    # small variation term, so not every seed changes the path on a 2 s song).
    np.testing.assert_array_equal(choreography.generate(path, seed=0).quaternions, quaternions)
    np.testing.assert_array_equal(choreography.generate(str(path)).quaternions, quaternions)
    others = {seed: choreography.generate(path, seed=seed) for seed in range(1, 9)}
    changed = [s for s, m in others.items() if not np.array_equal(m.quaternions, quaternions)]
    assert changed, "no seed in 1..8 changes the dance"
    seed = changed[0]
    np.testing.assert_array_equal(
        choreography.generate(path, seed=seed).quaternions, others[seed].quaternions
    )
    # choreo.dance is the default model's generate.
    assert choreo.dance(path, seed=seed).to_bvh_string() == others[seed].to_bvh_string()


def test_the_thesis_network_ignores_the_seed(model: choreo.Model, song: tuple[Path, int]) -> None:
    path, _ = song
    np.testing.assert_array_equal(
        model.generate(path, seed=7).quaternions, model.generate(path).quaternions
    )


def test_the_choreography_generator_refuses_features(
    choreography: choreo.Model, song: tuple[Path, int]
) -> None:
    features = choreo.audio_features(song[0], fps=26)
    with pytest.raises(choreo.ModelInputError, match="dances to a song") as raised:
        choreography.generate(features)
    assert isinstance(raised.value, ValueError)
    assert 'method="thesis"' in str(raised.value)


def test_an_unknown_method_is_a_value_error(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="unknown method"):
        choreo.Model.default(method="bogus")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="unknown method"):
        choreo.Model.load(tmp_path, method="bogus")  # type: ignore[arg-type]


def test_load_a_model_directory_with_a_choreography_library(
    choreography: choreo.Model, song: tuple[Path, int], tmp_path: Path
) -> None:
    path, _ = song
    shutil.copytree(BUILTIN / "choreography", tmp_path / "choreography")
    loaded = choreo.Model.load(tmp_path)
    assert loaded.method == "choreography"
    assert loaded.path == tmp_path
    assert str(tmp_path) in repr(loaded)
    assert loaded.joint_names == choreography.joint_names
    assert choreo.Model.load(tmp_path, method="choreography").method == "choreography"
    # The built-in library's files: the built-in model's dance.
    dance = loaded.generate(path, seed=3)
    assert dance.to_bvh_string() == choreography.generate(path, seed=3).to_bvh_string()
    assert choreo.dance(path, seed=3, model=tmp_path).to_bvh_string() == dance.to_bvh_string()
    # It has no thesis network.
    with pytest.raises(choreo.ModelFileNotFoundError):
        choreo.Model.load(tmp_path, method="thesis")


def test_a_directory_with_both_generators(
    model: choreo.Model, song: tuple[Path, int], tmp_path: Path
) -> None:
    path, _ = song
    both = tmp_path / "both"
    shutil.copytree(BUILTIN, both)
    assert choreo.Model.load(both).method == "choreography"
    thesis = choreo.Model.load(both, method="thesis")
    assert thesis.method == "thesis"
    assert thesis.feature_dim == 755
    assert thesis.config == model.config
    np.testing.assert_allclose(
        thesis.generate(path).quaternions, model.generate(path).quaternions, atol=1e-6
    )


def test_a_directory_without_a_library_has_no_choreography_model(
    model: choreo.Model, tmp_path: Path
) -> None:
    with pytest.raises(choreo.ModelFileNotFoundError, match="no choreography library") as raised:
        choreo.Model.load(tmp_path, method="choreography")
    assert isinstance(raised.value, FileNotFoundError)
    assert raised.value.filename == str(tmp_path)
    with pytest.raises(choreo.ModelFileNotFoundError):
        choreo.dance(tmp_path / "song.wav", model=tmp_path)


def test_evaluate_points_the_choreography_generator_to_choreo_eval(
    choreography: choreo.Model, tmp_path: Path
) -> None:
    with pytest.raises(choreo.ModelInputError, match="choreo eval"):
        choreo.evaluate(tmp_path, model=choreography, mse=True)
