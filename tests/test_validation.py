"""Every hyperparameter and policy option is validated once, with a ValueError that names the problem:
the shared checks of :mod:`sb3_rkhs.common.validation`, the loop's hyperparameters for every
controller, each controller's own, and values changed on ``load``."""

import numpy as np
import pytest
from conftest import H_TOY, TOY

from sb3_rkhs import (
    ExpFamilyRKHSActorCritic,
    NaturalActorCritic,
    PaperRKHSActorCritic,
    ParametricActorCritic,
    RKHSActorCritic,
)
from sb3_rkhs.common.validation import check_choice, check_int, check_matrix, check_positive, check_real


# ---------------------------------------------------------------------------------------- the shared checks
def test_check_int_accepts_integers_at_or_above_the_minimum_only():
    assert check_int("n", 3, 1) == 3 and isinstance(check_int("n", np.int64(3), 1), int)
    for bad in (0, -1, 1.0, 2.5, True, "2", None):
        with pytest.raises(ValueError, match=r"n must be an integer >= 1, got"):
            check_int("n", bad, 1)


def test_check_choice_names_the_allowed_values():
    assert check_choice("mode", "a", ("a", "b")) == "a"
    for bad in ("c", None, 1):
        with pytest.raises(ValueError, match=r"mode must be one of \('a', 'b'\), got"):
            check_choice("mode", bad, ("a", "b"))


def test_check_real_intervals_and_refusals():
    assert check_real("g", 1.0, 0.0, 1.0, low_open=True) == 1.0
    assert check_real("g", np.float32(0.5), 0.0, 1.0) == 0.5
    for bad in (0.0, 1.5, np.nan, np.inf, True, "0.5", None):
        with pytest.raises(ValueError, match=r"g must be in \(0, 1\], got"):
            check_real("g", bad, 0.0, 1.0, low_open=True)
    with pytest.raises(ValueError, match=r"t must be in \[0, 1\), got 1"):
        check_real("t", 1, 0.0, 1.0, high_open=True)
    with pytest.raises(ValueError, match="r must be a finite number >= 0, got -1"):
        check_real("r", -1, 0.0, expected="a finite number >= 0")
    assert check_positive("s", 2) == 2.0
    for bad in (0.0, -1.0, np.nan):
        with pytest.raises(ValueError, match="s must be positive and finite"):
            check_positive("s", bad)


def test_check_matrix_shape_and_finiteness():
    np.testing.assert_array_equal(check_matrix([[1, 2]], "A", "(n, d)"), [[1.0, 2.0]])
    with pytest.raises(ValueError, match=r"A must be a 2-D array of shape \(n, d\), got shape \(3,\)"):
        check_matrix(np.ones(3), "A", "(n, d)")
    with pytest.raises(ValueError, match="A must contain only finite values"):
        check_matrix([[np.nan]], "A", "(n, d)")


# ---------------------------------------------------------------------------------------- every controller
@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"gamma": 0.0}, "gamma must be in"),
        ({"gamma": 1.01}, "gamma must be in"),
        ({"policy_kwargs": {"sigma_init": 0.0}}, "sigma_init must be a positive"),
        ({"policy_kwargs": {"sigma_init": -1.0}}, "sigma_init must be a positive"),
        ({"sigma_min": 0.0}, "sigma_min must be"),
        ({"n_threads": 0}, "n_threads must be an integer >= 1"),
        ({"bootstrap_truncated": "yes"}, "bootstrap_truncated must be True or False"),
        ({"policy_kwargs": {"kernel": "cosine"}}, "unknown kernel"),
        ({"policy_kwargs": {"bandwidth": -1.0}}, "bandwidth"),
    ],
)
def test_nonsensical_loop_hyperparameters_raise(algo, kwargs, match):
    with pytest.raises(ValueError, match=match):
        algo(**kwargs)


# ---------------------------------------------------------------------------------------- the paper's loop
@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"n_episodes": 0}, "n_episodes must be an integer >= 1"),
        ({"critic_max_centres": 0}, "critic_max_centres must be an integer >= 1"),
        ({"n_step_candidates": 0}, "n_step_candidates must be an integer >= 1"),
        ({"line_search_episodes": 0}, "line_search_episodes must be an integer >= 1"),
        ({"min_ess_fraction": 1.5}, "min_ess_fraction"),
        ({"critic_ridge": -1.0}, "critic_ridge must be positive"),
        ({"step_size": -0.1}, "step_size must be non-negative"),
        ({"step_size": "bogus"}, "step_size must be one of"),
        ({"sigma_mode": "random"}, "sigma_mode must be one of"),
        ({"sigma_decay": 0.0}, "sigma_decay must be in"),
        ({"sigma_mode": "schedule"}, "sigma_schedule is the σ schedule of sigma_mode='schedule'"),
        ({"sigma_schedule": "lin_0.5"}, "sigma_schedule is the σ schedule of sigma_mode='schedule'"),
        ({"sigma_mode": "schedule", "sigma_schedule": "exp_2"}, "sigma_schedule must be a float, a schedule"),
        ({"sigma_mode": "schedule", "sigma_schedule": 0.0}, "sigma_schedule must start positive"),
        ({"critic": "svm"}, "critic must be one of"),
        ({"baseline": "learned"}, "baseline must be one of"),
        ({"gradient": "mirror"}, "gradient must be one of"),
    ],
)
def test_nonsensical_paper_loop_hyperparameters_raise(paper_algo, kwargs, match):
    with pytest.raises(ValueError, match=match):
        paper_algo(**kwargs)


# ---------------------------------------------------------------------------------------- the trust region
@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"n_steps": 0}, "n_steps must be an integer >= 1"),
        ({"n_steps": None}, "give either n_steps"),
        ({"n_epochs": 0}, "n_epochs must be an integer >= 1"),
        ({"step_kl": 0.0}, "step_kl must be positive"),
        ({"target_kl": -1.0}, "target_kl must be positive"),
        ({"gae_lambda": 1.5}, "gae_lambda must be in"),
        ({"value_centres": 0}, "value_centres must be an integer >= 1"),
        ({"clip_range": -0.1}, "clip_range must be non-negative"),
        ({"sigma_lr": -1.0}, "sigma_lr must be non-negative"),
        ({"compression": "random"}, "compression must be one of"),
        ({"normalize_advantage": 1}, "normalize_advantage must be True or False"),
    ],
)
def test_nonsensical_trust_region_hyperparameters_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        RKHSActorCritic("RKHSPolicy", TOY, **kwargs)


def test_hyperparameters_changed_on_load_are_checked_and_take_effect(algo, tmp_path):
    model = algo()
    model.learn(2 * 4 * H_TOY)
    model.save(tmp_path / "model.zip")
    if algo.spec == "rkhs_ac":
        loaded = algo.cls.load(tmp_path / "model.zip", step_kl=0.05)
        assert loaded.step_kl == 0.05
    else:
        loaded = algo.cls.load(tmp_path / "model.zip", step_size=0.05)
        assert loaded._step_rule.schedule(1.0) == 0.05
    with pytest.raises(ValueError, match="gamma must be in"):
        algo.cls.load(tmp_path / "model.zip", gamma=2.0)


# ---------------------------------------------------------------------------------------- each controller's own
@pytest.mark.parametrize(
    "cls, policy, kwargs, match",
    [
        (RKHSActorCritic, "RKHSPolicy", {"max_centres": 0}, "max_centres must be an integer"),
        (PaperRKHSActorCritic, "RKHSPolicy", {"grad_max_centres": 0}, "grad_max_centres must be an integer"),
        (RKHSActorCritic, "RKHSPolicy", {"kmp_max_points": 0}, "kmp_max_points must be an integer"),
        (RKHSActorCritic, "RKHSPolicy", {"tolerance": 2.0}, "tolerance must be a relative KMP tolerance"),
        (
            PaperRKHSActorCritic,
            "RKHSPolicy",
            {"grad_tolerance": -1.0},
            "grad_tolerance must be a relative KMP tolerance",
        ),
        (RKHSActorCritic, "RKHSPolicy", {"policy_kwargs": {"bandwidth": [1.0, 2.0]}}, "bandwidth"),
        (RKHSActorCritic, "RKHSPolicy", {"policy_kwargs": {"bandwidth": "wide"}}, "bandwidth must be"),
        (RKHSActorCritic, "RKHSPolicy", {"policy_kwargs": {"bandwidth_scale": 0.0}}, "bandwidth_scale"),
        (RKHSActorCritic, "RKHSPolicy", {"policy_kwargs": {"B": [[1.0, 0.0], [0.0, 1.0]]}}, "B"),
        (RKHSActorCritic, "RKHSPolicy", {"policy_kwargs": {"B": [[-1.0]]}}, "B"),
        (
            ParametricActorCritic,
            "ParametricPolicy",
            {"policy_kwargs": {"n_centres": 0}},
            "n_centres must be an integer",
        ),
        (NaturalActorCritic, "ParametricPolicy", {"fisher_ridge": -1.0}, "fisher_ridge"),
        (ParametricActorCritic, "ParametricPolicy", {"policy_kwargs": {"init_scale": -1.0}}, "init_scale"),
        (NaturalActorCritic, "ParametricPolicy", {"gradient": "natural"}, "choose one"),
        (ParametricActorCritic, "ParametricPolicy", {"policy_kwargs": {"centres": "random"}}, "centres must be one of"),
        (
            ParametricActorCritic,
            "ParametricPolicy",
            {"policy_kwargs": {"centres": np.zeros((3, 1)), "n_centres": 4}},
            "shape",
        ),
        (ParametricActorCritic, "ParametricPolicy", {"n_centres": 3}, "n_centres is a policy option"),
        (
            ExpFamilyRKHSActorCritic,
            "ExpFamilyPolicy",
            {"policy_kwargs": {"action_grid": 1}},
            "action_grid must be an integer",
        ),
        (ExpFamilyRKHSActorCritic, "ExpFamilyPolicy", {"policy_kwargs": {"kernel": "matern32"}}, "product kernel"),
        (
            ExpFamilyRKHSActorCritic,
            "ExpFamilyPolicy",
            {"policy_kwargs": {"action_bandwidth": "auto"}},
            "action_bandwidth",
        ),
        (ExpFamilyRKHSActorCritic, "ExpFamilyPolicy", {"max_centres": 0}, "max_centres"),
    ],
)
def test_bad_controller_arguments_raise_clear_errors(cls, policy, kwargs, match):
    with pytest.raises((ValueError, TypeError), match=match):
        cls(policy, TOY, **kwargs)


@pytest.mark.parametrize("bad", [-1, 1.5, True, "10"])
def test_plot_interval_validation(bad):
    with pytest.raises(ValueError, match="plot_interval"):
        RKHSActorCritic("RKHSPolicy", TOY, plot_interval=bad)
