"""The default learner's pieces against independent computations: GAE on hand-made trajectories,
batches of env steps that cross episodes, the step budget, the kernel value function, the natural
regression and the KL step, backward elimination, the linear part's statistics, and the paper's
setting reproducing its Toy curve number for number."""

import copy
import dataclasses

import gymnasium as gym
import numpy as np
import pytest
from conftest import H_TOY, TOY
from scipy.integrate import quad
from scipy.stats import norm
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.env_util import make_vec_env

from sb3_rkhs import PaperRKHSActorCritic, RKHSActorCritic
from sb3_rkhs.common.advantages import GAEEstimator
from sb3_rkhs.common.collectors import StepCollector
from sb3_rkhs.common.critic import fit_value_function, standardised_features
from sb3_rkhs.common.rollout import EpisodeBatch, gae_advantages
from sb3_rkhs.common.trust_region import (
    ADVANTAGE_SCALES,
    AdvantageMoments,
    NaturalRegression,
    clipped_weights,
    gaussian_kl,
    kl_step,
)
from sb3_rkhs.experiments.curves import CurveCallback
from sb3_rkhs.kernels import ScalarKernel
from sb3_rkhs.matching_pursuit import backward_elimination


def segments(lengths, terminated) -> EpisodeBatch:
    """A batch of segments of the given lengths with rewards 1, 2, 3, ... and 1-D states 0.1 t."""
    n = sum(lengths)
    ids = np.repeat(np.arange(len(lengths)), lengths)
    steps = np.concatenate([np.arange(k) for k in lengths])
    return EpisodeBatch(
        observations=0.1 * np.arange(n)[:, None],
        actions=np.zeros((n, 1)),
        rewards=np.arange(1.0, n + 1.0),
        episode_ids=ids,
        timesteps=steps,
        terminated=np.asarray(terminated),
        final_observations=np.ones((len(lengths), 1)),
    )


# ---------------------------------------------------------------------------------------- GAE(λ)
def test_gae_on_a_short_trajectory_by_hand():
    """Two segments: one terminated after 3 steps (V after it is 0), one cut after 2 (bootstrapped with V)."""
    batch = segments([3, 2], [True, False])
    values = np.array([0.5, -1.0, 2.0, 1.5, 0.25])
    bootstrap = np.array([99.0, 4.0])  # the terminated segment's is ignored
    gamma, lam = 0.9, 0.8
    advantages, returns = gae_advantages(batch, values, bootstrap, gamma, lam)
    r, v = batch.rewards, values
    # segment 0: δ_2 = r_2 − V_2 (termination), δ_1 = r_1 + γ V_2 − V_1, δ_0 = r_0 + γ V_1 − V_0
    d = [r[0] + gamma * v[1] - v[0], r[1] + gamma * v[2] - v[1], r[2] - v[2]]
    a2 = d[2]
    a1 = d[1] + gamma * lam * a2
    a0 = d[0] + gamma * lam * a1
    # segment 1: δ_4 = r_4 + γ · 4.0 − V_4 (bootstrap), δ_3 = r_3 + γ V_4 − V_3
    e4 = r[4] + gamma * 4.0 - v[4]
    e3 = r[3] + gamma * v[4] - v[3] + gamma * lam * e4
    np.testing.assert_allclose(advantages, [a0, a1, a2, e3, e4], rtol=1e-12)
    np.testing.assert_allclose(returns, advantages + values, rtol=1e-12)


def test_gae_with_lambda_one_is_the_bootstrapped_return_minus_v_and_zero_is_the_td_error():
    batch = segments([4], [False])
    values = np.array([1.0, 2.0, -1.0, 0.5])
    gamma = 0.95
    monte_carlo, _ = gae_advantages(batch, values, np.array([3.0]), gamma, 1.0)
    rewards = batch.rewards
    expected = [
        sum(gamma**k * rewards[t + k] for k in range(4 - t)) + gamma ** (4 - t) * 3.0 - values[t] for t in range(4)
    ]
    np.testing.assert_allclose(monte_carlo, expected, rtol=1e-12)
    td, _ = gae_advantages(batch, values, np.array([3.0]), gamma, 0.0)
    next_values = np.append(values[1:], 3.0)
    np.testing.assert_allclose(td, rewards + gamma * next_values - values, rtol=1e-12)


# ---------------------------------------------------------------------------------------- batches of steps
class StepCounter(gym.Wrapper):
    """Toy whose observation is the step count within the episode (so segments can be checked)."""

    def reset(self, **kwargs):
        self.t = 0
        _, info = self.env.reset(**kwargs)
        return np.array([0.0], dtype=np.float32), info

    def step(self, action):
        _, reward, terminated, truncated, info = self.env.step(action)
        self.t += 1
        return np.array([float(self.t)], dtype=np.float32), reward, terminated, truncated, info


def collected(model: RKHSActorCritic, n_batches: int) -> list[EpisodeBatch]:
    callback = CallbackList([])
    callback.init_callback(model)
    model._setup_learn(10**6, None)
    model._steps_per_env = model._collector.plan(10**6, model.env.num_envs)
    return [model.collect_rollouts(callback) for _ in range(n_batches)]


def test_batches_of_steps_cross_episode_boundaries():
    """30-step batches on 20-step episodes: [20 (time limit), 10 (cut)], then [10 (time limit), 20 (cut)]."""
    model = RKHSActorCritic("RKHSPolicy", StepCounter(gym.make(TOY)), n_steps=30, seed=0)
    first, second = collected(model, 2)
    np.testing.assert_array_equal(first.episode_lengths, [20, 10])
    np.testing.assert_array_equal(first.observations[:, 0], np.concatenate([np.arange(20), np.arange(10)]))
    np.testing.assert_array_equal(first.timesteps, np.concatenate([np.arange(20), np.arange(10)]))
    np.testing.assert_array_equal(first.terminated, [False, False])  # a time limit, then the batch's cut
    np.testing.assert_array_equal(first.final_observations[:, 0], [20.0, 10.0])  # the next observation
    # the cut episode continues in the next batch, from the observation it was cut at
    np.testing.assert_array_equal(second.episode_lengths, [10, 20])
    assert second.observations[0, 0] == 10.0
    np.testing.assert_array_equal(second.final_observations[:, 0], [20.0, 20.0])
    assert model.num_timesteps == 60


def test_batches_of_steps_with_several_envs_hold_each_envs_segments():
    env = make_vec_env(TOY, n_envs=3, seed=0, wrapper_class=StepCounter)
    model = RKHSActorCritic("RKHSPolicy", env, n_steps=25, seed=0)
    (batch,) = collected(model, 1)
    assert batch.n_steps == 75 and model.num_timesteps == 75
    np.testing.assert_array_equal(batch.episode_lengths, [20, 5] * 3)  # env-major: each env's two segments
    np.testing.assert_array_equal(batch.observations[20:25, 0], np.arange(5))


def test_a_time_limit_is_terminal_when_not_bootstrapped():
    model = RKHSActorCritic("RKHSPolicy", StepCounter(gym.make(TOY)), n_steps=30, seed=0, bootstrap_truncated=False)
    (batch,) = collected(model, 1)
    np.testing.assert_array_equal(batch.terminated, [True, False])  # the time limit ends; the cut still bootstraps


class StepLocals(BaseCallback):
    """Records what a callback sees at each env step, as SB3's callbacks read it."""

    def __init__(self) -> None:
        super().__init__()
        self.rewards: list[np.ndarray] = []
        self.dones: list[np.ndarray] = []

    def _on_step(self) -> bool:
        self.rewards.append(np.array(self.locals["rewards"], dtype=float))
        self.dones.append(np.array(self.locals["dones"]))
        return True


@pytest.mark.parametrize("batches", [dict(n_steps=50), dict(n_steps=None, n_episodes=2)])
def test_callbacks_see_each_steps_rewards_in_both_batch_modes(batches):
    env = make_vec_env(TOY, n_envs=2, seed=0)
    model = RKHSActorCritic("RKHSPolicy", env, seed=0, **batches)
    seen = StepLocals()
    model.learn(200, callback=seen)
    assert len(seen.rewards) == model.num_timesteps // 2
    assert all(r.shape == (2,) and d.shape == (2,) for r, d in zip(seen.rewards, seen.dones, strict=True))
    # the rewards the callback saw, summed per finished episode, are the Monitor's episode returns
    returns, totals = [], np.zeros(2)
    for rewards, dones in zip(seen.rewards, seen.dones, strict=True):
        totals += rewards
        for e in np.flatnonzero(dones):
            returns.append(totals[e])
            totals[e] = 0.0
    monitored = [info["r"] for info in model.ep_info_buffer]
    np.testing.assert_allclose(sorted(returns[-len(monitored) :]), sorted(monitored), rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("budget", [300, 1_000, 4_000, 10_000, 50_000])
def test_learn_runs_at_most_five_percent_more_steps_than_asked(budget):
    model = RKHSActorCritic("RKHSPolicy", TOY, seed=0, n_epochs=1, max_centres=20, grad_centres=10, value_centres=20)
    model.learn(budget)
    assert budget <= model.num_timesteps <= 1.05 * budget, model.num_timesteps


@pytest.mark.parametrize(
    ("budget", "n_envs", "per_env"),
    [
        (300, 1, 150),
        (10_000, 1, 250),
        (20_000, 1, 500),
        (30_000, 1, 750),
        (50_000, 1, 1021),
        (100_000, 1, 1021),
        (100_000, 4, 256),
        (1_001, 2, 126),
    ],
)
def test_the_auto_batch_evens_out_the_budget(budget, n_envs, per_env):
    """k = ceil(budget / b) batches of ceil(budget / k) steps, b = min(1024, max(256, budget // 40)):
    the batches end within k steps (per env) of the budget, never a whole batch beyond it."""
    model = RKHSActorCritic("RKHSPolicy", make_vec_env(TOY, n_envs=n_envs, seed=0), seed=0)
    assert model._collector.plan(budget, n_envs) == per_env
    aim = min(1024, max(256, budget // 40))
    n_batches = -(-budget // (per_env * n_envs))
    assert n_batches == -(-budget // aim)
    assert budget <= n_batches * per_env * n_envs < budget + n_batches * n_envs
    fixed = StepCollector(256, bootstrap_truncated=True)  # an integer n_steps is kept, as in PPO
    assert fixed.plan(budget, n_envs) == 256


def test_the_paper_setting_keeps_whole_episodes():
    model = PaperRKHSActorCritic("RKHSPolicy", TOY, seed=0)
    model.learn(1_000)
    assert model.num_timesteps == 1_000  # five batches of 10 whole 20-step episodes
    model.learn(1_010)
    assert model.num_timesteps == 1_200


# ---------------------------------------------------------------------------------------- the value function
def test_value_function_is_the_subset_of_regressors_ridge_solution():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(60, 2))
    y = np.sin(X[:, 0]) + X[:, 1] ** 2 + 3.0
    kernel = ScalarKernel("rbf", np.array([0.7, 1.1]))
    value, r2 = fit_value_function(kernel, X, y, n_centres=15, ridge=1e-2, rng=np.random.default_rng(1))
    centres = value.centres
    assert centres.shape == (15, 2) and all(any(np.array_equal(c, x) for x in X) for c in centres)
    # brute force: minimise ‖t − Φθ‖²/N + ridge (wᵀ K_CC w + ‖u‖²) on the standardised targets
    t = (y - y.mean()) / y.std()
    phi = np.hstack([kernel(X, centres), standardised_features(X, X.mean(0), X.std(0), 5.0)])
    penalty = np.zeros((18, 18))
    penalty[:15, :15] = kernel(centres)
    penalty[15:, 15:] = np.eye(3)
    theta = np.linalg.solve(phi.T @ phi / 60 + 1e-2 * penalty, phi.T @ t / 60)
    np.testing.assert_allclose(value(X), y.mean() + y.std() * phi @ theta, rtol=1e-5, atol=1e-6)
    assert 0.8 < r2 <= 1.0


@pytest.mark.parametrize("value_batches", [1, 2, 3])
def test_the_value_function_is_fitted_on_the_latest_batches_lambda_returns(value_batches):
    """Each fit's V is the ridge fit on the λ-returns of the last ``value_batches`` batches (oldest
    first, each with the targets of its own call), and the history it hands on holds just those."""
    kernel = ScalarKernel("rbf", np.array([0.8]))
    estimator = GAEEstimator(0.9, 0.8, 12, 1e-3, True, False, value_batches)
    rng = np.random.default_rng(4)
    value, history, seen = None, (), []
    for k, lengths in enumerate([[7, 5], [6, 9], [4, 8], [10, 3]]):
        batch = segments(lengths, [True, False])
        batch = dataclasses.replace(batch, observations=batch.observations + 0.37 * k)
        before = value
        draw = copy.deepcopy(rng)
        fit, value, history = estimator.fit(batch, value, kernel, rng, history)
        values = np.zeros(batch.n_steps) if before is None else before(batch.observations)
        bootstrap = np.zeros(2) if before is None else before(batch.final_observations)
        advantages, targets = gae_advantages(batch, values, bootstrap, 0.9, 0.8)
        np.testing.assert_allclose(fit.advantages, advantages, rtol=1e-12)
        seen.append((batch.observations, targets))
        kept = seen[-value_batches:]
        assert len(history) == len(kept)
        X = np.concatenate([o for o, _ in kept])
        y = np.concatenate([t for _, t in kept])
        expected, _ = fit_value_function(kernel, X, y, 12, 1e-3, draw)
        np.testing.assert_array_equal(value.centres, expected.centres)
        np.testing.assert_allclose(value(X), expected(X), rtol=1e-10, atol=1e-10)
        for part, (o, t) in zip(history, kept, strict=True):
            np.testing.assert_array_equal(part.observations, o)
            np.testing.assert_allclose(part.targets, t, rtol=1e-12)


def test_value_batches_must_be_a_positive_integer():
    with pytest.raises(ValueError, match="value_batches must be an integer >= 1"):
        RKHSActorCritic("RKHSPolicy", TOY, value_batches=0)


# ---------------------------------------------------------------------------------------- the advantages' scale
def test_the_running_scale_is_the_root_mean_square_of_the_batch_deviations():
    stds = np.random.default_rng(6).lognormal(size=12)
    moments = AdvantageMoments()
    assert moments.scale == 0.0
    for k, std in enumerate(stds):
        moments = moments.add(float(std))
        assert moments.n_batches == k + 1
        assert moments.scale == pytest.approx(np.sqrt(np.mean(stds[: k + 1] ** 2)), rel=1e-12)


def _record_the_updates(model: RKHSActorCritic) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Lists that fill with each batch's advantages as estimated and as the steps receive them."""
    estimated: list[np.ndarray] = []
    received: list[np.ndarray] = []
    fit, update = model._estimator.fit, model._trust_region_update

    def recording_fit(*args, **kwargs):
        out = fit(*args, **kwargs)
        estimated.append(out[0].advantages.copy())
        return out

    def recording_update(batch, advantages):
        received.append(advantages.copy())
        return update(batch, advantages)

    model._estimator.fit = recording_fit
    model._trust_region_update = recording_update
    return estimated, received


@pytest.mark.parametrize("scale", ["batch", "running"])
def test_the_steps_receive_the_advantages_centred_and_divided_by_their_scale(scale):
    model = RKHSActorCritic("RKHSPolicy", TOY, n_steps=80, seed=0, advantage_scale=scale)
    estimated, received = _record_the_updates(model)
    model.learn(8 * 80)
    assert len(estimated) == len(received) == 8
    stds = np.array([np.std(a) for a in estimated])
    differs = 0
    for k, (a, r) in enumerate(zip(estimated, received, strict=True)):
        expected = stds[k] if scale == "batch" else np.sqrt(np.mean(stds[: k + 1] ** 2))
        differs += not np.isclose(expected, stds[k], rtol=1e-3)
        np.testing.assert_allclose(r, (a - a.mean()) / expected, rtol=1e-12, atol=1e-15)
    assert differs == (0 if scale == "batch" else 7)  # the batches' deviations differ, so the scales do


def test_without_normalisation_the_steps_receive_the_advantages_as_estimated():
    model = RKHSActorCritic("RKHSPolicy", TOY, n_steps=80, seed=0, normalize_advantage=False)
    estimated, received = _record_the_updates(model)
    model.learn(2 * 80)
    for a, r in zip(estimated, received, strict=True):
        np.testing.assert_array_equal(a, r)


def test_the_scale_sets_sigmas_step_alone():
    """The mean's steps have a fixed KL, so they do not depend on the advantages' scale: with σ held
    (sigma_lr = 0) the running scale learns the same mean as the batch's own; with σ learnt, σ's
    steps differ."""
    obs = np.linspace(-4.0, 4.0, 33, dtype=np.float32)[:, None]
    means, sigmas = {}, {}
    for sigma_lr in (0.0, 0.2):
        for scale in ADVANTAGE_SCALES:
            model = RKHSActorCritic("RKHSPolicy", TOY, n_steps=80, seed=0, sigma_lr=sigma_lr, advantage_scale=scale)
            model.learn(6 * 80)
            means[sigma_lr, scale], sigmas[sigma_lr, scale] = model.policy.mean(obs), model.policy.sigma
    np.testing.assert_allclose(means[0.0, "running"], means[0.0, "batch"], rtol=1e-9, atol=1e-9)
    assert not np.allclose(sigmas[0.2, "running"], sigmas[0.2, "batch"], rtol=1e-6, atol=0.0)


def test_the_advantage_scale_is_checked():
    for bad in ("running_mean", 1.0, None):
        with pytest.raises(ValueError, match="advantage_scale must be one of"):
            RKHSActorCritic("RKHSPolicy", TOY, advantage_scale=bad)
    with pytest.warns(UserWarning, match="advantage_scale='batch' changes nothing"):
        RKHSActorCritic("RKHSPolicy", TOY, advantage_scale="batch", normalize_advantage=False)


@pytest.mark.reproducibility
def test_the_running_scale_and_the_value_history_are_saved_with_the_model(tmp_path):
    """Whole-episode batches: N steps, save, load, N more == 2N steps in one go, with both pieces of
    state between batches in use (the advantages' running scale and the value function's history)."""
    kwargs = {"n_episodes": 4, "advantage_scale": "running", "value_batches": 2, "seed": 5}
    n = 3 * 4 * H_TOY
    whole = RKHSActorCritic("RKHSPolicy", gym.make(TOY), **kwargs)
    whole.learn(2 * n)
    first = RKHSActorCritic("RKHSPolicy", gym.make(TOY), **kwargs)
    first.learn(n)
    first.save(tmp_path / "half.zip")
    second = RKHSActorCritic.load(tmp_path / "half.zip", env=gym.make(TOY))
    assert second._advantage_moments == first._advantage_moments
    assert second._advantage_moments.n_batches == 3
    assert len(second._value_history) == 2
    second.learn(n, reset_num_timesteps=False)
    assert second.num_timesteps == whole.num_timesteps
    assert second._advantage_moments == whole._advantage_moments
    obs = np.linspace(-4.0, 4.0, 33, dtype=np.float32)[:, None]
    np.testing.assert_array_equal(second.policy.mean(obs), whole.policy.mean(obs))
    np.testing.assert_array_equal(second.policy.sigma, whole.policy.sigma)


# ---------------------------------------------------------------------------------------- the natural step
def test_natural_regression_is_the_inverse_fisher_times_the_gradient():
    """Brute force over the (p·m) coefficients: F = E[Jᵀ Σ⁻¹ J] with J = ∂μ/∂θ, g = E[Jᵀ Σ⁻¹ w (a − μ)],
    and the ridge on the Fisher, ridge · R ⊗ Σ⁻¹."""
    rng = np.random.default_rng(2)
    n, p, m = 40, 4, 2
    phi = rng.normal(size=(n, p))
    penalty = np.cov(rng.normal(size=(p, 8))) + np.eye(p)
    sigma = np.array([0.3, 1.7])
    weights, residuals = rng.normal(size=n), rng.normal(size=(n, m))
    coefficients = NaturalRegression(phi, penalty, 0.05).coefficients(weights, residuals)
    inv_cov = np.diag(sigma**-2.0)
    jac = np.einsum("tp,kl->tkpl", phi, np.eye(m)).reshape(n, m, p * m)  # θ = vec(β) row-major: θ[i·m + k] = β_ik
    fisher = np.einsum("tkp,kl,tlq->pq", jac, inv_cov, jac) / n + 0.05 * np.kron(penalty, inv_cov)
    gradient = np.einsum("tkp,kl,tl->p", jac, inv_cov, weights[:, None] * residuals) / n
    np.testing.assert_allclose(coefficients.reshape(-1), np.linalg.solve(fisher, gradient), rtol=1e-8, atol=1e-12)


def test_the_kl_step_has_exactly_the_kl_asked_for():
    rng = np.random.default_rng(3)
    mean, delta, log_sigma = rng.normal(size=(30, 2)), rng.normal(size=(30, 2)), np.log([0.4, 1.3])
    eta = kl_step(delta, np.exp(log_sigma), 0.01)
    assert gaussian_kl(mean, log_sigma, mean + eta * delta, log_sigma) == pytest.approx(0.01, rel=1e-12)
    assert kl_step(np.zeros((3, 2)), np.ones(2), 0.01) is None


def test_gaussian_kl_against_numerical_integration():
    m1, s1, m2, s2 = 0.3, 0.7, -0.4, 1.6
    integral, _ = quad(lambda x: norm.pdf(x, m1, s1) * (norm.logpdf(x, m1, s1) - norm.logpdf(x, m2, s2)), -15, 15)
    assert gaussian_kl(np.array([[m1]]), np.log([s1]), np.array([[m2]]), np.log([s2])) == pytest.approx(
        integral, rel=1e-8
    )


def test_clipped_weights_drop_the_samples_that_left_the_range_in_their_advantages_direction():
    ratio = np.array([1.3, 1.3, 0.7, 0.7, 1.1])
    advantages = np.array([2.0, -2.0, 2.0, -2.0, 1.0])
    weights, clipped = clipped_weights(ratio, advantages, 0.2)
    np.testing.assert_array_equal(clipped, [True, False, False, True, False])
    np.testing.assert_allclose(weights, [0.0, -2.6, 1.4, 0.0, 1.1])


def test_a_trust_region_step_moves_the_mean_by_the_natural_step_of_kl_step_kl():
    """One epoch of the default learner on a batch: the mean at the batch's states moves by η Φ β, with β
    the natural regression of the normalised advantages and η the KL step, and the KL is step_kl."""
    model = RKHSActorCritic("RKHSPolicy", TOY, n_steps=80, n_epochs=1, seed=0, sigma_lr=0.0)  # σ stays as it is
    model.learn(80)  # a first update: the policy has centres and a linear part
    (batch,) = collected(model, 1)
    model._prepare_policy(batch)
    advantages = np.random.default_rng(4).normal(size=batch.n_steps)
    obs = batch.observations
    before = model.policy.mean(obs)
    state = model._rng.bit_generator.state
    basis = model._increment_basis(batch)  # the same draw of the new centres as the update's below
    model._rng.bit_generator.state = state
    scaled = (advantages - advantages.mean()) / advantages.std()  # as the update hands them to the steps
    model._trust_region_update(batch, scaled)
    beta = NaturalRegression(basis.features, basis.penalty, model.grad_ridge).coefficients(
        scaled, batch.actions - before
    )
    delta = basis.features @ beta
    eta = kl_step(delta, model.policy.sigma, model.step_kl)
    after = model.policy.mean(obs)
    if model.policy.n_centres <= model.max_centres:  # not compressed: the step is exact
        np.testing.assert_allclose(after - before, eta * delta, rtol=1e-7, atol=1e-9)
    log_sigma = model.policy.log_sigma
    assert gaussian_kl(before, log_sigma, after, log_sigma) == pytest.approx(model.step_kl, rel=1e-3)


def _one_step_change(step_kl_scaling: str, rms: float) -> tuple[np.ndarray, float, float]:
    """The change of the mean at a batch's states after one natural step on advantages of root mean
    square ``rms``, its KL, and the learner's ``step_kl``."""
    model = RKHSActorCritic(
        "RKHSPolicy", TOY, n_steps=80, n_epochs=1, seed=0, sigma_lr=0.0, step_kl_scaling=step_kl_scaling
    )
    model.learn(80)
    (batch,) = collected(model, 1)
    model._prepare_policy(batch)
    advantages = np.random.default_rng(4).normal(size=batch.n_steps)
    advantages = rms * (advantages - advantages.mean()) / advantages.std()
    before = model.policy.mean(batch.observations)
    model._trust_region_update(batch, advantages)
    after = model.policy.mean(batch.observations)
    log_sigma = model.policy.log_sigma
    return after - before, gaussian_kl(before, log_sigma, after, log_sigma), model.step_kl


@pytest.mark.parametrize("rms", [0.5, 0.1, 2.0])
def test_advantage_scaled_steps_have_the_kl_of_step_kl_times_the_squared_rms_capped_at_one(rms):
    """The same batch, the same advantages: a fixed KL moves the mean by the step of KL step_kl whatever
    the advantages' size; with step_kl_scaling="advantage" the step is min(1, rms) times as long (the
    KL is quadratic in it), so its KL is step_kl · min(1, rms)²."""
    fixed, fixed_kl, step_kl = _one_step_change("fixed", rms)
    scaled, scaled_kl, _ = _one_step_change("advantage", rms)
    factor = min(1.0, rms)
    assert fixed_kl == pytest.approx(step_kl, rel=1e-3)
    assert scaled_kl == pytest.approx(step_kl * factor**2, rel=1e-3)
    np.testing.assert_allclose(scaled, factor * fixed, rtol=1e-6, atol=1e-9)


def test_the_step_kl_scaling_is_the_running_scales_and_is_checked():
    model = RKHSActorCritic("RKHSPolicy", TOY, step_kl_scaling="advantage", step_kl=0.004)
    advantages = np.array([-0.3, 0.1, 0.2])  # centred; their root mean square is their std
    assert model._step_kl(advantages) == pytest.approx(0.004 * np.mean(advantages**2), rel=1e-12)
    assert model._step_kl(10.0 * advantages) == 0.004
    assert RKHSActorCritic("RKHSPolicy", TOY, step_kl=0.004)._step_kl(advantages) == 0.004
    with pytest.raises(ValueError, match="step_kl_scaling must be one of"):
        RKHSActorCritic("RKHSPolicy", TOY, step_kl_scaling="adaptive")
    with pytest.raises(ValueError, match="needs normalize_advantage=True"):
        RKHSActorCritic("RKHSPolicy", TOY, step_kl_scaling="advantage", normalize_advantage=False)
    with pytest.warns(UserWarning, match="step_kl_scaling='advantage' changes nothing"):
        batch_scaled = RKHSActorCritic("RKHSPolicy", TOY, step_kl_scaling="advantage", advantage_scale="batch")
    assert batch_scaled._step_kl(advantages) == batch_scaled.step_kl


# ---------------------------------------------------------------------------------------- compression
def test_backward_elimination_drops_the_column_brute_force_would():
    rng = np.random.default_rng(5)
    G, Y = rng.normal(size=(30, 6)), rng.normal(size=(30, 2))
    ridge = 1e-3
    lam = ridge * 30

    def residual(columns):
        A = G[:, columns]
        coefs = np.linalg.solve(A.T @ A + lam * np.eye(len(columns)), A.T @ Y)
        return float(np.sum((Y - A @ coefs) ** 2) + lam * np.sum(coefs**2)), coefs

    result = backward_elimination(G, Y, budget=5, ridge=ridge, rounds=1)
    costs = [residual([c for c in range(6) if c != j])[0] for j in range(6)]
    assert list(result.indices) == [c for c in range(6) if c != int(np.argmin(costs))]
    np.testing.assert_allclose(result.coefs, residual(list(result.indices))[1], rtol=1e-8)
    # several rounds down to a small budget keep it, and refit exactly on the kept columns
    small = backward_elimination(G, Y, budget=2, ridge=ridge, rounds=3)
    assert small.indices.size == 2
    np.testing.assert_allclose(small.coefs, residual(list(small.indices))[1], rtol=1e-8)


# ---------------------------------------------------------------------------------------- the linear part
def test_refreshing_the_statistics_keeps_the_linear_part_the_same_function():
    model = RKHSActorCritic("RKHSPolicy", TOY, n_steps=80, seed=0)
    model.learn(3 * 80)
    policy = model.policy
    policy.linear_weights = np.random.default_rng(6).normal(size=policy.linear_weights.shape)
    states = np.linspace(-1, 1, 9)[:, None]
    linear_before = policy.linear_features(states) @ policy.linear_weights
    policy.observe(np.random.default_rng(7).normal(2.0, 3.0, size=(500, 1)))  # states far from the first ones
    assert policy.statistics_drift() > model.drift_tolerance
    previous = policy.refresh_statistics()
    np.testing.assert_allclose(policy.linear_features(states) @ policy.linear_weights, linear_before, rtol=1e-10)
    assert previous is not None and not np.array_equal(previous.kernel.scalar.bandwidth, policy.bandwidth)


def test_refitting_the_linear_part_at_points_keeps_its_values_where_the_clip_binds():
    """Given points, the refresh refits W as the least-squares affine fit of the old values at the
    points, clipped ones included, which fits them better than the exact re-expression."""
    model = RKHSActorCritic("RKHSPolicy", TOY, n_steps=80, seed=0)
    model.learn(80)
    policy = model.policy
    policy.feature_mean, policy.feature_std = np.array([0.0]), np.array([0.5])
    policy.linear_weights = np.array([[2.0], [0.5]])
    points = np.linspace(-4.0, 4.0, 41)[:, None]  # the old z = 2s is clipped beyond |s| = 2.5
    old = policy.linear_features(points) @ policy.linear_weights
    assert np.any(np.abs(points / 0.5) > policy.clip_observations)
    policy.state_statistics.mean, policy.state_statistics.var = np.array([1.0]), np.array([4.0])
    exact = copy.deepcopy(policy)
    exact.refresh_statistics()
    policy.refresh_statistics(points)
    np.testing.assert_array_equal(policy.feature_std, [2.0])
    # the least-squares refit is the best affine fit of the old (clipped, piecewise-linear) values
    features = policy.linear_features(points)
    best = np.linalg.lstsq(features, old, rcond=None)[0]
    np.testing.assert_allclose(policy.linear_weights, best, rtol=1e-4, atol=1e-6)
    lsq_error = np.abs(features @ policy.linear_weights - old).max()
    exact_error = np.abs(exact.linear_features(points) @ exact.linear_weights - old).max()
    assert lsq_error < exact_error


def test_the_compatible_kernel_of_the_linear_part():
    """With a linear part, the compatible features of W are f(s) ⊗ z: their Gram adds (f fᵀ) ∘ (z zᵀ)."""
    model = PaperRKHSActorCritic("RKHSPolicy", TOY, n_episodes=4, seed=0, policy_kwargs={"linear": True})
    model.learn(80)
    (batch,) = collected(model, 1)
    obs, noise = batch.observations, model.policy.standardized_noise(batch.observations, batch.actions)
    gram = model._compatible_factors(batch).gram(None, None, model.policy.state_gram(obs))
    features = model.policy.linear_features(obs)
    expected = (model.policy.state_gram(obs) + features @ features.T) * (noise @ noise.T)
    np.testing.assert_allclose(gram, expected, rtol=1e-12)


# ---------------------------------------------------------------------------------------- the paper's setting
#: the Toy curve of the paper's setting, seed 0 (the previous defaults), recorded before the trust
#: region became the default: deterministic evaluation on 20 episodes (seeds 10000+) at these steps
PAPER_TOY_CURVE = {
    0: 1.0315090126174402,
    3400: 16.81694312925498,
    10000: 16.832645769708698,
}


@pytest.mark.reproducibility
def test_the_paper_setting_reproduces_its_toy_curve():
    """The paper's learner reproduces the curve recorded on another machine: the untrained policy's
    return to 1e-12 (no learning run has happened yet), the learnt ones within the table's rounding
    (a last-bit BLAS difference grows into another run, so they are not compared bit for bit)."""
    callback = CurveCallback(TOY, 200, 20, gamma=0.99, seed=10_000)
    PaperRKHSActorCritic("RKHSPolicy", TOY, seed=0).learn(10_000, callback=callback)
    curve = dict(zip(callback.curve.steps, callback.curve.undiscounted, strict=True))
    assert curve[0] == pytest.approx(PAPER_TOY_CURVE[0], rel=1e-12)
    for steps in (3400, 10_000):
        assert curve[steps] == pytest.approx(PAPER_TOY_CURVE[steps], abs=0.05), steps
    assert H_TOY == 20
