"""Models saved by release 0.1.0 (before the learners were split into classes of their own) still load and act."""

from pathlib import Path

import numpy as np
import pytest

from sb3_rkhs import (
    ExpFamilyRKHSActorCritic,
    NaturalActorCritic,
    ParametricActorCritic,
    ParametricCentresActorCritic,
    RKHSActorCritic,
)

DATA = Path(__file__).parent / "data" / "release_0.1.0"

#: file stem -> the class that loads it (``rkhs_ac_paper``: RKHSActorCritic with the paper's settings, as 0.1.0
#: ran them)
SAVED = {
    "rkhs_ac": RKHSActorCritic,
    "rkhs_ac_paper": RKHSActorCritic,
    "para": ParametricActorCritic,
    "nat": NaturalActorCritic,
    "parac": ParametricCentresActorCritic,
    "rkhs1": ExpFamilyRKHSActorCritic,
}


@pytest.mark.parametrize("name", sorted(SAVED))
def test_a_model_saved_by_release_0_1_0_loads_and_predicts_the_same_actions(name):
    expected = np.load(DATA / "expected_actions.npz")
    model = SAVED[name].load(DATA / f"{name}.zip")
    actions, _ = model.predict(expected[f"{name}_obs"], deterministic=True)
    assert actions.shape == expected[f"{name}_actions"].shape
    np.testing.assert_allclose(actions, expected[f"{name}_actions"], rtol=1e-6, atol=1e-6)
    assert not np.allclose(actions, actions[0]), "the saved policy should act differently in different states"
