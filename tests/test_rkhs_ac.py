"""The RKHS learners' specifics: the paper's step-size and σ modes (PaperRKHSActorCritic), and a learning smoke
test of RKHSActorCritic's defaults."""

import gymnasium as gym
import numpy as np
from conftest import H_TOY, TOY
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor

from sb3_rkhs import PaperRKHSActorCritic, RKHSActorCritic


def make_model(env=TOY, **kwargs) -> PaperRKHSActorCritic:
    """The paper's learner (4 episodes per batch), whose step and σ rules these tests vary."""
    options = {"seed": 0, "n_episodes": 4, **kwargs}
    return PaperRKHSActorCritic("RKHSPolicy", env, **options)


def test_learns_toy_quickly():
    """Learning smoke test: the defaults reach 95% of Toy's optimum (16.96) within 10,000 env steps (3 s)."""
    model = RKHSActorCritic("RKHSPolicy", TOY, seed=1)
    model.learn(10_000)
    eval_env = Monitor(gym.make(TOY))
    eval_env.reset(seed=123)
    mean, _ = evaluate_policy(model, eval_env, n_eval_episodes=20, deterministic=True)
    assert mean >= 0.95 * 16.96


def test_fixed_and_scheduled_step_sizes_and_sigma_modes():
    for kwargs in (
        {"step_size": 0.1},
        {"step_size": "lin_0.2"},
        {"sigma_mode": "schedule", "sigma_schedule": "lin_0.5"},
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
    model = make_model(sigma_mode="schedule", sigma_schedule="lin_0.5", sigma_min=0.01)
    model.learn(5 * 4 * H_TOY)
    # after the last iteration the remaining progress is 0: lin_0.5 gives 0, floored at sigma_min
    np.testing.assert_allclose(model.policy.sigma, 0.01 * model.policy.action_half_range)


def test_sigma_decay_is_geometric_and_floored():
    model = make_model(sigma_decay=0.5, sigma_min=0.1, policy_kwargs={"sigma_init": 0.5})
    model.learn(1)
    np.testing.assert_allclose(model.policy.sigma, [0.25])
    model.learn(2 * 4 * H_TOY)
    np.testing.assert_allclose(model.policy.sigma, [0.1])
