"""Shared test fixtures: every SB3-behaviour and reliability test runs once per controller.

To cover a new controller, add one entry to ``ALGORITHM_SPECS``: its class, its policy name and the
keyword arguments that keep its test runs small.
"""

from collections.abc import Callable
from typing import Any

import pytest

import sb3_rkhs  # noqa: F401  (registers the envs)
from sb3_rkhs import (
    ExpFamilyRKHSActorCritic,
    NaturalActorCritic,
    ParametricActorCritic,
    ParametricCentresActorCritic,
    RKHSActorCritic,
)

TOY = "rkhs/Toy-v0"
H_TOY = 20

#: (id, algorithm class, policy name, small-run keyword arguments)
ALGORITHM_SPECS: list[tuple[str, type, str, dict[str, Any]]] = [
    ("rkhs_ac", RKHSActorCritic, "RKHSPolicy", {}),
    ("para", ParametricActorCritic, "ParametricPolicy", {"policy_kwargs": {"n_centres": 10}}),
    ("nat", NaturalActorCritic, "ParametricPolicy", {"policy_kwargs": {"n_centres": 10}}),
    ("parac", ParametricCentresActorCritic, "ParametricPolicy", {"policy_kwargs": {"n_centres": 10}}),
    ("rkhs1", ExpFamilyRKHSActorCritic, "ExpFamilyPolicy", {"max_centres": 10, "policy_kwargs": {"action_grid": 11}}),
]


@pytest.fixture(params=ALGORITHM_SPECS, ids=[spec[0] for spec in ALGORITHM_SPECS])
def algo(request) -> Callable[..., Any]:
    """A factory ``algo(env=TOY, **kwargs)`` for the controller under test (seed 0, 4 episodes per
    iteration); a ``policy_kwargs`` argument is merged into the spec's."""
    _, cls, policy, defaults = request.param

    def make(env=TOY, **kwargs):
        options = {"seed": 0, "n_episodes": 4, **defaults, **kwargs}
        options["policy_kwargs"] = {**defaults.get("policy_kwargs", {}), **kwargs.get("policy_kwargs", {})}
        return cls(policy, env, **options)

    make.cls = cls
    return make
