"""Optimal expected returns of Toy, MountainCar and PendulumSwingup from s0, by grid dynamic programming.

Finite-horizon value iteration with time-dependent values V_t, t = H..0, on a regular state grid
(periodic in the pendulum angle), a discretised action set, Gauss-Hermite quadrature of the
transition noise and multilinear interpolation of V between grid nodes:

    V_H = 0,    V_t(s) = r(s) + gamma * max_a  sum_k w_k V_{t+1}(f(s, a, eps_k)).

The reward is paid for the state in which the action is taken, as in the environments. The
dynamics f and reward r are the environments' own vectorised module functions, called with the
constants of a default-constructed environment, and H is the registered horizon. Each
(action, noise node) pair maps the grid to off-grid points; their interpolation weights form one
sparse matrix, built once, so a backup is a single sparse mat-vec. The undiscounted (gamma = 1)
and discounted (gamma = 0.99) optima are separate DPs, since their optimal policies differ.

The DP value is an estimate of the true optimum (interpolation and the finite action set bias it
slightly, in either direction). ``--episodes`` therefore also runs the DP's greedy policy (a
one-step look-ahead on the stored V_{t+1}) in the real environment and reports its mean return, an
unbiased estimate of a return that some policy achieves, hence of a lower bound on the optimum.

Usage::

    python benchmarks/optimum_dp.py --env all
    python benchmarks/optimum_dp.py --env pendulum --grid 251 --actions 13
"""

import argparse
import itertools
import time
from collections.abc import Callable
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
from numpy.polynomial.hermite_e import hermegauss
from scipy import sparse

from sb3_rkhs.envs import ENV_SPECS
from sb3_rkhs.envs.mountain_car import MountainCarEnv, mountain_car_dynamics, mountain_car_reward
from sb3_rkhs.envs.pendulum import PendulumSwingupEnv, pendulum_dynamics, pendulum_reward
from sb3_rkhs.envs.toy import ToyEnv, toy_dynamics, toy_reward

GAMMA = 0.99

#: per environment: (grid nodes per state dimension, actions, Gauss-Hermite nodes per noise dimension),
#: chosen where the optima have converged to about 0.1%. The Toy reward has a kink at the target, where
#: Gauss-Hermite converges slowly (9 nodes overestimate the optimum by ~0.05), hence 41 nodes there;
#: the MountainCar optimum is bang-bang (3 actions give the same value as 9).
DEFAULTS = {
    "toy": (801, 201, 41),
    "mountaincar": (191, 5, 5),
    "pendulum": (201, 11, 2),
}


@dataclass
class Problem:
    """A finite-horizon MDP on a regular grid.

    :param env_id: registered id of the environment
    :param axes: grid nodes per state dimension (uniformly spaced)
    :param periodic: per dimension, whether the axis wraps (its period is ``len(axis) * spacing``)
    :param actions: the discretised actions, shape (A,)
    :param noise_nodes: standard-normal quadrature nodes, shape (K, noise dimension)
    :param noise_weights: quadrature weights, shape (K,), summing to 1
    :param step: ``step(states (n, d), action, noise (K, m)) -> next states (K, n, d)``
    :param reward: ``reward(states (n, d)) -> (n,)``
    :param s0: the start state, shape (d,)
    :param horizon: H
    """

    env_id: str
    axes: list
    periodic: list
    actions: np.ndarray
    noise_nodes: np.ndarray
    noise_weights: np.ndarray
    step: Callable[[np.ndarray, float, np.ndarray], np.ndarray]
    reward: Callable[[np.ndarray], np.ndarray]
    s0: np.ndarray
    horizon: int

    @property
    def states(self) -> np.ndarray:
        """All grid nodes, shape (S, d), in row-major (C) order."""
        mesh = np.meshgrid(*self.axes, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=1)


def gauss_hermite(n_nodes: int, dim: int) -> tuple[np.ndarray, np.ndarray]:
    """Tensor-product Gauss-Hermite rule for a standard normal in ``dim`` dimensions.

    :param n_nodes: nodes per dimension
    :param dim: dimension
    :return: nodes (n_nodes**dim, dim) and weights (n_nodes**dim,)
    """
    x, w = hermegauss(n_nodes)
    w = w / w.sum()
    nodes = np.array(list(itertools.product(x, repeat=dim)))
    weights = np.prod(np.array(list(itertools.product(w, repeat=dim))), axis=1)
    return nodes, weights


def interpolation_matrix(points: np.ndarray, axes: list, periodic: list) -> sparse.csr_matrix:
    """Multilinear interpolation weights of ``points`` on the grid, as a sparse (n, S) matrix.

    Points outside a non-periodic axis are clamped to its ends.

    :param points: query points, shape (n, d)
    :param axes: uniformly spaced grid nodes per dimension
    :param periodic: per dimension, whether the axis wraps
    """
    n, d = points.shape
    sizes = [len(ax) for ax in axes]
    strides = np.cumprod([1, *sizes[::-1]])[:-1][::-1]
    lower, upper, frac = [], [], []
    for j, (ax, wraps) in enumerate(zip(axes, periodic, strict=True)):
        u = (points[:, j] - ax[0]) / (ax[1] - ax[0])
        if wraps:
            i = np.floor(u)
            frac.append(u - i)
            lower.append(np.mod(i, sizes[j]).astype(np.int64))
            upper.append(np.mod(i + 1, sizes[j]).astype(np.int64))
        else:
            u = np.clip(u, 0.0, sizes[j] - 1)
            i = np.minimum(np.floor(u), sizes[j] - 2)
            frac.append(u - i)
            lower.append(i.astype(np.int64))
            upper.append(i.astype(np.int64) + 1)
    rows, cols, vals = [], [], []
    for corner in itertools.product((0, 1), repeat=d):
        weight = np.ones(n)
        col = np.zeros(n, dtype=np.int64)
        for j, c in enumerate(corner):
            weight = weight * (frac[j] if c else 1.0 - frac[j])
            col += (upper[j] if c else lower[j]) * strides[j]
        rows.append(np.arange(n))
        cols.append(col)
        vals.append(weight)
    return sparse.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, int(np.prod(sizes)))
    )


def transition_matrix(problem: Problem) -> sparse.csr_matrix:
    """Expected-next-value operator of every action, stacked: shape (A * S, S), row a * S + s."""
    states = problem.states
    n_states = len(states)
    blocks = []
    for a in problem.actions:
        nxt = problem.step(states, a, problem.noise_nodes).reshape(-1, states.shape[1])
        weights = interpolation_matrix(nxt, problem.axes, problem.periodic).tocoo()
        k = weights.row // n_states
        blocks.append(
            sparse.csr_matrix(
                (weights.data * problem.noise_weights[k], (weights.row % n_states, weights.col)),
                shape=(n_states, n_states),
            )
        )
    return sparse.vstack(blocks, format="csr")


def value_iteration(problem: Problem, transitions: sparse.csr_matrix, gamma: float) -> np.ndarray:
    """Time-dependent values V_0..V_H on the grid, shape (H + 1, S), float32 (V_H = 0)."""
    rewards = problem.reward(problem.states)
    n_states = len(rewards)
    values = np.zeros((problem.horizon + 1, n_states), dtype=np.float32)
    v = np.zeros(n_states)
    for t in range(problem.horizon - 1, -1, -1):
        v = rewards + gamma * (transitions @ v).reshape(len(problem.actions), n_states).max(axis=0)
        values[t] = v
    return values


def value_at(problem: Problem, values: np.ndarray, state: np.ndarray) -> float:
    """Interpolated value of one state."""
    return float((interpolation_matrix(np.atleast_2d(state), problem.axes, problem.periodic) @ values)[0])


def greedy_action(problem: Problem, values: np.ndarray, t: int, states: np.ndarray) -> np.ndarray:
    """Greedy actions at step ``t`` of (n, d) ``states``: each maximises the quadrature estimate of
    E[V_{t+1}(s')] over the problem's action set."""
    nxt = np.stack([problem.step(states, a, problem.noise_nodes) for a in problem.actions])
    weights = interpolation_matrix(nxt.reshape(-1, states.shape[1]), problem.axes, problem.periodic)
    continuation = (weights @ values[t + 1]).reshape(len(problem.actions), len(problem.noise_weights), len(states))
    return problem.actions[np.einsum("ake,k->ae", continuation, problem.noise_weights).argmax(axis=0)]


def greedy_episodes(
    problem: Problem, values: np.ndarray, gamma: float, episodes: int, seed: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Episodes of the greedy policy w.r.t. ``values`` in the real environment.

    The episodes (seeds ``seed``, ``seed + 1``, ...) run in lockstep, one environment each.

    :return: returns (episodes, 2) (undiscounted, discounted with ``gamma``), the states
        (episodes, H, d) in which the actions were taken, and the actions (episodes, H)
    """
    env_list = [gym.make(problem.env_id) for _ in range(episodes)]
    for e, env in enumerate(env_list):
        env.reset(seed=seed + e)
    rewards = np.zeros((episodes, problem.horizon))
    visited = np.zeros((episodes, problem.horizon, len(problem.axes)))
    taken = np.zeros((episodes, problem.horizon))
    for t in range(problem.horizon):
        states = np.stack([env.unwrapped.state for env in env_list])
        actions = greedy_action(problem, values, t, states)
        visited[:, t], taken[:, t] = states, actions
        for e, env in enumerate(env_list):
            _, rewards[e, t], *_ = env.step(np.array([actions[e]], dtype=np.float32))
    for env in env_list:
        env.close()
    returns = np.stack([rewards.sum(axis=1), rewards @ gamma ** np.arange(problem.horizon)], axis=1)
    return returns, visited, taken


def greedy_returns(problem: Problem, values: np.ndarray, gamma: float, episodes: int, seed: int) -> np.ndarray:
    """Returns of the greedy policy w.r.t. ``values`` in the real environment, shape (episodes, 2).

    See :func:`greedy_episodes`. Columns: undiscounted return, return discounted with ``gamma``.
    """
    return greedy_episodes(problem, values, gamma, episodes, seed)[0]


def toy_problem(grid: int, n_actions: int, n_noise: int) -> Problem:
    """Toy on ``grid`` nodes over [-4, 4]."""
    env = ToyEnv()
    p, std = env.dynamics_params, env.noise_std
    nodes, weights = gauss_hermite(n_noise, 1)

    def step(states, a, noise):
        return toy_dynamics(states[None, :, 0], a, std * noise[:, :1], **p)[..., None]

    return Problem(
        env_id="rkhs/Toy-v0",
        axes=[np.linspace(p["state_low"], p["state_high"], grid)],
        periodic=[False],
        actions=np.linspace(-env.action_bound, env.action_bound, n_actions),
        noise_nodes=nodes,
        noise_weights=weights,
        step=step,
        reward=lambda s: toy_reward(s[:, 0], **env.reward_params),
        s0=np.array([env.initial_state]),
        horizon=ENV_SPECS["rkhs/Toy-v0"][1],
    )


def mountain_car_problem(grid: int, n_actions: int, n_noise: int) -> Problem:
    """MountainCar on a ``grid`` x ``grid`` mesh of [-1.2, 0.7] x [-0.07, 0.07]."""
    env = MountainCarEnv()
    p, std = env.dynamics_params, env.noise_std
    nodes, weights = gauss_hermite(n_noise, 2)

    def step(states, a, noise):
        x, v = mountain_car_dynamics(
            states[None, :, 0], states[None, :, 1], a, std * noise[:, :1], std * noise[:, 1:2], **p
        )
        return np.stack([x, v], axis=-1)

    return Problem(
        env_id="rkhs/MountainCar-v0",
        axes=[np.linspace(p["x_min"], p["x_max"], grid), np.linspace(-p["v_max"], p["v_max"], grid)],
        periodic=[False, False],
        actions=np.linspace(-env.action_bound, env.action_bound, n_actions),
        noise_nodes=nodes,
        noise_weights=weights,
        step=step,
        reward=lambda s: mountain_car_reward(s[:, 0], **env.reward_params),
        s0=env.initial_state,
        horizon=ENV_SPECS["rkhs/MountainCar-v0"][1],
    )


def pendulum_problem(grid: int, n_actions: int, n_noise: int) -> Problem:
    """PendulumSwingup on a ``grid`` x ``grid`` mesh, periodic in theta; the noise has 2 x n_substeps dimensions."""
    env = PendulumSwingupEnv()
    p, std = env.dynamics_params, env.noise_std
    nodes, weights = gauss_hermite(n_noise, 2 * p["n_substeps"])

    def step(states, a, noise):
        eps = std * noise.reshape(len(noise), 1, p["n_substeps"], 2)
        theta, omega = pendulum_dynamics(states[None, :, 0], states[None, :, 1], a, eps, **p)
        return np.stack([theta, omega], axis=-1)

    return Problem(
        env_id="rkhs/PendulumSwingup-v0",
        axes=[-np.pi + 2 * np.pi * np.arange(grid) / grid, np.linspace(-p["max_speed"], p["max_speed"], grid)],
        periodic=[True, False],
        actions=np.linspace(-env.max_torque, env.max_torque, n_actions),
        noise_nodes=nodes,
        noise_weights=weights,
        step=step,
        reward=lambda s: pendulum_reward(s[:, 0]),
        s0=env.initial_state,
        horizon=ENV_SPECS["rkhs/PendulumSwingup-v0"][1],
    )


BUILDERS = {"toy": toy_problem, "mountaincar": mountain_car_problem, "pendulum": pendulum_problem}


def solve(name: str, grid: int, n_actions: int, n_noise: int, episodes: int, seed: int) -> dict:
    """Both optima of one environment, with timings and (optionally) greedy-policy checks."""
    start = time.perf_counter()
    problem = BUILDERS[name](grid, n_actions, n_noise)
    transitions = transition_matrix(problem)
    result = {
        "name": name,
        "grid": grid,
        "actions": n_actions,
        "noise_nodes": len(problem.noise_weights),
        "states": len(problem.states),
        "build_s": time.perf_counter() - start,
    }
    for label, gamma in (("undiscounted", 1.0), ("discounted", GAMMA)):
        t0 = time.perf_counter()
        values = value_iteration(problem, transitions, gamma)
        result[label] = value_at(problem, values[0], problem.s0)
        result[f"{label}_dp_s"] = time.perf_counter() - t0
        if episodes:
            t0 = time.perf_counter()
            returns = greedy_returns(problem, values, gamma, episodes, seed)[:, 0 if gamma == 1.0 else 1]
            result[f"{label}_greedy"] = (returns.mean(), returns.std(ddof=1) / np.sqrt(episodes))
            result[f"{label}_greedy_s"] = time.perf_counter() - t0
    result["total_s"] = time.perf_counter() - start
    return result


def report(result: dict) -> None:
    """Print one environment's figures."""
    print(
        f"{result['name']}: grid {result['grid']} per dim ({result['states']} states), "
        f"{result['actions']} actions, {result['noise_nodes']} noise nodes; "
        f"transition matrix built in {result['build_s']:.1f} s"
    )
    for label in ("undiscounted", "discounted"):
        line = f"  {label:>12} optimum (DP) {result[label]:8.3f}   [{result[f'{label}_dp_s']:.1f} s]"
        if f"{label}_greedy" in result:
            mean, se = result[f"{label}_greedy"]
            line += f"   greedy policy in env {mean:8.3f} +- {se:.3f}   [{result[f'{label}_greedy_s']:.1f} s]"
        print(line)
    print(f"  total {result['total_s']:.1f} s", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--env", choices=[*BUILDERS, "all"], default="all")
    parser.add_argument("--grid", type=int, help="grid nodes per state dimension (default: per env, see DEFAULTS)")
    parser.add_argument("--actions", type=int, help="number of evenly spaced actions (default: per env)")
    parser.add_argument("--noise-nodes", type=int, help="Gauss-Hermite nodes per noise dimension (default: per env)")
    parser.add_argument(
        "--episodes",
        type=int,
        default=200,
        help="episodes of the greedy DP policy run in the real env per optimum (0 to skip)",
    )
    parser.add_argument("--seed", type=int, default=0, help="first seed of the greedy-policy episodes")
    args = parser.parse_args()
    if args.grid is not None and args.grid < 3:
        parser.error("--grid must be at least 3")

    names = list(BUILDERS) if args.env == "all" else [args.env]
    start = time.perf_counter()
    results = []
    for name in names:
        grid, n_actions, n_noise = DEFAULTS[name]
        results.append(
            solve(
                name,
                args.grid or grid,
                args.actions or n_actions,
                args.noise_nodes or n_noise,
                args.episodes,
                args.seed,
            )
        )
        report(results[-1])
    print(f"total runtime {time.perf_counter() - start:.1f} s\n")
    print("# found optima (expected return from s0; paste where needed)")
    for r in results:
        key = r["name"].upper()
        print(f"{key}_OPTIMUM_UNDISCOUNTED = {r['undiscounted']:.2f}")
        print(f"{key}_OPTIMUM_DISCOUNTED = {r['discounted']:.2f}  # gamma = {GAMMA}")


if __name__ == "__main__":
    main()
