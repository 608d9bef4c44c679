"""What a new user reads and meets first: the error on Gymnasium's (obs, info) tuple, the defaults
in every ``:param:`` line, σ's units in the policy's repr."""

import inspect
import re

import gymnasium as gym
import numpy as np
import pytest

from sb3_rkhs import RKHSSAC, PaperRKHSActorCritic, RKHSActorCritic
from sb3_rkhs.common.base import LEARNERS


@pytest.mark.parametrize("cls", [RKHSActorCritic, RKHSSAC])
def test_predict_on_the_reset_tuple_says_what_was_passed(cls):
    env = gym.make("Pendulum-v1")
    model = cls("RKHSSACPolicy" if cls is RKHSSAC else "RKHSPolicy", env, seed=0)
    with pytest.raises(ValueError, match=r"tuple \(observation, info\).*obs, info = env.reset\(\)"):
        model.predict(env.reset(seed=0))
    obs, _ = env.reset(seed=0)
    assert model.predict(obs)[0].shape == (1,)


@pytest.mark.parametrize("name", sorted(LEARNERS))
def test_every_param_line_gives_its_default(name):
    cls = LEARNERS[name]
    doc = re.sub(r"\s+", " ", cls.__init__.__doc__)
    for h in cls.hyperparameters:
        line = doc[doc.index(f":param {h.name}:") :].split(":param ")[1]
        assert f"default {h.default!r}" in line, (h.name, line)


def test_the_class_docstrings_describe_their_own_learner():
    assert "learnt like PPO" in RKHSActorCritic.__doc__.splitlines()[0]
    assert "Algorithm 1" in PaperRKHSActorCritic.__doc__.split("\n\n")[0]
    assert "step_size" not in inspect.signature(RKHSActorCritic).parameters  # the paper's class has it
    assert "step_size" in inspect.signature(PaperRKHSActorCritic).parameters


def test_the_repr_names_sigmas_units():
    model = RKHSActorCritic("RKHSPolicy", "Pendulum-v1", seed=0)  # actions in [-2, 2]: half-range 2
    text = repr(model.policy)
    sigma = model.policy.sigma
    assert f"sigma_action_units={np.round(sigma, 4).tolist()}" in text
    assert f"sigma_fraction_of_half_range={np.round(sigma / 2.0, 4).tolist()}" in text
    assert np.allclose(sigma, 2.0)  # sigma_init=1.0 is one half-range


def test_the_sweep_help_says_where_the_default_configs_are():
    import subprocess
    import sys

    for command in ("suite", "paper", "budget"):
        run = subprocess.run(
            [sys.executable, "-m", "sb3_rkhs.experiments", command, "--help"],
            capture_output=True,
            text=True,
            check=True,
        )
        text = " ".join(run.stdout.split())
        assert "folder (default: the zoo_configs installed with the package)" in text, text
        assert "repository" not in text
