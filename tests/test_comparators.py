"""The paper's comparison controllers (Para, Nat, ParaC, RKHS1): gradients against finite differences
and brute force, exact step scoring, centre placement, fairness options and validation.

The SB3-behaviour tests run for every controller through ``ALGORITHM_SPECS`` in conftest.py.
"""

import gymnasium as gym
import numpy as np
import pytest
from conftest import TOY
from gymnasium import spaces
from numpy.polynomial.hermite_e import hermegauss
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor

import sb3_rkhs
from sb3_rkhs import (
    ExpFamilyRKHSActorCritic,
    NaturalActorCritic,
    ParametricActorCritic,
    ParametricCentresActorCritic,
    RKHSActorCritic,
)
from sb3_rkhs.common.gaussian import GaussianActorCritic
from sb3_rkhs.common.rollout import EpisodeBatch
from sb3_rkhs.comparators.parametric.policies import kernel_centre_gradient
from sb3_rkhs.expansion import KernelExpansion
from sb3_rkhs.kernels import ScalarKernel


class Box2Env(gym.Env):
    """d = 2, m = 2, with an asymmetric action box (so the mean's centre offset is exercised)."""

    def __init__(self, bounded: bool = True) -> None:
        high = np.full(2, 2.0 if bounded else np.inf, dtype=np.float32)
        self.observation_space = spaces.Box(-high, high, dtype=np.float32)
        self.action_space = spaces.Box(np.array([-1.0, 0.0], np.float32), np.array([1.0, 2.0], np.float32))

    def reset(self, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        self.s = self.np_random.uniform(-1, 1, 2).astype(np.float32)
        return self.s, {}

    def step(self, action):
        self.t += 1
        self.s = np.clip(self.s + 0.1 * np.asarray(action) + 0.01 * self.np_random.standard_normal(2), -2, 2).astype(
            np.float32
        )
        return self.s, float(np.exp(-np.sum(self.s**2))), False, self.t >= 10, {}


def make_batch(observations: np.ndarray, actions: np.ndarray) -> EpisodeBatch:
    n = observations.shape[0]
    return EpisodeBatch(
        observations=observations,
        actions=actions,
        rewards=np.zeros(n),
        episode_ids=np.zeros(n, dtype=int),
        timesteps=np.arange(n),
        terminated=np.array([True]),
        final_observations=observations[-1:],
    )


def gaussian_batch(model, n: int = 8, seed: int = 1):
    """States in the box and actions drawn around the current mean; per-step weights like Â_t/N."""
    rng = np.random.default_rng(seed)
    obs = rng.uniform(-1.5, 1.5, (n, model.policy.obs_dim))
    actions = model.policy.sample(obs, rng)
    return make_batch(obs, actions), rng.standard_normal(n) / n


def finite_difference(f, x: np.ndarray, h: float = 1e-5) -> np.ndarray:
    """Central differences of a scalar function f of an array x, with the shape of x."""
    grad = np.zeros_like(x)
    for index in np.ndindex(x.shape):
        up, down = x.copy(), x.copy()
        up[index] += h
        down[index] -= h
        grad[index] = (f(up) - f(down)) / (2 * h)
    return grad


#: ParametricPolicy's options (the rest of a test's keyword arguments go to the algorithm)
POLICY_OPTIONS = ("n_centres", "centres", "init_scale", "sigma_init", "kernel", "bandwidth", "bandwidth_scale")


def para_model(cls=ParametricActorCritic, env=None, **kwargs):
    kwargs = {"n_centres": 9, "init_scale": 0.3, "seed": 0, "n_episodes": 2, **kwargs}
    policy_kwargs = {key: kwargs.pop(key) for key in POLICY_OPTIONS if key in kwargs}
    return cls("ParametricPolicy", Box2Env() if env is None else env, policy_kwargs=policy_kwargs, **kwargs)


# ---------------------------------------------------------------------------------------- kernels
@pytest.mark.parametrize("name", ["rbf", "laplacian", "matern32"])
def test_kernel_centre_gradient_matches_finite_differences(name):
    rng = np.random.default_rng(0)
    kernel = ScalarKernel(name, np.array([0.7, 1.3]))
    X, C = rng.normal(size=(5, 2)), rng.normal(size=(4, 2))
    analytic = kernel_centre_gradient(kernel, X, C)
    for t in range(X.shape[0]):
        for j in range(C.shape[0]):
            numeric = finite_difference(lambda c, t=t: kernel(X[t : t + 1], c[None])[0, 0], C[j].copy())
            np.testing.assert_allclose(analytic[t, j], numeric, rtol=1e-5, atol=1e-9)


# ---------------------------------------------------------------------------------------- Para, ParaC, Nat
def surrogate(model, batch, weights, params: dict) -> float:
    """Σ_t weights_t log π_θ(a_t|s_t), the policy-gradient surrogate, at other parameters."""
    policy = model.policy.with_parameters(
        params.get("weights", model.policy.weights), params.get("centres", model.policy.centres)
    )
    return float(weights @ policy.log_prob(batch.observations, batch.actions))


def test_para_gradient_in_W_matches_finite_differences_of_the_surrogate():
    model = para_model()
    batch, weights = gaussian_batch(model)
    model._prepare_policy(batch)
    direction = model._gradient_direction(batch, weights)
    numeric = finite_difference(lambda W: surrogate(model, batch, weights, {"weights": W}), model.policy.weights.copy())
    assert direction.centres is None
    np.testing.assert_allclose(direction.weights, numeric, rtol=1e-6, atol=1e-8)
    # and the closed form (1/N) Σ_t Â_t φ(s_t) Σ⁻¹(a_t − h(s_t))ᵀ
    phi = model.policy.features(batch.observations)
    np.testing.assert_allclose(
        direction.weights, phi.T @ (weights[:, None] * model.policy.score(batch.observations, batch.actions))
    )


def test_parac_gradient_in_the_centres_matches_finite_differences_of_the_surrogate():
    model = para_model(ParametricCentresActorCritic)
    batch, weights = gaussian_batch(model)
    direction = model._gradient_direction(batch, weights)
    centres = model.policy.centres.copy()
    numeric = finite_difference(lambda C: surrogate(model, batch, weights, {"centres": C}), centres)
    assert np.max(np.abs(numeric)) > 1e-3  # random initial weights: the centre gradient is not zero
    # the gradient with the centres in bandwidth units: b² ⊙ ∂/∂C
    np.testing.assert_allclose(direction.centres, numeric * model.policy.kernel.bandwidth**2, rtol=1e-5, atol=1e-8)
    numeric_w = finite_difference(
        lambda W: surrogate(model, batch, weights, {"weights": W}), model.policy.weights.copy()
    )
    np.testing.assert_allclose(direction.weights, numeric_w, rtol=1e-6, atol=1e-8)


def test_parac_initial_weights_are_random_from_the_seed_and_para_starts_at_zero():
    a, b, c = (
        para_model(ParametricCentresActorCritic),
        para_model(ParametricCentresActorCritic),
        para_model(ParametricCentresActorCritic, seed=1),
    )
    assert np.all(a.policy.weights != 0)
    np.testing.assert_array_equal(a.policy.weights, b.policy.weights)
    assert not np.array_equal(a.policy.weights, c.policy.weights)
    assert np.all(ParametricActorCritic("ParametricPolicy", TOY, policy_kwargs={"n_centres": 5}).policy.weights == 0)


def test_parac_with_centres_from_the_first_batch_starts_at_zero_so_that_batch_is_on_policy(tmp_path):
    """The first batch is collected before its states become centres, i.e. with h = 0. The first update
    must treat it as drawn from the policy it improves: the weights start at 0, and the batch's
    log-probabilities under the policy after initialisation are those it was drawn with (h = 0)."""
    for centres, env in (("batch", TOY), ("auto", Box2Env(bounded=False))):
        model = ParametricCentresActorCritic(
            "ParametricPolicy", env, policy_kwargs={"n_centres": 6, "centres": centres}, n_episodes=2, seed=0
        )
        assert model.policy.centre_mode == "batch" and np.all(model.policy.weights == 0)
        batches = []
        prepare = model._prepare_policy

        def record(batch, prepare=prepare, batches=batches, model=model):
            prepare(batch)
            batches.append((batch, model.policy.mean(batch.observations)))

        model._prepare_policy = record
        model.learn(1)
        batch, mean_after_init = batches[0]
        np.testing.assert_array_equal(
            mean_after_init, np.broadcast_to(model.policy.action_centre, mean_after_init.shape)
        )
        assert np.any(model.policy.weights != 0)  # the first step moved the weights
    model.save(tmp_path / "parac")
    loaded = ParametricCentresActorCritic.load(tmp_path / "parac")
    np.testing.assert_array_equal(loaded.policy.weights, model.policy.weights)
    with pytest.raises(ValueError, match=r"init_scale=0.2 needs centres known before the first batch"):
        ParametricCentresActorCritic(
            "ParametricPolicy", TOY, policy_kwargs={"n_centres": 6, "centres": "batch", "init_scale": 0.2}
        )
    lhs = ParametricCentresActorCritic(
        "ParametricPolicy", TOY, policy_kwargs={"n_centres": 6, "centres": "lhs"}, seed=0
    )
    assert np.all(lhs.policy.weights != 0)  # centres known at construction: random weights as before


def theta_of(policy, with_centres: bool) -> np.ndarray:
    parts = [policy.weights.ravel()] + ([policy.centres.ravel()] if with_centres else [])
    return np.concatenate(parts)


def policy_at(policy, theta: np.ndarray, with_centres: bool):
    n, m = policy.weights.shape
    centres = theta[n * m :].reshape(policy.centres.shape) if with_centres else policy.centres
    return policy.with_parameters(theta[: n * m].reshape(n, m), centres)


class NaturalCentresActorCritic(NaturalActorCritic):
    """Nat that also moves its centres: the two class options compose (a subclass that sets both)."""

    adapt_centres = True


@pytest.mark.parametrize("adapt_centres", [False, True])
def test_nat_direction_equals_inverse_brute_force_fisher_times_gradient(adapt_centres):
    cls = NaturalCentresActorCritic if adapt_centres else NaturalActorCritic
    model = para_model(cls, fisher_ridge=1e-3)
    policy = model.policy
    policy.sigma = np.array([0.4, 0.7])
    batch, weights = gaussian_batch(model, n=6)
    obs = batch.observations
    theta = theta_of(policy, adapt_centres)

    def log_pi(th, s, a):
        return float(policy_at(policy, th, adapt_centres).log_prob(s[None], a[None])[0])

    # brute force: F = (1/N) Σ_t E_{a∼π(·|s_t)}[g gᵀ], g = ∇_θ log π(a|s_t) by central differences,
    # E_a by Gauss-Hermite quadrature (exact: g gᵀ is quadratic in a)
    nodes, node_weights = hermegauss(3)
    node_weights = node_weights / node_weights.sum()
    fisher = np.zeros((theta.size, theta.size))
    for t in range(obs.shape[0]):
        mean = policy.mean(obs[t : t + 1])[0]
        for i, xi in enumerate(nodes):
            for j, xj in enumerate(nodes):
                a = mean + policy.sigma * np.array([xi, xj])
                g = finite_difference(lambda th, t=t, a=a: log_pi(th, obs[t], a), theta.copy())
                fisher += node_weights[i] * node_weights[j] * np.outer(g, g)
    fisher /= obs.shape[0]
    np.testing.assert_allclose(model.fisher_matrix(obs), fisher, rtol=1e-5, atol=1e-6 * np.abs(fisher).max())
    if not adapt_centres:  # the closed form F = E[φφᵀ] ⊗ Σ⁻¹
        phi = policy.features(obs)
        np.testing.assert_allclose(
            fisher, np.kron(phi.T @ phi / obs.shape[0], np.diag(policy.sigma**-2.0)), rtol=1e-5, atol=1e-8
        )
    gradient = finite_difference(
        lambda th: float(weights @ policy_at(policy, th, adapt_centres).log_prob(obs, batch.actions)), theta.copy()
    )
    ridge = 1e-3 * np.mean(np.diag(fisher))
    expected = np.linalg.solve(fisher + ridge * np.eye(theta.size), gradient)
    direction = model._gradient_direction(batch, weights)
    np.testing.assert_allclose(direction.vector(), expected, rtol=1e-4, atol=1e-6 * np.abs(expected).max())
    # it is not the Euclidean gradient
    assert not np.allclose(
        direction.vector() / np.linalg.norm(direction.vector()), gradient / np.linalg.norm(gradient), atol=1e-2
    )


@pytest.mark.parametrize("cls", [ParametricActorCritic, ParametricCentresActorCritic])
def test_parametric_compatible_gram_is_the_gram_of_the_score_features(cls):
    model = para_model(cls)
    policy = model.policy
    batch, _ = gaussian_batch(model, n=7)
    with_centres = model.adapt_centres
    theta = theta_of(policy, with_centres)
    obs, noise = batch.observations, policy.standardized_noise(batch.observations, batch.actions)
    # ψ_t = J(s_t)ᵀ z_t, with the mean's Jacobian J by central differences
    features = np.zeros((obs.shape[0], theta.size))
    for t in range(obs.shape[0]):
        for k in range(policy.action_dim):
            features[t] += noise[t, k] * finite_difference(
                lambda th, t=t, k=k: policy_at(policy, th, with_centres).mean(obs[t : t + 1])[0, k], theta.copy()
            )
    factors = model._compatible_factors(batch)
    expected = features @ features.T
    np.testing.assert_allclose(factors.gram(None, None, model.policy.state_gram(obs)), expected, rtol=1e-6, atol=1e-8)
    # a block of it (rows × a subset of columns), as the critic forms it on large batches
    rows, cols = np.array([0, 2, 5]), np.array([1, 2, 6])
    block = factors.gram(rows, cols, model.policy.state_gram(obs[rows], obs[cols]))
    np.testing.assert_allclose(block, expected[np.ix_(rows, cols)], rtol=1e-6, atol=1e-8)


def test_parac_candidate_log_ratios_are_exact_for_every_step():
    model = para_model(ParametricCentresActorCritic)
    policy = model.policy
    batch, weights = gaussian_batch(model)
    direction = model._gradient_direction(batch, weights)
    steps = np.array([0.0, 0.05, 0.5, 2.0])
    ratios = model._candidate_log_ratios(batch, direction, steps)
    b = policy.kernel.bandwidth
    for k, eta in enumerate(steps):
        W, C = policy.weights + eta * direction.weights, policy.centres + eta * direction.centres
        diff = (batch.observations[:, None, :] - C[None]) / b
        mean = policy.action_centre + np.exp(-0.5 * np.sum(diff**2, axis=2)) @ W
        z = (batch.actions - mean) / policy.sigma
        log_p = -0.5 * np.sum(z**2, axis=1) - np.sum(np.log(policy.sigma)) - np.log(2 * np.pi)
        np.testing.assert_allclose(ratios[k], log_p - policy.log_prob(batch.observations, batch.actions), atol=1e-10)
    # a linearised score (the default for a mean linear in the step) would be wrong at large steps
    linear = GaussianActorCritic._candidate_log_ratios(model, batch, direction, steps)
    assert not np.allclose(linear[-1], ratios[-1])


def test_centre_placement_grid_lhs_and_batch():
    toy = ParametricActorCritic("ParametricPolicy", TOY, policy_kwargs={"n_centres": 20}, seed=0).policy
    np.testing.assert_allclose(toy.centres[:, 0], -4 + 0.4 * (np.arange(20) + 0.5))  # midpoints of 20 cells
    grid = para_model(n_centres=9).policy
    assert grid.centre_mode == "grid" and len(np.unique(grid.centres[:, 0])) == 3
    lhs = para_model(n_centres=7).policy
    assert lhs.centre_mode == "lhs"
    for dim, (lo, hi) in enumerate([(-2.0, 2.0), (-2.0, 2.0)]):
        strata = np.floor((lhs.centres[:, dim] - lo) / (hi - lo) * 7).astype(int)
        assert sorted(strata) == list(range(7))  # every stratum once per dimension
    unbounded = para_model(env=Box2Env(bounded=False), n_centres=5, seed=3, init_scale=None)
    assert unbounded.policy.centre_mode == "batch" and unbounded.policy.centres is None
    unbounded.learn(1)
    visited = {tuple(row) for row in unbounded.policy.centres}
    assert len(visited) == 5
    with pytest.raises(ValueError, match="k\\^d"):
        para_model(n_centres=7, centres="grid")
    with pytest.raises(ValueError, match="bounded"):
        para_model(env=Box2Env(bounded=False), centres="lhs", init_scale=None)


def test_batch_centres_are_states_of_the_first_batch():
    model = para_model(env=Box2Env(bounded=False), n_centres=6, seed=4, init_scale=None)
    batches = []
    prepare = model._prepare_policy
    model._prepare_policy = lambda batch: (batches.append(batch), prepare(batch))[1]
    model.learn(1)
    states = {tuple(row) for row in batches[0].observations}
    assert all(tuple(row) in states for row in model.policy.centres)


def test_only_parac_moves_the_centres():
    para, parac = (
        cls("ParametricPolicy", TOY, policy_kwargs={"n_centres": 10}, seed=0, n_episodes=4)
        for cls in (ParametricActorCritic, ParametricCentresActorCritic)
    )
    start_para, start_parac = para.policy.centres.copy(), parac.policy.centres.copy()
    para.learn(3 * 4 * 20)
    parac.learn(3 * 4 * 20)
    np.testing.assert_array_equal(para.policy.centres, start_para)
    assert not np.allclose(parac.policy.centres, start_parac)


# ---------------------------------------------------------------------------------------- RKHS1
def rkhs1_model(policy_kwargs=None, **kwargs):
    kwargs = {"max_centres": 10, "seed": 0, "n_episodes": 2, **kwargs}
    return ExpFamilyRKHSActorCritic(
        "ExpFamilyPolicy", TOY, policy_kwargs={"action_grid": 11, **(policy_kwargs or {})}, **kwargs
    )


def score_expansion(policy, observations, actions, weights) -> KernelExpansion:
    """Σ_t w_t ψ_t as an explicit expansion on S × A, ψ_t = k((s_t, a_t), ·) − Σ_j p_j(s_t) k((s_t, b_j), ·):
    centres (s_t, a_t) with weight w_t and (s_t, b_j) with weight −w_t p_j(s_t) (the reference that the
    policy's closed forms are checked against)."""
    n, g = observations.shape[0], policy.grid.shape[0]
    probs = policy.probabilities(observations)
    centres = np.vstack(
        [
            np.hstack([observations, actions]),
            np.hstack([np.repeat(observations, g, axis=0), np.tile(policy.grid, (n, 1))]),
        ]
    )
    coefs = np.concatenate([weights, -(weights[:, None] * probs).ravel()])[:, None]
    return KernelExpansion(policy.kernel, centres, coefs)


def random_function(policy, n: int, rng: np.random.Generator) -> KernelExpansion:
    centres = np.hstack([rng.uniform(-4, 4, (n, 1)), rng.uniform(-1, 1, (n, 1))])
    return KernelExpansion(policy.kernel, centres, rng.normal(scale=2.0, size=(n, 1)))


def rkhs1_setup(n: int = 6, seed: int = 0):
    rng = np.random.default_rng(seed)
    model = rkhs1_model()
    policy = model.policy
    policy.expansion = random_function(policy, 5, rng)
    policy.temperature = 0.7
    obs = rng.uniform(-4, 4, (n, 1))
    actions = policy.grid[rng.integers(policy.grid.shape[0], size=n)]
    return model, policy, obs, actions, rng.standard_normal(n) / n, rng


def brute_force_product_kernel(policy, x, y) -> float:
    """k((s, a), (s', a')) = κ_S(s, s') κ_A(a, a'), written out for the RBF."""
    bs, ba = policy.bandwidth[0], policy.action_bandwidth[0]
    return float(np.exp(-0.5 * ((x[0] - y[0]) / bs) ** 2) * np.exp(-0.5 * ((x[1] - y[1]) / ba) ** 2))


def brute_force_gradient(policy, obs, actions, weights, query) -> np.ndarray:
    """Σ_t w_t ∇_f log π(a_t|s_t) at the query points, with E_b computed exactly on the grid, by loops."""
    f = policy.expansion
    tau = policy.temperature
    values = np.zeros(len(query))
    for t in range(len(obs)):
        logits = np.array(
            [
                sum(
                    f.coefs[i, 0] * brute_force_product_kernel(policy, f.centres[i], (obs[t, 0], b))
                    for i in range(f.n_centres)
                )
                / tau
                for b in policy.grid[:, 0]
            ]
        )
        p = np.exp(logits - logits.max())
        p /= p.sum()
        for q, point in enumerate(query):
            own = brute_force_product_kernel(policy, (obs[t, 0], actions[t, 0]), point)
            expected = sum(
                p[j] * brute_force_product_kernel(policy, (obs[t, 0], b), point)
                for j, b in enumerate(policy.grid[:, 0])
            )
            values[q] += weights[t] / tau * (own - expected)
    return values


def test_rkhs1_functional_gradient_matches_brute_force_on_the_action_grid():
    model, policy, obs, actions, weights, rng = rkhs1_setup()
    query = np.hstack([rng.uniform(-4, 4, (15, 1)), rng.uniform(-1, 1, (15, 1))])
    expected = brute_force_gradient(policy, obs, actions, weights, query)
    tau = policy.temperature
    np.testing.assert_allclose(
        score_expansion(policy, obs, actions, weights / tau)(query)[:, 0], expected, rtol=1e-9, atol=1e-12
    )
    on_grid = np.array([[s, b] for s in obs[:, 0] for b in policy.grid[:, 0]])
    fast = policy.score_values_on_grid(obs, actions, weights / tau, obs).ravel()
    np.testing.assert_allclose(
        fast, brute_force_gradient(policy, obs, actions, weights, on_grid), rtol=1e-9, atol=1e-12
    )
    # the expectation term matters: without it the values differ
    no_expectation = sum(
        weights[t] / tau * np.array([brute_force_product_kernel(policy, (obs[t, 0], actions[t, 0]), p) for p in query])
        for t in range(len(obs))
    )
    assert not np.allclose(no_expectation, expected, atol=1e-3)
    # the algorithm's direction is this gradient, KMP-fitted on the states x grid (exact with a large budget)
    model.grad_max_centres, model.grad_tolerance = 200, 0.0
    direction = model._gradient_direction(make_batch(obs, actions), weights)
    np.testing.assert_allclose(direction(on_grid)[:, 0], fast, rtol=1e-5, atol=1e-6 * np.abs(fast).max())


def test_rkhs1_gradient_is_the_derivative_of_the_log_policy_along_any_direction():
    _, policy, obs, actions, weights, rng = rkhs1_setup(seed=2)
    gradient = score_expansion(policy, obs, actions, weights / policy.temperature)
    for _ in range(3):
        g = random_function(policy, 4, rng)

        def objective(eps, g=g):
            return float(weights @ policy.with_function(policy.expansion + eps * g).log_prob(obs, actions))

        numeric = (objective(1e-5) - objective(-1e-5)) / 2e-5
        np.testing.assert_allclose(gradient.inner(g), numeric, rtol=1e-6)


def test_rkhs1_compatible_gram_is_the_inner_product_of_the_score_features():
    _, policy, obs, actions, _, _ = rkhs1_setup(n=5, seed=3)
    features = [score_expansion(policy, obs[t : t + 1], actions[t : t + 1], np.ones(1)) for t in range(len(obs))]
    brute = np.array([[fi.inner(fj) for fj in features] for fi in features])
    np.testing.assert_allclose(policy.compatible_gram(obs, actions), brute, rtol=1e-9, atol=1e-12)
    rows, cols = np.array([0, 3]), np.array([1, 3, 4])
    block = policy.compatible_factors(obs, actions).gram(rows, cols, policy.state_gram(obs[rows], obs[cols]))
    np.testing.assert_allclose(block, brute[np.ix_(rows, cols)], rtol=1e-9, atol=1e-12)


def test_rkhs1_candidate_log_ratios_are_exact():
    model, policy, obs, actions, weights, rng = rkhs1_setup(seed=4)
    direction = random_function(policy, 3, rng)
    steps = np.array([0.0, 0.3, 3.0])
    ratios = model._candidate_log_ratios(make_batch(obs, actions), direction, steps)
    for k, eta in enumerate(steps):
        stepped = policy.with_function(policy.expansion + eta * direction)
        np.testing.assert_allclose(
            ratios[k], stepped.log_prob(obs, actions) - policy.log_prob(obs, actions), atol=1e-10
        )
    # the unit step changes the logits by at most one nat on the batch's states x grid
    scale = model._step_scale(direction, make_batch(obs, actions))
    assert np.isclose(np.max(np.abs(policy.grid_values(direction, obs))) / policy.temperature, scale)


def test_rkhs1_samples_follow_the_grid_probabilities_and_act_greedily():
    _, policy, obs, _, _, _ = rkhs1_setup(seed=5)
    probs = policy.probabilities(obs[:1])[0]
    draws = policy.sample(np.repeat(obs[:1], 20_000, axis=0), np.random.default_rng(0))
    frequencies = np.array([np.mean(draws[:, 0] == b) for b in policy.grid[:, 0]])
    assert np.all(np.abs(frequencies - probs) <= 4 * np.sqrt(probs * (1 - probs) / 20_000) + 1e-3)
    assert np.ptp(probs) > 0.05  # a non-uniform f, so the check has teeth
    np.testing.assert_allclose(np.exp(policy.log_prob(np.repeat(obs[:1], 11, axis=0), policy.grid)), probs)
    assert policy.deterministic_action(obs[:1])[0, 0] == policy.grid[np.argmax(probs), 0]
    # f = 0 is uniform, and acts at the centre of the box
    fresh = rkhs1_model().policy
    np.testing.assert_allclose(fresh.probabilities(obs), 1 / 11)
    np.testing.assert_array_equal(fresh.deterministic_action(obs), 0.0)


def test_rkhs1_temperature_follows_the_sigma_schedule():
    model = rkhs1_model(sigma_decay=0.5, sigma_min=0.1, policy_kwargs={"sigma_init": 0.5})
    model.learn(3 * 2 * 20)
    assert model.policy.temperature == pytest.approx(0.2)  # 1 → 0.5 → 0.25 → floor 0.1/0.5
    np.testing.assert_array_equal(model.policy.sigma, [model.policy.temperature])


# ---------------------------------------------------------------------------------------- fairness and plumbing
def test_fairness_options_give_the_same_kernel_budget_samples_and_grid():
    """The paper's fairness conditions are constructor options of every controller."""
    shared = {"n_episodes": 7, "n_step_candidates": 13, "step_size": "importance", "seed": 0}
    kernel = {"kernel": "rbf", "bandwidth": "range", "bandwidth_scale": 2.0}
    models = [
        RKHSActorCritic("RKHSPolicy", TOY, max_centres=20, policy_kwargs=kernel, **shared),
        ParametricActorCritic("ParametricPolicy", TOY, policy_kwargs={"n_centres": 20, **kernel}, **shared),
        NaturalActorCritic("ParametricPolicy", TOY, policy_kwargs={"n_centres": 20, **kernel}, **shared),
        ParametricCentresActorCritic("ParametricPolicy", TOY, policy_kwargs={"n_centres": 20, **kernel}, **shared),
        ExpFamilyRKHSActorCritic("ExpFamilyPolicy", TOY, max_centres=20, policy_kwargs=kernel, **shared),
    ]
    states = np.linspace(-4, 4, 9)[:, None]
    reference = models[0].policy.state_gram(states)
    for model in models:
        np.testing.assert_array_equal(model.policy.bandwidth, [1.6])
        np.testing.assert_array_equal(model.policy.state_gram(states), reference)
        assert (model.n_episodes, model.n_step_candidates, model.step_size) == (7, 13, "importance")
        assert getattr(model, "max_centres", None) == 20 or model.policy.n_centres == 20


def test_zoo_keys_and_thin_subclasses():
    assert sb3_rkhs.ALGOS["para"] is ParametricActorCritic
    assert sb3_rkhs.ALGOS["nat"] is NaturalActorCritic
    assert sb3_rkhs.ALGOS["parac"] is ParametricCentresActorCritic
    assert sb3_rkhs.ALGOS["rkhs1"] is ExpFamilyRKHSActorCritic
    nat, parac = NaturalActorCritic("ParametricPolicy", TOY), ParametricCentresActorCritic("ParametricPolicy", TOY)
    assert nat.natural and not nat.adapt_centres and parac.adapt_centres and not parac.natural


def test_nat_loads_as_nat(tmp_path):
    model = NaturalActorCritic("ParametricPolicy", TOY, policy_kwargs={"n_centres": 5}, seed=0, n_episodes=2)
    model.learn(2 * 20)
    model.save(tmp_path / "nat.zip")
    loaded = NaturalActorCritic.load(tmp_path / "nat.zip")
    assert loaded.natural and loaded.fisher_ridge == model.fisher_ridge
    np.testing.assert_array_equal(loaded.policy.weights, model.policy.weights)


@pytest.mark.parametrize(
    "cls, policy, kwargs",
    [
        (ParametricActorCritic, "ParametricPolicy", {"policy_kwargs": {"n_centres": 20}}),
        (NaturalActorCritic, "ParametricPolicy", {"policy_kwargs": {"n_centres": 20}}),
        (ParametricCentresActorCritic, "ParametricPolicy", {"policy_kwargs": {"n_centres": 20}}),
        (ExpFamilyRKHSActorCritic, "ExpFamilyPolicy", {"max_centres": 20}),
    ],
    ids=["para", "nat", "parac", "rkhs1"],
)
def test_comparators_learn_toy(cls, policy, kwargs):
    """Each controller moves well beyond doing nothing (about 1.0) within 3,000 env steps."""
    model = cls(policy, TOY, seed=0, **kwargs)
    model.learn(3_000)
    env = Monitor(gym.make(TOY))
    env.reset(seed=5)
    mean, _ = evaluate_policy(model, env, n_eval_episodes=10)
    assert mean > 8.0
