"""RKHSSAC: the kernel actor's functional gradient against finite differences of SAC's actor
objective, the dictionary and its budget, save/load (with and without the replay buffer), resume,
and clear errors on bad input."""

import io
import zipfile

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from scipy.linalg import cholesky, solve_triangular

from sb3_rkhs import RKHSSAC
from sb3_rkhs.rkhs_sac.policies import SQUASH_EPS, KernelActor

PENDULUM = "Pendulum-v1"


def small_actor(rng: np.random.Generator, n_centres: int = 6) -> tuple[KernelActor, np.ndarray]:
    """A 3-state, 2-action actor with a few centres, random coordinates and a linear part."""
    actor = KernelActor(obs_dim=3, action_dim=2, max_centres=10, sigma_init=0.7)
    states = rng.normal(size=(200, 3))
    actor.initialize(states)
    assert actor.grow(states, n_centres) == n_centres
    with th.no_grad():
        actor.theta[:n_centres] = th.from_numpy(rng.normal(size=(n_centres, 2)))
        actor.linear_weights[:] = th.from_numpy(0.3 * rng.normal(size=(4, 2)))
    return actor, states


def actor_objective(actor: KernelActor, obs, noise, q, alpha, mean_shift=None, log_std_shift=0.0) -> float:
    """mean_t[α log π(a_t|s_t) − Q(a_t)] with a = tanh(μ + δμ + σ e^δ ε), for a fixed quadratic Q."""
    mean = actor.mean(obs) + (0.0 if mean_shift is None else mean_shift)
    log_std = actor.log_std.detach().numpy() + log_std_shift
    actions = np.tanh(mean + np.exp(log_std) * noise)
    gaussian = -0.5 * np.sum(noise**2, axis=1) - np.sum(log_std) - np.log(2 * np.pi)
    log_prob = gaussian - np.sum(np.log(1 - actions**2 + SQUASH_EPS), axis=1)
    return float(np.mean(alpha * log_prob - q(actions)))


def test_the_functional_gradient_of_the_actor_objective_matches_finite_differences():
    """Along a random RKHS direction h in the dictionary's span (and the linear part), the directional
    derivative of the objective is ⟨∇L, h⟩ = mean_t g_tᵀ h(s_t); the θ-gradient is its coordinates
    (so that ⟨grad_θ, Lᵀ β⟩ = mean_t g_tᵀ h(s_t) for h = κ(·, C) β), and log σ's gradient matches too."""
    rng = np.random.default_rng(0)
    actor, states = small_actor(rng)
    obs, noise = states[:16], rng.normal(size=(16, 2))
    target = np.array([0.4, -0.2])

    def q(actions):
        return -np.sum((actions - target) ** 2, axis=1) * 3.0

    alpha = 0.3
    mean = actor.mean(obs)
    actions = np.tanh(mean + np.exp(actor.log_std.detach().numpy()) * noise)
    action_gradient = -6.0 * (actions - target)  # ∂Q/∂a
    g, gradients = actor.loss_gradients(obs, noise, actions, action_gradient, alpha)
    grad_theta, grad_linear, grad_log_std = gradients["theta"], gradients["linear_weights"], gradients["log_std"]
    assert set(gradients) == {"theta", "linear_weights", "log_std"}
    n = actor.n_centres
    centres, chol = actor.centres_array(), actor.chol.detach().numpy()[:n, :n]
    beta = rng.normal(size=(n, 2))
    lin = rng.normal(size=(4, 2))
    direction = actor.kernel(obs, centres) @ beta + actor.linear_features(obs) @ lin  # h(s_t)
    eps = 1e-6
    numeric = (
        actor_objective(actor, obs, noise, q, alpha, eps * direction)
        - actor_objective(actor, obs, noise, q, alpha, -eps * direction)
    ) / (2 * eps)
    assert np.mean(np.sum(g * direction, axis=1)) == pytest.approx(numeric, rel=1e-6, abs=1e-9)
    # the θ coordinates: h's kernel part is κ(·, C) β = κ(·, C) L⁻ᵀ (Lᵀ β)
    analytic = float(np.sum(grad_theta[:n] * (chol.T @ beta)) + np.sum(grad_linear * lin))
    assert analytic == pytest.approx(numeric, rel=1e-6, abs=1e-9)
    assert np.all(grad_theta[n:] == 0)
    for k in range(2):
        shift = np.zeros(2)
        shift[k] = eps
        numeric_sigma = (
            actor_objective(actor, obs, noise, q, alpha, log_std_shift=shift)
            - actor_objective(actor, obs, noise, q, alpha, log_std_shift=-shift)
        ) / (2 * eps)
        assert grad_log_std[k] == pytest.approx(numeric_sigma, rel=1e-6, abs=1e-9)


def test_the_state_dependent_log_std_gradient_matches_finite_differences():
    """With ``state_dependent_std``, log σ(s) = log_std + κ(s, C) β: the objective's derivative along a
    random direction κ(·, C) b of the log-std expansion (and along the mean) matches the analytic
    coordinates; a state whose log σ is clipped contributes nothing."""
    rng = np.random.default_rng(3)
    actor = KernelActor(obs_dim=3, action_dim=2, max_centres=10, state_dependent_std=True)
    states = rng.normal(size=(200, 3))
    actor.initialize(states)
    actor.grow(states, 6)
    n = actor.n_centres
    with th.no_grad():
        actor.theta[:n] = th.from_numpy(rng.normal(size=(n, 2)))
        actor.log_std_theta[:n] = th.from_numpy(0.5 * rng.normal(size=(n, 2)))
        actor.log_std[:] = th.tensor([-0.3, 0.2], dtype=th.float64)
    obs, noise = states[:16], rng.normal(size=(16, 2))
    log_std = actor.log_std_at(obs)
    assert log_std.shape == (16, 2) and np.ptp(log_std[:, 0]) > 0.1  # it does depend on the state
    target, alpha = np.array([0.4, -0.2]), 0.3

    def objective(mean_shift, log_std_shift):
        ls = np.clip(actor.log_std_at(obs) + log_std_shift, -5.0, 2.0)
        actions = np.tanh(actor.mean(obs) + mean_shift + np.exp(ls) * noise)
        log_prob = -0.5 * np.sum(noise**2, 1) - np.sum(ls, 1) - np.log(2 * np.pi)
        log_prob -= np.sum(np.log(1 - actions**2 + SQUASH_EPS), axis=1)
        return float(np.mean(alpha * log_prob + 3.0 * np.sum((actions - target) ** 2, axis=1)))

    actions = np.tanh(actor.mean(obs) + np.exp(log_std) * noise)
    g, gradients = actor.loss_gradients(obs, noise, actions, -6.0 * (actions - target), alpha)
    chol = actor.chol.detach().numpy()[:n, :n]
    b = rng.normal(size=(n, 2))
    direction = actor.kernel(obs, actor.centres_array()) @ b
    eps, zero = 1e-6, np.zeros((16, 2))
    numeric = (objective(zero, eps * direction) - objective(zero, -eps * direction)) / (2 * eps)
    analytic = float(np.sum(gradients["log_std_theta"][:n] * (chol.T @ b)))
    assert analytic == pytest.approx(numeric, rel=1e-6, abs=1e-9)
    numeric_mean = (objective(eps * direction, zero) - objective(-eps * direction, zero)) / (2 * eps)
    assert float(np.sum(gradients["theta"][:n] * (chol.T @ b))) == pytest.approx(numeric_mean, rel=1e-6, abs=1e-9)
    for k in range(2):
        shift = np.zeros((16, 2))
        shift[:, k] = eps
        numeric_base = (objective(zero, shift) - objective(zero, -shift)) / (2 * eps)
        assert gradients["log_std"][k] == pytest.approx(numeric_base, rel=1e-6, abs=1e-9)
    # clipped: a log σ far above the bound has no gradient
    with th.no_grad():
        actor.log_std[:] = th.tensor([10.0, 10.0], dtype=th.float64)
    _, clipped = actor.loss_gradients(obs, noise, actions, -6.0 * (actions - target), alpha)
    assert np.all(clipped["log_std_theta"] == 0) and np.all(clipped["log_std"] == 0)


def test_the_dictionary_is_an_incremental_cholesky_of_its_gram_and_keeps_its_budget():
    rng = np.random.default_rng(1)
    actor, states = small_actor(rng, n_centres=4)
    before = actor.mean(states[:20])
    added = actor.grow(states, 20)
    assert added == 6 and actor.n_centres == actor.max_centres == 10  # the budget, not one more
    assert actor.grow(states, 5) == 0
    np.testing.assert_allclose(actor.mean(states[:20]), before, rtol=1e-12, atol=1e-12)  # new centres start at 0
    centres = actor.centres_array()
    gram = actor.kernel(centres)
    gram = gram + 1e-6 * np.diag(np.diag(gram))  # the relative jitter on the diagonal
    np.testing.assert_allclose(actor.chol.detach().numpy(), cholesky(gram, lower=True), rtol=1e-8, atol=1e-10)
    inverse = actor.chol_inv.detach().numpy()
    np.testing.assert_allclose(inverse @ actor.chol.detach().numpy(), np.eye(inverse.shape[0]), atol=1e-8)
    # the most novel state comes first: a far-away state is picked over states near the centres
    fresh = KernelActor(obs_dim=3, action_dim=2, max_centres=3)
    fresh.initialize(states)
    fresh.grow(states[:1], 1)
    candidates = np.vstack([states[:1] + 1e-3, states[:1] + 10.0])
    fresh.grow(candidates, 1)
    np.testing.assert_array_equal(fresh.centres_array()[1], candidates[1])


@pytest.mark.parametrize("state_dependent_std", [False, True])
def test_refresh_retakes_the_statistics_and_dictionary_and_refits_the_policy(state_dependent_std):
    """On the states the actor was built on, a refresh rebuilds the same basis and refits the same
    function (to the ridge's precision); on shifted states it takes their statistics, a full
    dictionary of them, and the least-squares fit of the old mean (against numpy's lstsq)."""
    rng = np.random.default_rng(5)
    actor = KernelActor(obs_dim=3, action_dim=2, max_centres=12, state_dependent_std=state_dependent_std)
    states = rng.normal(size=(300, 3))
    actor.initialize(states)
    actor.grow(states, 12)
    with th.no_grad():
        actor.theta[:] = th.from_numpy(rng.normal(size=(12, 2)))
        actor.linear_weights[:] = th.from_numpy(rng.normal(size=(4, 2)))
        if state_dependent_std:
            actor.log_std_theta[:] = th.from_numpy(0.3 * rng.normal(size=(12, 2)))
    mean, log_std = actor.mean(states), actor.log_std_at(states).copy()
    change = actor.refresh(states)
    assert change < 1e-3 * mean.std()
    np.testing.assert_allclose(change, np.sqrt(np.mean((actor.mean(states) - mean) ** 2)), rtol=1e-12)
    np.testing.assert_allclose(actor.mean(states), mean, atol=5e-3 * mean.std())
    if state_dependent_std:
        np.testing.assert_allclose(actor.log_std_at(states), log_std, atol=5e-3)
    # shifted and rescaled states: their statistics, a full dictionary of them, the lstsq fit
    shifted = 2.0 * rng.normal(size=(400, 3)) + np.array([3.0, -1.0, 0.5])
    target = actor.mean(shifted)
    actor.refresh(shifted)
    np.testing.assert_allclose(actor.feature_mean.numpy(), shifted.mean(axis=0), rtol=1e-12)
    np.testing.assert_allclose(actor.feature_std.numpy(), shifted.std(axis=0), rtol=1e-12)
    np.testing.assert_allclose(actor.bandwidth.numpy(), 0.5 * np.sqrt(3) * shifted.std(axis=0), rtol=1e-12)
    assert actor.n_centres == 12
    assert all(np.any(np.all(shifted == c, axis=1)) for c in actor.centres_array())
    gram = actor.kernel(shifted, actor.centres_array())
    design = np.hstack([gram, actor.linear_features(shifted)])  # in α (not θ) coordinates
    expected = design @ np.linalg.lstsq(design, target, rcond=None)[0]
    fitted = actor.mean(shifted)
    assert np.sqrt(np.mean((fitted - expected) ** 2)) < 0.02 * target.std()
    assert np.sqrt(np.mean((fitted - target) ** 2)) < 0.5 * target.std()  # the fit explains most of it
    with pytest.raises(ValueError, match=r"\(N, 3\) states"):
        actor.refresh(shifted[:, :2])
    with pytest.raises(ValueError, match="finite states"):
        actor.refresh(np.where(np.arange(3) == 1, np.nan, shifted))


def test_fit_is_the_ridge_fit_of_the_targets_in_the_rkhs_norm_and_can_keep_the_statistics():
    """fit() against an independent solve of the same objective in α-coordinates: min over (α, w) of
    ‖κ(S, C) α + f(S) w − Y‖² + λN (αᵀ K_CC α + ‖w‖²), as one stacked least-squares problem."""
    from sb3_rkhs.rkhs_sac.policies import REFRESH_RIDGE

    rng = np.random.default_rng(11)
    actor = KernelActor(obs_dim=3, action_dim=2, max_centres=15)
    first = rng.normal(size=(100, 3))
    actor.initialize(first)
    bandwidth, mean = actor.bandwidth.numpy().copy(), actor.feature_mean.numpy().copy()
    states = 1.5 * rng.normal(size=(250, 3)) + 0.5
    targets = np.column_stack([np.sin(states[:, 0]) + states[:, 1], np.cos(states[:, 2]) * states[:, 0]])
    actor.fit(states, targets, take_statistics=False)
    np.testing.assert_array_equal(actor.bandwidth.numpy(), bandwidth)  # the statistics are kept
    np.testing.assert_array_equal(actor.feature_mean.numpy(), mean)
    assert actor.n_centres == 15
    gram, k_cc = actor.kernel(states, actor.centres_array()), actor.kernel(actor.centres_array())
    features = actor.linear_features(states)
    lam = REFRESH_RIDGE * states.shape[0]
    root = cholesky(k_cc + 1e-12 * np.eye(15), lower=False)  # Rᵀ R = K_CC: ‖R α‖² = αᵀ K_CC α
    stacked = np.block(
        [[gram, features], [np.sqrt(lam) * root, np.zeros((15, 4))], [np.zeros((4, 15)), np.sqrt(lam) * np.eye(4)]]
    )
    solution = np.linalg.lstsq(stacked, np.vstack([targets, np.zeros((19, 2))]), rcond=None)[0]
    held_out = rng.normal(size=(50, 3))
    expected = (
        actor.kernel(held_out, actor.centres_array()) @ solution[:15] + actor.linear_features(held_out) @ solution[15:]
    )
    np.testing.assert_allclose(actor.mean(held_out), expected, rtol=1e-6, atol=1e-6)
    actor.fit(states, targets)  # take_statistics=True: the statistics of ``states``
    np.testing.assert_allclose(actor.feature_mean.numpy(), states.mean(axis=0), rtol=1e-12)
    with pytest.raises(ValueError, match=r"finite \(N, 2\) mean targets"):
        actor.fit(states, targets[:, :1])
    with pytest.raises(ValueError, match="mean targets"):
        actor.fit(states, np.where(np.arange(2) == 0, np.nan, targets))
    with pytest.raises(ValueError, match=r"fit\(\) takes \(N, 3\) states"):
        actor.fit(states[:, :2], targets)
    with pytest.raises(RuntimeError, match="statistics taken first"):
        KernelActor(obs_dim=3, action_dim=2).fit(states, targets, take_statistics=False)


def test_refresh_interval_refreshes_the_actor_and_restarts_its_adam_moments(tmp_path, monkeypatch):
    calls = []
    original = KernelActor.refresh

    def counting(self, states):
        calls.append(states.shape)
        return original(self, states)

    monkeypatch.setattr(KernelActor, "refresh", counting)
    model = RKHSSAC(
        "RKHSSACPolicy", PENDULUM, seed=0, learning_starts=50, max_centres=8, centre_interval=2, refresh_interval=40,
    )  # fmt: skip
    model.set_logger(__import__("stable_baselines3").common.logger.configure(str(tmp_path), ["csv"]))
    model.learn(250, log_interval=1)  # 200 gradient steps; the log is written after the first episode (200 steps)
    assert calls == [(4 * 8, 3)] * 4  # after 40, 80, 120 and 160 gradient steps; 4 states per centre
    assert model.actor.n_centres == 8
    steps = {int(state["step"]) for state in model.actor.optimizer.state.values()}
    assert steps == {200 - 160}  # Adam started again at the last refresh
    assert "train/refresh_rmse" in (tmp_path / "progress.csv").read_text().splitlines()[0].split(",")
    model.save(tmp_path / "m.zip")
    assert RKHSSAC.load(tmp_path / "m.zip").refresh_interval == 40
    with pytest.raises(ValueError, match="refresh_interval must be an integer >= 0"):
        RKHSSAC("RKHSSACPolicy", PENDULUM, refresh_interval=-1)


def test_random_steps_act_as_a_warm_up_does_while_the_learners_already_train(tmp_path):
    """``random_steps=300`` with ``learning_starts=50``: the first 300 actions are the uniform ones of a
    300-step warm-up, to the last bit, but the critics and the actor take 250 more gradient steps;
    below ``learning_starts`` it changes nothing; it is saved, and a negative value is refused."""
    small = {"seed": 0, "max_centres": 8, "centre_interval": 2}
    split = RKHSSAC("RKHSSACPolicy", PENDULUM, learning_starts=50, random_steps=300, **small).learn(400)
    warm_up = RKHSSAC("RKHSSACPolicy", PENDULUM, learning_starts=300, **small).learn(400)
    actions, warm_up_actions = split.replay_buffer.actions[:400, 0], warm_up.replay_buffer.actions[:400, 0]
    np.testing.assert_array_equal(actions[:300], warm_up_actions[:300])
    assert not np.allclose(actions[300:], warm_up_actions[300:])  # then each acts with its own actor
    assert split._n_updates == warm_up._n_updates + 250 and warm_up._n_updates == 100
    assert split.actor.n_centres == 8 and warm_up.actor.n_centres == 8
    with pytest.warns(UserWarning, match="random_steps=20 changes nothing"):
        below = RKHSSAC("RKHSSACPolicy", PENDULUM, learning_starts=50, random_steps=20, **small).learn(150)
    default = RKHSSAC("RKHSSACPolicy", PENDULUM, learning_starts=50, **small).learn(150)
    np.testing.assert_array_equal(below.replay_buffer.actions[:150], default.replay_buffer.actions[:150])
    np.testing.assert_array_equal(below.actor.theta.detach().numpy(), default.actor.theta.detach().numpy())
    split.save(tmp_path / "m.zip")
    assert RKHSSAC.load(tmp_path / "m.zip").random_steps == 300
    with pytest.raises(ValueError, match="random_steps must be an integer >= 0"):
        RKHSSAC("RKHSSACPolicy", PENDULUM, random_steps=-1)


def test_early_learning_rate_is_the_critics_step_for_the_first_early_steps_then_the_schedule(tmp_path):
    """``early_learning_rate=1e-2`` for ``early_steps=250``: the first 249 steps (whose updates come
    before the 250th) are those of a run with ``learning_rate=1e-2`` to the last bit (same actions,
    same critics), then the critics and α take ``learning_rate``'s step, logged as
    ``train/learning_rate``; it is saved and counts on after a load; a half-given pair is refused."""
    small = {"seed": 0, "max_centres": 8, "centre_interval": 2, "learning_starts": 50}
    # each model is built just before it learns: SB3's replay buffer samples from numpy's global generator
    fast = RKHSSAC("RKHSSACPolicy", PENDULUM, learning_rate=1e-2, **small).learn(249)
    early = RKHSSAC("RKHSSACPolicy", PENDULUM, learning_rate=1e-3, early_learning_rate=1e-2, early_steps=250, **small)
    early.set_logger(__import__("stable_baselines3").common.logger.configure(str(tmp_path), ["csv"]))
    early.learn(249, log_interval=1)
    assert early.critic.optimizer.param_groups[0]["lr"] == 1e-2 == early.ent_coef_optimizer.param_groups[0]["lr"]
    np.testing.assert_array_equal(early.replay_buffer.actions[:249], fast.replay_buffer.actions[:249])
    for mine, theirs in zip(early.critic.parameters(), fast.critic.parameters(), strict=True):
        th.testing.assert_close(mine, theirs, rtol=0, atol=0)
    early.save(tmp_path / "m.zip")
    early.learn(201, reset_num_timesteps=False, log_interval=1)
    assert early.critic.optimizer.param_groups[0]["lr"] == 1e-3 == early.ent_coef_optimizer.param_groups[0]["lr"]
    fast.learn(201, reset_num_timesteps=False)
    assert not np.allclose(early.replay_buffer.actions[250:450], fast.replay_buffer.actions[250:450])
    logged = [line.split(",") for line in (tmp_path / "progress.csv").read_text().splitlines()]
    column = logged[0].index("train/learning_rate")
    assert [float(row[column]) for row in logged[1:]] == [1e-2, 1e-3]  # the episodes ending at 200 and 400
    loaded = RKHSSAC.load(tmp_path / "m.zip")
    assert (loaded.early_learning_rate, loaded.early_steps, loaded.num_timesteps) == (1e-2, 250, 249)
    assert loaded.critic_learning_rate() == 1e-2
    loaded.num_timesteps = 250
    assert loaded.critic_learning_rate() == loaded.lr_schedule(1.0) == 1e-3
    with pytest.raises(ValueError, match="early_steps=100 needs early_learning_rate"):
        RKHSSAC("RKHSSACPolicy", PENDULUM, early_steps=100)
    with pytest.raises(ValueError, match=r"early_learning_rate=0\.01 needs early_steps >= 1"):
        RKHSSAC("RKHSSACPolicy", PENDULUM, early_learning_rate=1e-2)
    with pytest.raises(ValueError, match="early_learning_rate must be"):
        RKHSSAC("RKHSSACPolicy", PENDULUM, early_learning_rate=float("nan"), early_steps=100)
    with pytest.raises(ValueError, match="early_steps must be an integer >= 0"):
        RKHSSAC("RKHSSACPolicy", PENDULUM, early_learning_rate=1e-2, early_steps=-5)
    with pytest.warns(
        UserWarning, match="early_steps=100 changes nothing: no update is made before learning_starts=100 "
    ):
        RKHSSAC("RKHSSACPolicy", PENDULUM, early_learning_rate=1e-2, early_steps=100, learning_starts=100)


def test_learning_keeps_the_dictionary_within_its_budget_and_logs_sacs_keys(tmp_path):
    model = RKHSSAC("RKHSSACPolicy", PENDULUM, seed=0, learning_starts=100, max_centres=5, centre_interval=2)
    model.set_logger(__import__("stable_baselines3").common.logger.configure(str(tmp_path), ["csv"]))
    model.learn(300, log_interval=1)
    assert model.actor.n_centres == 5 and model.num_timesteps == 300
    header = (tmp_path / "progress.csv").read_text().splitlines()[0].split(",")
    assert {"train/actor_loss", "train/critic_loss", "train/ent_coef", "train/n_centres"} <= set(header)
    assert np.all(np.isfinite(model.actor.theta.detach().numpy()))


def test_the_cached_coefficients_follow_every_step_growth_and_load(tmp_path):
    """α = L⁻ᵀ θ is cached between changes: after gradient steps, dictionary growth and a load it is
    the direct triangular solve of the arrays as they are."""
    model = RKHSSAC("RKHSSACPolicy", PENDULUM, seed=0, learning_starts=50, centre_interval=2)
    actor = model.actor

    def direct(a: KernelActor) -> np.ndarray:
        n = a.n_centres
        return solve_triangular(a._np("chol")[:n, :n], a._np("theta")[:n], lower=True, trans="T")  # α = L⁻ᵀ θ

    sizes = []
    for _ in range(3):
        model.learn(40, reset_num_timesteps=False)
        sizes.append(actor.n_centres)
        np.testing.assert_allclose(actor.coefficients(), direct(actor), rtol=1e-9, atol=1e-9)
    assert sizes[0] < sizes[1] < sizes[2]
    before = actor.coefficients().copy()
    model.actor.optimizer.step()  # a step with the last gradients changes θ, hence α
    assert not np.array_equal(actor.coefficients(), before)
    np.testing.assert_allclose(actor.coefficients(), direct(actor), rtol=1e-9, atol=1e-9)
    model.save(tmp_path / "m.zip")
    loaded = RKHSSAC.load(tmp_path / "m.zip")
    np.testing.assert_array_equal(loaded.actor.coefficients(), actor.coefficients())
    fresh = RKHSSAC("RKHSSACPolicy", PENDULUM, seed=1)
    fresh.policy.load_state_dict(model.policy.state_dict())
    np.testing.assert_array_equal(fresh.actor.coefficients(), actor.coefficients())


@pytest.mark.reproducibility
@pytest.mark.parametrize("state_dependent_std", [False, True])
def test_save_load_with_and_without_the_replay_buffer_and_resume_equals_uninterrupted(tmp_path, state_dependent_std):
    """A model saved with its replay buffer and loaded continues exactly as the run that was not
    interrupted, with a state-independent σ and with the log-std expansion. (SB3's replay buffer
    samples from numpy's global generator, which no SB3 model saves: the test gives both
    continuations the same global state.)"""

    def make():
        return RKHSSAC(
            "RKHSSACPolicy", PENDULUM, seed=3, learning_starts=100, max_centres=20, centre_interval=5,
            policy_kwargs=dict(state_dependent_std=state_dependent_std),
        )  # fmt: skip

    first = make().learn(200)
    global_state = np.random.get_state()  # noqa: NPY002 (SB3's buffer samples from it)
    first.save(tmp_path / "model.zip")
    first.save_replay_buffer(tmp_path / "buffer.pkl")
    obs = np.random.default_rng(0).uniform(-1, 1, size=(5, 3))
    loaded = RKHSSAC.load(tmp_path / "model.zip")  # without the buffer: predicts the same actions
    np.testing.assert_array_equal(loaded.predict(obs, deterministic=True)[0], first.predict(obs, deterministic=True)[0])
    assert loaded.actor.n_centres == first.actor.n_centres > 0
    assert loaded.replay_buffer is None or loaded.replay_buffer.size() == 0
    twin = make().learn(200)  # an env in the same state as the first run's at the save
    resumed = RKHSSAC.load(tmp_path / "model.zip", env=twin.get_env(), force_reset=False)
    resumed.load_replay_buffer(tmp_path / "buffer.pkl")
    assert resumed.replay_buffer.size() == 200
    np.random.set_state(global_state)  # noqa: NPY002
    first.learn(200, reset_num_timesteps=False)
    np.random.set_state(global_state)  # noqa: NPY002
    resumed.learn(200, reset_num_timesteps=False)
    assert resumed.num_timesteps == first.num_timesteps == 400
    for name, value in first.policy.state_dict().items():
        np.testing.assert_array_equal(resumed.policy.state_dict()[name].numpy(), value.numpy(), err_msg=name)
    assert ("actor.log_std_theta" in first.policy.state_dict()) == state_dependent_std
    if state_dependent_std:  # the expansion learns: σ differs across states
        assert np.ptp(first.actor.log_std_at(obs)[:, 0]) > 0


def test_predict_is_numpy_and_clipped_to_the_box_and_refuses_bad_observations():
    model = RKHSSAC("RKHSSACPolicy", PENDULUM, seed=0, learning_starts=50).learn(100)
    actions, _ = model.predict(np.zeros((4, 3)), deterministic=False)
    assert actions.shape == (4, 1) and np.all(np.abs(actions) <= 2.0)
    assert model.predict(np.zeros(3), deterministic=True)[0].shape == (1,)
    with pytest.raises(ValueError, match="NaN or inf"):
        model.predict(np.array([np.nan, 0.0, 0.0]))
    with pytest.raises(ValueError, match=r"observation has shape \(2,\)"):
        model.predict(np.zeros(2))
    with pytest.raises(ValueError, match=r"tuple \(observation, info\)"):
        model.predict(gym.make(PENDULUM).reset(seed=0))


def test_clip_observations_bounds_the_linear_features_and_is_saved_and_exported(tmp_path):
    rng = np.random.default_rng(3)
    states = rng.normal(size=(200, 3))
    far = np.array([[0.0, 40.0, -0.5]])  # 40 standard deviations out in dimension 1
    for clip in (5.0, 50.0):
        actor = KernelActor(obs_dim=3, action_dim=1, clip_observations=clip)
        actor.initialize(states)
        z = (far - actor.feature_mean.numpy()) / actor.feature_std.numpy()
        np.testing.assert_allclose(actor.linear_features(far)[0, :3], np.clip(z[0], -clip, clip))
    model = RKHSSAC("RKHSSACPolicy", PENDULUM, seed=0, learning_starts=50, policy_kwargs={"clip_observations": 2.0})
    model.learn(120)
    model.save(tmp_path / "model.zip")
    loaded = RKHSSAC.load(tmp_path / "model.zip")
    assert loaded.actor.clip_observations == 2.0
    obs = 5.0 * rng.normal(size=(64, 3))  # many features beyond 2 standard deviations
    np.testing.assert_array_equal(loaded.actor.mean(obs), model.actor.mean(obs))
    assert model.policy.export_form().clip == 2.0


def test_bad_spaces_hyperparameters_and_files_get_clear_errors(tmp_path):
    with pytest.raises(ValueError, match="Box action space"):
        RKHSSAC("RKHSSACPolicy", "CartPole-v1")
    for kwargs, match in (
        ({"actor_lr": 0.0}, "actor_lr must be positive"),
        ({"max_centres": 0}, "max_centres must be an integer >= 1"),
        ({"centre_interval": 0}, "centre_interval must be an integer >= 1"),
        ({"gamma": 1.5}, "gamma must be in"),
        ({"ent_coef": -1.0}, "ent_coef must be positive"),
        ({"policy_kwargs": {"kernel": "cosine"}}, "unknown kernel"),
        ({"policy_kwargs": {"sigma_init": 0.0}}, "sigma_init must be positive"),
        ({"policy_kwargs": {"state_dependent_std": "yes"}}, "state_dependent_std must be True or False"),
        ({"policy_kwargs": {"clip_observations": 0.0}}, "clip_observations must be a positive number"),
        ({"n_threads": 0}, "n_threads must be an integer >= 1"),
    ):
        with pytest.raises(ValueError, match=match):
            RKHSSAC("RKHSSACPolicy", PENDULUM, **kwargs)
    model = RKHSSAC("RKHSSACPolicy", PENDULUM, seed=0)
    model.save(tmp_path / "model.zip")
    data = (tmp_path / "model.zip").read_bytes()
    (tmp_path / "truncated.zip").write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match=r"truncated, corrupt or was not saved by RKHSSAC|wasn.t a zip-file"):
        RKHSSAC.load(tmp_path / "truncated.zip")
    buffer = io.BytesIO()
    with zipfile.ZipFile(tmp_path / "model.zip") as src, zipfile.ZipFile(buffer, "w") as dst:
        for item in src.namelist():
            dst.writestr(item, src.read(item) if item != "policy.pth" else b"not a torch file")
    (tmp_path / "corrupt.zip").write_bytes(buffer.getvalue())
    with pytest.raises(ValueError, match="RKHSSAC"):
        RKHSSAC.load(tmp_path / "corrupt.zip")


def test_a_short_run_learns_pendulum_swing_up_a_little():
    """Learning smoke test: 2,000 steps lift Pendulum-v1's deterministic return well above the
    untrained policy's (about −1200 to −1500)."""
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.monitor import Monitor

    model = RKHSSAC("RKHSSACPolicy", PENDULUM, seed=0, learning_starts=500)
    env = Monitor(gym.make(PENDULUM))
    env.reset(seed=7)
    untrained, _ = evaluate_policy(model, env, n_eval_episodes=3, deterministic=True)
    model.learn(2500)
    env.reset(seed=7)
    trained, _ = evaluate_policy(model, env, n_eval_episodes=3, deterministic=True)
    assert trained > untrained + 100


def test_rkhs_sac_is_a_zoo_algorithm_with_a_sampler_and_sweep_configs():
    import optuna
    import rl_zoo3

    from sb3_rkhs import ALGOS
    from sb3_rkhs import zoo as zoo_module
    from sb3_rkhs.experiments.configs import build_model, default_config_dir, resolve_config
    from sb3_rkhs.hyperparams import SAMPLERS

    zoo_module.register()
    assert ALGOS["rkhs_sac"] is RKHSSAC and rl_zoo3.ALGOS["rkhs_sac"] is RKHSSAC
    sampler, converter = SAMPLERS["rkhs_sac"]
    trial = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0)).ask()
    params = sampler(trial, n_actions=1, n_envs=1, additional_args={})
    assert params == converter(trial.params)
    model = RKHSSAC("RKHSSACPolicy", PENDULUM, **params)
    assert model.max_centres == params["max_centres"] and model.actor.max_centres == params["max_centres"]
    assert model.actor.state_dependent_std == params["policy_kwargs"]["state_dependent_std"]
    config = resolve_config("rkhs_sac", PENDULUM, default_config_dir(), timesteps=300)
    built = build_model(config, seed=0)
    assert isinstance(built.model, RKHSSAC) and built.n_timesteps == 300
    defaults = resolve_config("rkhs_sac", "Swimmer-v5", default_config_dir(), timesteps=300, config_set="defaults")
    assert defaults.hyperparams["policy"] == "RKHSSACPolicy"


def test_the_optuna_space_samples_random_steps_only_beyond_the_warm_up():
    """``random_steps`` and ``early_steps`` are sampled, and a value the warm-up already covers becomes 0
    (with ``early_learning_rate`` None; no warning)."""
    import warnings

    import optuna

    from sb3_rkhs.hyperparams import SAMPLERS, convert_rkhs_sac_params

    sampler, converter = SAMPLERS["rkhs_sac"]
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=1))
    drawn, early_drawn, early_seen = [], [], []
    for _ in range(40):
        trial = study.ask()
        params = sampler(trial, n_actions=1, n_envs=1, additional_args={})
        assert params == converter(trial.params)
        raw, starts = trial.params["random_steps"], params["learning_starts"]
        assert params["random_steps"] == (raw if raw > starts else 0)
        drawn.append(params["random_steps"])
        raw_early, raw_rate = trial.params["early_steps"], trial.params["early_learning_rate"]
        early = raw_early > starts  # an early phase within the warm-up changes nothing: it is dropped
        assert (params["early_steps"], params["early_learning_rate"]) == ((raw_early, raw_rate) if early else (0, None))
        early_drawn.append(params["early_steps"])
        early_seen.append((params["early_steps"], params["early_learning_rate"]))
    assert {0, 2000, 5000, 10000} <= set(drawn)
    assert {0, 10000, 20000, 40000} <= set(early_drawn)
    assert any(rate is not None for _, rate in early_seen) and any(rate is None for _, rate in early_seen)
    base = {
        "bandwidth_scale": 1.0, "sigma_init": 1.0, "state_dependent_std": False, "one_minus_gamma": 0.01,
        "learning_rate": 3e-4, "actor_lr": 3e-3, "max_centres": 100, "centre_interval": 20,
        "batch_size": 64, "refresh_interval": 0,
    }  # fmt: skip
    assert convert_rkhs_sac_params({**base, "learning_starts": 5000, "random_steps": 2000})["random_steps"] == 0
    assert convert_rkhs_sac_params({**base, "learning_starts": 100, "random_steps": 2000})["random_steps"] == 2000
    assert convert_rkhs_sac_params({**base, "learning_starts": 100})["random_steps"] == 0  # a study from before
    before = convert_rkhs_sac_params({**base, "learning_starts": 100})
    assert (before["early_steps"], before["early_learning_rate"]) == (0, None)
    early = convert_rkhs_sac_params({**base, "learning_starts": 100, "early_steps": 20000, "early_learning_rate": 2e-3})
    assert (early["early_steps"], early["early_learning_rate"]) == (20000, 2e-3)
    late = convert_rkhs_sac_params({**base, "learning_starts": 5000, "early_steps": 5000, "early_learning_rate": 2e-3})
    assert (late["early_steps"], late["early_learning_rate"]) == (0, None)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the value that would change nothing is not passed on
        covered = convert_rkhs_sac_params(
            {**base, "learning_starts": 5000, "random_steps": 5000, "early_steps": 5000, "early_learning_rate": 2e-3}
        )
        model = RKHSSAC("RKHSSACPolicy", PENDULUM, **covered)
    assert model.random_steps == 0 and model.early_steps == 0 and model.early_learning_rate is None


@pytest.mark.parametrize("kernel", ["rbf", "matern32", "laplacian"])
def test_the_actors_gram_is_the_kernel_of_states_and_centres(kernel):
    rng = np.random.default_rng(3)
    actor = KernelActor(obs_dim=5, action_dim=2, max_centres=40, kernel=kernel)
    states = 10.0 + 3.0 * rng.normal(size=(300, 5))  # far from 0: the centring must absorb the offset
    actor.initialize(states)
    actor.grow(states, 30)
    expected = actor.kernel(states[:50], actor.centres_array())
    np.testing.assert_allclose(actor.gram(states[:50]), expected, rtol=1e-12, atol=1e-13)
    actor.grow(states, 5)  # the cached centres follow the dictionary
    np.testing.assert_allclose(actor.gram(states[:50]), actor.kernel(states[:50], actor.centres_array()), atol=1e-13)


def test_learn_limits_the_actors_blas_to_n_threads():
    """``n_threads`` bounds numpy's BLAS inside ``learn`` (seen by a callback) and only there."""
    from stable_baselines3.common.callbacks import BaseCallback
    from threadpoolctl import threadpool_info, threadpool_limits

    def blas_threads() -> set[int]:
        return {pool["num_threads"] for pool in threadpool_info() if pool["user_api"] == "blas"}

    class Record(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.seen: set[int] = set()

        def _on_step(self) -> bool:
            self.seen |= blas_threads()
            return True

    with threadpool_limits(2, user_api="blas"):
        outside = blas_threads()
        if outside != {2}:
            pytest.skip(f"this BLAS cannot run 2 threads ({outside})")
        callback = Record()
        RKHSSAC("RKHSSACPolicy", PENDULUM, seed=0, learning_starts=20, n_threads=1).learn(40, callback=callback)
        assert callback.seen == {1}
        assert blas_threads() == {2}
