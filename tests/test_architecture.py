"""One learner per class: each declares exactly the arguments it uses, an argument of an unchosen rule
warns, the paper's settings on RKHSActorCritic build the paper's class, and ``policy.predict_values``
is the learner's fitted value function."""

import inspect
import warnings

import numpy as np
import pytest
from conftest import H_TOY, TOY

import sb3_rkhs
from sb3_rkhs import PAPER_SETTINGS, NaturalActorCritic, PaperRKHSActorCritic, ParametricActorCritic, RKHSActorCritic
from sb3_rkhs.common.base import LEARNERS


def own_arguments(cls: type) -> list[str]:
    return [name for name in inspect.signature(cls).parameters if name not in ("policy", "env")][
        : len(cls.hyperparameters)
    ]


@pytest.mark.parametrize("cls", [cls for cls in sb3_rkhs.ALGOS.values() if cls in LEARNERS.values()])
def test_the_signature_and_the_docs_are_the_declared_hyperparameters(cls):
    declared = [h.name for h in cls.hyperparameters]
    assert own_arguments(cls) == declared and len(set(declared)) == len(declared)
    for name in declared:
        assert f":param {name}:" in cls.__doc__ and f":param {name}:" in cls.__init__.__doc__
    defaults = {name: p.default for name, p in inspect.signature(cls).parameters.items()}
    assert all(defaults[h.name] == h.default for h in cls.hyperparameters if not callable(h.default))


def test_each_learner_has_only_its_own_rules_arguments():
    trust_region = set(inspect.signature(RKHSActorCritic).parameters)
    paper = set(inspect.signature(PaperRKHSActorCritic).parameters)
    assert {"step_kl", "target_kl", "n_epochs", "gae_lambda", "grad_centres"} <= trust_region - paper
    assert {"step_size", "min_ess_fraction", "critic", "baseline", "sigma_decay"} <= paper - trust_region
    assert "fisher_ridge" in inspect.signature(NaturalActorCritic).parameters
    assert "fisher_ridge" not in inspect.signature(ParametricActorCritic).parameters
    with pytest.raises(TypeError, match="fisher_ridge is an argument of NaturalActorCritic"):
        ParametricActorCritic("ParametricPolicy", TOY, fisher_ridge=0.1)


def test_a_subclass_keeps_its_own_constructor_and_the_argument_check():
    built: list[dict] = []

    class Recording(PaperRKHSActorCritic):
        def __init__(self, *args, note: str = "", **kwargs):
            built.append({"note": note, **kwargs})
            super().__init__(*args, **kwargs)

    model = Recording("RKHSPolicy", TOY, note="x", n_episodes=3)
    assert built == [{"note": "x", "n_episodes": 3}] and model.n_episodes == 3
    with pytest.raises(TypeError, match="fisher_ridge is an argument of NaturalActorCritic"):
        Recording("RKHSPolicy", TOY, fisher_ridge=0.1)


def test_an_argument_of_a_rule_that_is_not_chosen_warns_and_the_defaults_do_not():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        PaperRKHSActorCritic("RKHSPolicy", TOY)
        RKHSActorCritic("RKHSPolicy", TOY)
    with pytest.warns(UserWarning, match=r"min_ess_fraction=0.5 changes nothing: .* step_size='importance'"):
        PaperRKHSActorCritic("RKHSPolicy", TOY, step_size=0.1, min_ess_fraction=0.5)
    with pytest.warns(UserWarning, match=r"sigma_lr=0.3 changes nothing: .*sigma_mode='gradient' or 'natural'"):
        PaperRKHSActorCritic("RKHSPolicy", TOY, sigma_lr=0.3)
    with pytest.warns(UserWarning, match=r"tolerance=0.01 changes nothing: .*compression='kmp'"):
        RKHSActorCritic("RKHSPolicy", TOY, tolerance=0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        PaperRKHSActorCritic("RKHSPolicy", TOY, step_size="line_search", line_search_episodes=2)


def test_the_paper_settings_on_rkhs_actor_critic_build_the_paper_learner_with_a_warning():
    with pytest.warns(FutureWarning, match="PaperRKHSActorCritic"):
        old = RKHSActorCritic("RKHSPolicy", TOY, seed=0, **PAPER_SETTINGS)
    assert type(old) is PaperRKHSActorCritic
    new = PaperRKHSActorCritic("RKHSPolicy", TOY, seed=0)
    old.learn(5 * 10 * H_TOY)
    new.learn(5 * 10 * H_TOY)
    for name, value in new.policy.state_dict().items():
        np.testing.assert_array_equal(old.policy.state_dict()[name].numpy(), value.numpy(), err_msg=name)
    assert set(LEARNERS) >= {cls.__name__ for key, cls in sb3_rkhs.ALGOS.items() if key != "rkhs_sac"}


@pytest.mark.parametrize("cls", [RKHSActorCritic, PaperRKHSActorCritic])
def test_predict_values_is_the_fitted_value_function(cls, tmp_path):
    model = cls("RKHSPolicy", "Pendulum-v1", seed=0, n_episodes=2)
    with pytest.raises(RuntimeError, match="no value function yet"):
        model.policy.predict_values(np.zeros(3))
    model.learn(800)
    obs = np.random.default_rng(0).uniform(-1, 1, size=(7, 3))
    values = model.policy.predict_values(obs)
    assert values.shape == (7, 1) and model.policy.predict_values(obs[0]).shape == (1,)
    if cls is RKHSActorCritic:  # GAE's value function: mean + scale (κ(s, C) w + f(s)ᵀ u)
        v = model._value_function
        z = np.clip((obs - v.feature_mean) / v.feature_std, -v.clip, v.clip)
        features = np.hstack([z, np.ones((7, 1))])
        expected = v.mean + v.scale * (v.kernel(obs, v.centres) @ v.weights + features @ v.linear_weights)
    else:  # the paper's kernel baseline: mean + κ(s, C) w on the critic's points
        gram = model.policy.state_gram(obs, model._value_centres)
        expected = model._value_mean + gram @ model._value_weights
    np.testing.assert_allclose(values[:, 0], expected, rtol=1e-10)
    assert np.std(values) > 0
    # a loaded model has the same value function
    model.save(tmp_path / "model.zip")
    loaded = cls.load(tmp_path / "model.zip")
    np.testing.assert_allclose(loaded.policy.predict_values(obs), values, rtol=1e-12)


def test_nats_ess_floor_is_used():
    """The ESS floor of the importance line search changes what Nat learns (in a 3,000-step Pendulum-v1
    run Nat makes two updates whose chosen steps clear every floor, so that run cannot show it)."""
    weights = {}
    for fraction in (0.075, 0.3, 0.9):
        model = NaturalActorCritic("ParametricPolicy", TOY, seed=0, min_ess_fraction=fraction).learn(3000)
        weights[fraction] = model.policy.weights.copy()
    assert not np.allclose(weights[0.075], weights[0.3]) and not np.allclose(weights[0.9], weights[0.3])
