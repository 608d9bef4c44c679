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

pytestmark = pytest.mark.reproducibility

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


def test_the_blas_kernels_are_the_ones_asked_for():
    """``make test-blas`` asks OpenBLAS for another kernel set: check that the run uses it, so that
    the second pass over these tests is not silently the first one again."""
    import os

    from threadpoolctl import threadpool_info

    asked = os.environ.get("OPENBLAS_CORETYPE")
    openblas = [info for info in threadpool_info() if info.get("internal_api") == "openblas"]
    if not asked or not openblas:
        pytest.skip("OPENBLAS_CORETYPE is not set, or numpy does not use OpenBLAS")
    assert {info.get("architecture", "").lower() for info in openblas} == {asked.lower()}
