"""RKHSActorCritic specifics: hyperparameter validation, step-size and σ modes, and a learning smoke test."""

import gymnasium as gym
import numpy as np
import pytest
from conftest import H_TOY, TOY
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor

from sb3_rkhs import RKHSActorCritic


def make_model(env=TOY, **kwargs) -> RKHSActorCritic:
    kwargs.setdefault("seed", 0)
    kwargs.setdefault("n_episodes", 4)
    return RKHSActorCritic("RKHSPolicy", env, **kwargs)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"gamma": 1.5}, "gamma must be in"),
        ({"gamma": 0.0}, "gamma must be in"),
        ({"n_episodes": 0}, "n_episodes must be an integer"),
        ({"max_centres": 0}, "max_centres must be an integer"),
        ({"n_step_candidates": 0}, "n_step_candidates must be an integer"),
        ({"sigma_init": -0.1}, "sigma_init must be positive"),
        ({"sigma_decay": 0.0}, "sigma_decay must be in"),
        ({"step_size": "bogus"}, "step_size must be one of"),
        ({"critic": "svm"}, "critic must be one of"),
        ({"tolerance": 2.0}, "tolerance is a relative KMP tolerance"),
        ({"policy_kwargs": {"bandwidth": -1.0}}, "bandwidth"),
        ({"policy_kwargs": {"bandwidth": [1.0, 2.0]}}, "bandwidth"),
        ({"policy_kwargs": {"kernel": "cosine"}}, "unknown kernel"),
        ({"policy_kwargs": {"B": [[1.0, 0.0], [0.0, 1.0]]}}, "B"),
        ({"policy_kwargs": {"B": [[-1.0]]}}, "B"),
    ],
)
def test_bad_hyperparameters_raise_clear_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        make_model(**kwargs)


def test_learns_toy_quickly():
    """Learning smoke test: the defaults reach 90% of Toy's optimum (16.96) within 4,000 env steps."""
    model = RKHSActorCritic("RKHSPolicy", TOY, seed=1)
    model.learn(4_000)
    eval_env = Monitor(gym.make(TOY))
    eval_env.reset(seed=123)
    mean, _ = evaluate_policy(model, eval_env, n_eval_episodes=20, deterministic=True)
    assert mean >= 0.9 * 16.96


def test_fixed_and_scheduled_step_sizes_and_sigma_modes():
    for kwargs in (
        {"step_size": 0.1},
        {"step_size": "lin_0.2"},
        {"sigma_mode": "schedule", "sigma_init": "lin_0.5"},
        {"sigma_mode": "gradient"},
        {"gradient": "natural"},
        {"critic": "kmp", "critic_max_centres": 30},
        {"baseline": "constant"},
    ):
        model = make_model(**kwargs)
        model.learn(2 * 4 * H_TOY)
        assert np.all(np.isfinite(model.policy.expansion.coefs)), kwargs
        assert np.all(model.policy.sigma > 0), kwargs


def test_sigma_schedule_follows_linear_schedule():
    model = make_model(sigma_mode="schedule", sigma_init="lin_0.5", sigma_min=0.01)
    model.learn(5 * 4 * H_TOY)
    # after the last iteration the remaining progress is 0: lin_0.5 gives 0, floored at sigma_min
    np.testing.assert_allclose(model.policy.sigma, 0.01 * model.policy.action_half_range)


def test_sigma_decay_is_geometric_and_floored():
    model = make_model(sigma_init=0.5, sigma_decay=0.5, sigma_min=0.1)
    model.learn(1)
    np.testing.assert_allclose(model.policy.sigma, [0.25])
    model.learn(2 * 4 * H_TOY)
    np.testing.assert_allclose(model.policy.sigma, [0.1])
