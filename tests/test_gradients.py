"""Independent numerical checks of the actor-critic math: functional gradients, eq. 12, the
compatible critic, returns-to-go and the importance-sampled line search."""

import numpy as np
import pytest
from gymnasium import spaces

from sb3_rkhs.common.critic import compatible_gram, fit_critic
from sb3_rkhs.common.line_search import importance_sampled_returns, select_importance_step, step_size_grid
from sb3_rkhs.common.rollout import EpisodeBatch, discounted_returns
from sb3_rkhs.expansion import KernelExpansion
from sb3_rkhs.rkhs_ac.policies import RKHSPolicy


def make_policy(d=2, m=2, B=None, sigma=0.4, seed=0, n_centres=6) -> RKHSPolicy:
    obs_space = spaces.Box(-3.0, 3.0, shape=(d,), dtype=np.float32)
    act_space = spaces.Box(-2.0, 2.0, shape=(m,), dtype=np.float32)
    policy = RKHSPolicy(obs_space, act_space, bandwidth=np.linspace(0.7, 1.3, d), B=B, sigma_init=sigma / 2.0)
    rng = np.random.default_rng(seed)
    policy.expansion = KernelExpansion(
        policy.kernel, rng.uniform(-2, 2, (n_centres, d)), rng.normal(size=(n_centres, m))
    )
    return policy


def random_direction(policy: RKHSPolicy, rng, n=5) -> KernelExpansion:
    return KernelExpansion(
        policy.kernel, rng.uniform(-2, 2, (n, policy.obs_dim)), rng.normal(size=(n, policy.action_dim))
    )


@pytest.mark.parametrize("B", [None, np.array([[1.0, 0.6], [0.6, 0.8]])])
def test_functional_gradient_of_log_pi_matches_finite_differences(B):
    rng = np.random.default_rng(1)
    policy = make_policy(B=B)
    S = rng.uniform(-2, 2, (4, 2))
    A = rng.uniform(-2, 2, (4, 2))
    grad = policy.log_prob_gradient(S, A)  # gradient of sum_t log pi(a_t|s_t)
    for _ in range(3):
        g = random_direction(policy, rng)
        eps = 1e-6
        plus = policy.with_mean(policy.expansion + eps * g).log_prob(S, A).sum()
        minus = policy.with_mean(policy.expansion - eps * g).log_prob(S, A).sum()
        fd = (plus - minus) / (2 * eps)
        # <grad, g>_H is the derivative along g (paper eq. 8); also equal to (a - h(s))^T Sigma^-1 g(s)
        closed = np.sum((A - policy.mean(S)) / policy.sigma**2 * g(S))
        assert grad.inner(g) == pytest.approx(fd, rel=1e-5, abs=1e-7)
        assert closed == pytest.approx(fd, rel=1e-5, abs=1e-7)


def test_log_prob_matches_scipy_and_stays_finite_at_tiny_sigma():
    from scipy.stats import multivariate_normal

    policy = make_policy()
    S = np.array([[0.1, -0.3], [1.0, 2.0]])
    A = np.array([[0.5, 0.5], [-1.0, 1.5]])
    means = policy.mean(S)
    expected = [multivariate_normal(means[i], np.diag(policy.sigma**2)).logpdf(A[i]) for i in range(2)]
    np.testing.assert_allclose(policy.log_prob(S, A), expected, rtol=1e-10)
    policy.sigma = np.array([1e-6, 1e-6])
    assert np.all(np.isfinite(policy.log_prob(S, A)))


def test_eq12_estimate_equals_finite_difference_of_return_on_one_step_bandit():
    """One state s0, one step, r(a) = -||a - a*||^2, so J(h) = -||h(s0) - a*||^2 - tr(Sigma).

    The estimator (1/T) sum_t Q(z_t) grad log pi(a_t|s_t) is evaluated in expectation exactly, with
    Gauss-Hermite nodes as the "samples" (exact for this quadratic reward), and compared along
    random RKHS directions g with the finite-difference derivative of the closed-form return.
    """
    rng = np.random.default_rng(3)
    policy = make_policy(m=2)
    s0 = np.array([[0.3, -0.4]])
    a_star = np.array([0.7, -0.2])
    nodes, weights = np.polynomial.hermite_e.hermegauss(6)  # probabilists' Hermite: E f(x), x ~ N(0, 1)
    x1, x2 = np.meshgrid(nodes, nodes, indexing="ij")
    w = (weights[:, None] * weights[None, :]).ravel() / (2 * np.pi)
    A = policy.mean(s0) + policy.sigma * np.stack([x1.ravel(), x2.ravel()], axis=1)
    Q = -np.sum((A - a_star) ** 2, axis=1)
    S = np.repeat(s0, A.shape[0], axis=0)
    score = policy.log_prob_gradient(S, A)
    estimate = KernelExpansion(policy.kernel, S, (w * Q)[:, None] * score.coefs)

    def J(expansion):
        h = policy.with_mean(expansion).mean(s0)[0]
        return -np.sum((h - a_star) ** 2) - np.sum(policy.sigma**2)

    for _ in range(3):
        g = random_direction(policy, rng)
        eps = 1e-6
        fd = (J(policy.expansion + eps * g) - J(policy.expansion - eps * g)) / (2 * eps)
        assert estimate.inner(g) == pytest.approx(fd, rel=1e-6, abs=1e-9)


def test_compatible_critic_gradient_matches_true_gradient_on_bandit():
    """Compatibility: replacing Q by the compatible critic leaves the gradient unchanged.

    In the fit's normal equations the residual Q − V − Â is orthogonal to every compatible
    feature, so Σ_t Â_t φ_t equals Σ_t (Q_t − V_t) φ_t up to the ridge, sample by sample; and that
    Monte-Carlo gradient estimates the true one, −2 E_s[(h(s) − a*) g(s)] along a direction g.
    """
    rng = np.random.default_rng(4)
    policy = make_policy(d=1, m=1, sigma=0.5, n_centres=3)
    n = 4000
    S = rng.uniform(-1, 1, (n, 1))
    A = policy.sample(S, rng)
    a_star = 0.5
    Q = -((A[:, 0] - a_star) ** 2)
    whitened = (A - policy.mean(S)) / policy.sigma
    K = policy.state_gram(S)
    fit = fit_critic(K, compatible_gram(K, whitened), Q, baseline="kernel", ridge=1e-6)
    g_critic = KernelExpansion(policy.kernel, S, fit.advantages[:, None] * policy.score(S, A) / n)
    g_monte_carlo = KernelExpansion(policy.kernel, S, (Q - fit.values)[:, None] * policy.score(S, A) / n)
    for _ in range(3):
        g = random_direction(policy, rng, n=3)
        assert g_critic.inner(g) == pytest.approx(g_monte_carlo.inner(g), rel=1e-3, abs=1e-6)
    g = KernelExpansion(policy.kernel, np.zeros((1, 1)), np.ones((1, 1)))
    true = np.mean(-2.0 * (policy.mean(S)[:, 0] - a_star) * g(S)[:, 0])
    assert g_critic.inner(g) == pytest.approx(true, rel=0.1)


def test_compatible_critic_recovers_planted_advantage():
    rng = np.random.default_rng(5)
    policy = make_policy(d=2, m=2, sigma=0.6)
    n = 600
    S = rng.uniform(-2, 2, (n, 2))
    A = policy.sample(S, rng)
    whitened = (A - policy.mean(S)) / policy.sigma
    K = policy.state_gram(S)
    Kh = compatible_gram(K, whitened)
    planted = rng.choice(n, 8, replace=False)
    advantage = Kh[:, planted] @ rng.normal(size=8)  # lies in H_K^h
    value = np.sin(S[:, 0]) + 0.5 * S[:, 1]
    fit = fit_critic(K, Kh, value + advantage, baseline="kernel", ridge=1e-4)
    err = np.linalg.norm(fit.advantages - advantage) / np.linalg.norm(advantage)
    assert err < 0.1
    assert fit.r2 > 0.99


def test_critic_with_zero_advantages_gives_zero_not_nan():
    policy = make_policy()
    rng = np.random.default_rng(6)
    S = rng.uniform(-2, 2, (50, 2))
    A = policy.sample(S, rng)
    K = policy.state_gram(S)
    for method in ("ridge", "kmp"):
        fit = fit_critic(K, compatible_gram(K, (A - policy.mean(S)) / policy.sigma), np.full(50, 3.0), method=method)
        np.testing.assert_array_equal(fit.advantages, 0.0)
        assert np.all(np.isfinite(fit.values))


def make_batch(lengths, terminated, rng, d=1, m=1) -> EpisodeBatch:
    ids = np.concatenate([np.full(n, i) for i, n in enumerate(lengths)])
    t = np.concatenate([np.arange(n) for n in lengths])
    N = len(ids)
    return EpisodeBatch(
        observations=rng.normal(size=(N, d)),
        actions=rng.normal(size=(N, m)),
        rewards=rng.uniform(size=N),
        episode_ids=ids,
        timesteps=t,
        terminated=np.asarray(terminated),
        final_observations=rng.normal(size=(len(lengths), d)),
    )


def test_returns_to_go_match_brute_force_with_bootstrap():
    rng = np.random.default_rng(7)
    batch = make_batch([5, 3, 7], [True, False, False], rng)
    boot = np.array([10.0, 20.0, 30.0])
    gamma = 0.9
    G = discounted_returns(batch, gamma, boot)
    expected = []
    for i, n in enumerate(batch.episode_lengths):
        r = batch.rewards[batch.episode_ids == i]
        tail = 0.0 if batch.terminated[i] else boot[i]
        for t in range(n):
            expected.append(sum(gamma ** (k - t) * r[k] for k in range(t, n)) + gamma ** (n - t) * tail)
    np.testing.assert_allclose(G, expected, rtol=1e-12)
    np.testing.assert_allclose(
        discounted_returns(batch, gamma, None)[batch.timesteps == 0], batch.episode_returns(gamma)
    )


def test_importance_sampling_matches_brute_force_and_reduces_to_batch_mean():
    rng = np.random.default_rng(8)
    batch = make_batch([4, 4, 2], [False, False, True], rng)
    gamma = 0.95
    zero = np.zeros((1, batch.n_steps))
    est0, ess0 = importance_sampled_returns(batch, zero, gamma)
    assert est0[0] == pytest.approx(np.mean(batch.episode_returns(gamma)))
    assert ess0[0] == pytest.approx(batch.n_episodes)
    log_ratios = rng.normal(scale=0.3, size=(2, batch.n_steps))
    est, ess = importance_sampled_returns(batch, log_ratios, gamma)
    for k in range(2):
        # brute force: weights frozen after an episode's end, rewards zero there
        total = 0.0
        for t in range(4):
            num = den = 0.0
            for i in range(batch.n_episodes):
                sel = batch.episode_ids == i
                lr, r = log_ratios[k, sel], batch.rewards[sel]
                w = np.exp(lr[: t + 1].sum())
                num += w * (r[t] if t < sel.sum() else 0.0)
                den += w
            total += gamma**t * num / den
        assert est[k] == pytest.approx(total, rel=1e-10)
        W = np.array([np.exp(log_ratios[k, batch.episode_ids == i].sum()) for i in range(3)])
        assert ess[k] == pytest.approx(W.sum() ** 2 / np.sum(W**2), rel=1e-10)


def test_select_importance_step_stops_at_low_ess():
    estimates = np.array([1.0, 2.0, 3.0, 10.0])
    assert select_importance_step(estimates, np.array([10, 9, 8, 1.0]), min_ess=3) == 2
    assert select_importance_step(estimates, np.array([10, 1, 8, 9.0]), min_ess=3) == 0
    assert select_importance_step(estimates, np.array([1, 1, 1, 1.0]), min_ess=3) == 0
    assert select_importance_step(estimates, np.full(4, 10.0), min_ess=3) == 3


def test_step_size_grid_is_the_papers_grid():
    grid = step_size_grid()
    assert grid.shape == (50,)
    assert grid[0] == pytest.approx(1e-7)
    assert grid[49] == pytest.approx(0.01 * (1.1**49 - 1) + 1e-7)
    assert np.all(np.diff(grid) > 0)
    with pytest.raises(ValueError, match="at least one candidate"):
        step_size_grid(0)
