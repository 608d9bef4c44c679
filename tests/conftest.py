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
    PaperRKHSActorCritic,
    ParametricActorCritic,
    ParametricCentresActorCritic,
    RKHSActorCritic,
)

TOY = "rkhs/Toy-v0"
H_TOY = 20

#: (id, algorithm class, policy name, small-run keyword arguments); batches are 4 Toy episodes
#: (80 steps) in both batch modes
ALGORITHM_SPECS: list[tuple[str, type, str, dict[str, Any]]] = [
    ("rkhs_ac", RKHSActorCritic, "RKHSPolicy", {"n_steps": 4 * H_TOY}),
    ("rkhs2", PaperRKHSActorCritic, "RKHSPolicy", {}),
    ("para", ParametricActorCritic, "ParametricPolicy", {"policy_kwargs": {"n_centres": 10}}),
    ("nat", NaturalActorCritic, "ParametricPolicy", {"policy_kwargs": {"n_centres": 10}}),
    ("parac", ParametricCentresActorCritic, "ParametricPolicy", {"policy_kwargs": {"n_centres": 10}}),
    ("rkhs1", ExpFamilyRKHSActorCritic, "ExpFamilyPolicy", {"max_centres": 10, "policy_kwargs": {"action_grid": 11}}),
]


#: the learners of the paper's loop (compatible critic, line searches, σ rules): all but the trust-region learner
PAPER_LOOP_SPECS = [spec for spec in ALGORITHM_SPECS if spec[0] != "rkhs_ac"]


def _factory(spec: tuple[str, type, str, dict[str, Any]]) -> Callable[..., Any]:
    """A factory ``make(env=TOY, **kwargs)`` for a controller (seed 0, batches of 4 episodes or of
    80 steps); a ``policy_kwargs`` argument is merged into the spec's, and a test's ``n_episodes``
    (``n_steps``) replaces the spec's batch mode."""
    name, cls, policy, defaults = spec

    def make(env=TOY, **kwargs):
        steps = defaults.get("n_steps")
        batch = {"n_steps": steps} if steps is not None else {"n_episodes": 4}
        if "n_episodes" in kwargs and steps is not None:  # the trust-region learner in whole episodes
            batch = {"n_steps": None}
        elif "n_steps" in kwargs:
            batch = {"n_episodes": None}
        options = {"seed": 0, **defaults, **batch, **kwargs}
        options["policy_kwargs"] = {**defaults.get("policy_kwargs", {}), **kwargs.get("policy_kwargs", {})}
        return cls(policy, env, **options)

    make.cls = cls
    make.spec = name
    make.episodes = defaults.get("n_steps") is None
    return make


@pytest.fixture(params=ALGORITHM_SPECS, ids=[spec[0] for spec in ALGORITHM_SPECS])
def algo(request) -> Callable[..., Any]:
    """A factory for each controller under test (see :func:`_factory`)."""
    return _factory(request.param)


@pytest.fixture(params=PAPER_LOOP_SPECS, ids=[spec[0] for spec in PAPER_LOOP_SPECS])
def paper_algo(request) -> Callable[..., Any]:
    """A factory for each controller of the paper's loop (see :func:`_factory`)."""
    return _factory(request.param)
