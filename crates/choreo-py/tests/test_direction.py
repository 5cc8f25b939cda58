"""Directed dances from Python (issue 24): ``Model.generate(path, style=, energy=, force=)``
as ``choreo dance --style/--energy/--force`` directs them, and bad directions raise
``ValueError`` naming the argument."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import choreo


@pytest.fixture(scope="module")
def choreography() -> choreo.Model:
    return choreo.Model.default()


@pytest.fixture
def waltz(data: Path) -> Path:
    """A validation waltz's song: heard in three beats a bar."""
    return data / "dance-with-melody" / "DANCE_W_25" / "audio.mp3"


def test_a_style_of_another_metre_is_refused_unless_forced(
    choreography: choreo.Model, waltz: Path
) -> None:
    with pytest.raises(ValueError, match=r"rumba is danced in 4 beats a bar and the song is heard in 3"):
        choreography.generate(waltz, style="rumba")
    forced = choreography.generate(waltz, style="rumba", force=True)
    asked = choreography.generate(waltz, style="waltz")
    default = choreography.generate(waltz)
    assert forced.quaternions.shape == default.quaternions.shape
    # The asked waltz is the waltz units' dance; the forced rumba another.
    assert not np.array_equal(forced.quaternions, asked.quaternions)


def test_energy_levels_and_the_default(choreography: choreo.Model, waltz: Path) -> None:
    default = choreography.generate(waltz, seed=1)
    # 0.5 ('normal') asks nothing of the dance.
    normal = choreography.generate(waltz, seed=1, energy="normal")
    assert np.array_equal(normal.quaternions, default.quaternions)
    high = choreography.generate(waltz, seed=1, energy=0.8)
    assert not np.array_equal(high.quaternions, default.quaternions)
    assert np.array_equal(
        choreography.generate(waltz, seed=1, energy="high").quaternions, high.quaternions
    )


def test_bad_directions_raise_value_errors(choreography: choreo.Model, waltz: Path) -> None:
    with pytest.raises(ValueError, match=r"cha-cha, rumba, tango, waltz"):
        choreography.generate(waltz, style="salsa")
    for energy in (1.5, -0.1, float("nan")):
        with pytest.raises(ValueError, match=r"energy"):
            choreography.generate(waltz, energy=energy)
    with pytest.raises(ValueError, match=r"energy"):
        choreography.generate(waltz, energy="loud")
    with pytest.raises(ValueError, match=r"force: needs a style"):
        choreography.generate(waltz, force=True)
    with pytest.raises(ValueError, match=r"thesis network takes no direction"):
        choreo.Model.default(method="thesis").generate(waltz, style="waltz")
