"""Where a trained RKHSSAC actor's kernel part acts: its dictionary's reach on the states it visits.

RKHSSAC takes its kernel's bandwidth and its linear part's standardisation once, when training
starts, and fills its dictionary from the first replay states; the mean is
μ(s) = Σ_i κ(c_i, s) α_i + Wᵀ f(s). If the trained policy visits states far from every centre, the
kernel part is near 0 there and μ is its linear part alone, on features clipped at
±``clip_observations`` (5 by default) of the first states' standard deviations. For each saved
model, over deterministic episodes of its env, this prints:

- the largest kernel value from each visited state to the dictionary, max_i κ(c_i, s) (quantiles;
  1 on a centre, near 0 far from all of them), and the same for the centres' own states;
- the root-mean-square of the kernel part and of the linear part of μ on the visited states;
- the share of visited states whose standardised feature is clipped, for each state dimension
  where it exceeds 1%, the visited states' mean, and the ratio of their standard deviation to the
  one the statistics were taken with;
- the return of the same episodes with the kernel part removed (μ the linear part alone).

    python benchmarks/log_run.py --env HalfCheetah-v5 --algo rkhs_sac --set defaults --seed 2 --out logs/hc2
    python benchmarks/rkhs_sac_coverage.py --env HalfCheetah-v5 logs/hc2/model.zip
"""

import argparse
from dataclasses import dataclass
from pathlib import Path
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3.common.base_class import BaseAlgorithm

import sb3_rkhs  # noqa: F401  (registers the envs)
from sb3_rkhs import RKHSSAC
from sb3_rkhs.experiments.curves import episode_returns
from sb3_rkhs.rkhs_sac.policies import KernelActor

#: quantiles of the largest kernel value that are printed
QUANTILES = (0.1, 0.25, 0.5, 0.75, 0.9)


class StateRecorder(gym.Wrapper):
    """Records every state in which an action is taken (the state a reset or a step returns, until the episode ends)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.states: list[np.ndarray] = []

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self.states.append(np.array(obs, dtype=np.float64))
        return obs, info

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        if not (terminated or truncated):
            self.states.append(np.array(obs, dtype=np.float64))
        return obs, reward, terminated, truncated, info


def visited_states(model: BaseAlgorithm, env_id: str, episodes: int, first_seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(N, d) the states in which the deterministic policy acts over ``episodes`` episodes (the sweep's
    evaluation loop), and the (episodes,) undiscounted returns.

    :param model: a trained model (any SB3 algorithm)
    :param env_id: its Gymnasium id
    :param episodes: the number of episodes (episode i reset with seed ``first_seed + i``)
    :param first_seed: the first episode's seed
    """
    recorder = StateRecorder(gym.make(env_id))
    returns = episode_returns(model, recorder, episodes, model.gamma, first_seed)[:, 0]
    recorder.close()
    return np.asarray(recorder.states), returns


def rms(values: np.ndarray) -> float:
    """The root-mean-square of ``values``."""
    return float(np.sqrt(np.mean(np.square(values))))


def quantile_text(values: np.ndarray) -> str:
    """The :data:`QUANTILES` of ``values``, formatted."""
    return ", ".join(f"q{int(100 * q)} {v:.3g}" for q, v in zip(QUANTILES, np.quantile(values, QUANTILES), strict=True))


@dataclass
class Coverage:
    """What a kernel actor's dictionary reaches on a set of states.

    :param nearest: (N,) max_i κ(c_i, s) for each state s
    :param centre_nearest: (n,) each centre's largest kernel value to another centre
    :param kernel_part: (N, m) the kernel part Σ_i κ(c_i, s) α_i of μ
    :param linear_part: (N, m) the linear part Wᵀ f(s) of μ (zeros without one)
    :param clipped: (d,) the share of states whose standardised feature is clipped, by dimension
    :param spread: (d,) the states' standard deviation over the statistics', by dimension
    """

    nearest: np.ndarray
    centre_nearest: np.ndarray
    kernel_part: np.ndarray
    linear_part: np.ndarray
    clipped: np.ndarray
    spread: np.ndarray


def coverage(actor: KernelActor, states: np.ndarray) -> Coverage:
    """The coverage figures of a trained kernel actor on (N, d) states (a dictionary of at least 2 centres)."""
    if not actor.initialized or actor.n_centres < 2:
        raise ValueError("the actor needs its statistics and at least 2 centres (train it past learning_starts first)")
    gram = actor.gram(states)
    centre_gram = actor.gram(actor.centres_array())
    np.fill_diagonal(centre_gram, 0.0)  # each centre's nearest other centre
    kernel_part = gram @ actor.coefficients()
    weights = actor.linear_weights.detach().numpy()
    linear_part = actor.linear_features(states) @ weights if actor.linear else np.zeros_like(kernel_part)
    mean, std = actor.feature_mean.detach().numpy(), actor.feature_std.detach().numpy()
    clipped = np.mean(np.abs((states - mean) / std) > actor.clip_observations, axis=0)
    return Coverage(
        gram.max(axis=1), centre_gram.max(axis=1), kernel_part, linear_part, clipped, states.std(axis=0) / std
    )


def report(path: Path, env_id: str, episodes: int, first_seed: int) -> None:
    """Print the coverage figures of one saved model."""
    model = RKHSSAC.load(path, device="cpu")
    actor = model.actor
    states, returns = visited_states(model, env_id, episodes, first_seed)
    cover = coverage(actor, states)
    print(f"{path}: {episodes} deterministic episodes of {env_id}, {len(states)} states, return {np.mean(returns):.1f}")
    print(f"  dictionary: {actor.n_centres} centres of {actor.max_centres}")
    print(f"  max_i k(c_i, s) on visited states: {quantile_text(cover.nearest)}")
    print(f"  max_j k(c_i, c_j), each centre's nearest other centre: {quantile_text(cover.centre_nearest)}")
    print(f"  share of visited states with max_i k(c_i, s) < 0.01: {np.mean(cover.nearest < 0.01):.3f}")
    print(
        f"  RMS of mu's kernel part {rms(cover.kernel_part):.3f}, of its linear part {rms(cover.linear_part):.3f}"
        " (pre-squash)"
    )
    dims = [j for j in range(states.shape[1]) if cover.clipped[j] > 0.01]
    clipped_text = ", ".join(f"dim {j}: {cover.clipped[j]:.2f}" for j in dims) or "none above 1%"
    print(f"  share of states clipped at +-{actor.clip_observations:g} sd, by dimension: {clipped_text}")
    print("  visited mean, by dimension: " + " ".join(f"{m:.2f}" for m in states.mean(axis=0)))
    print("  visited std / the statistics' std, by dimension: " + " ".join(f"{s:.2f}" for s in cover.spread))
    with th.no_grad():
        actor.theta.zero_()  # the kernel part removed (on this loaded copy): mu is the linear part alone
    _, linear_returns = visited_states(model, env_id, episodes, first_seed)
    print(f"  return with the kernel part removed (the linear part alone): {np.mean(linear_returns):.1f}")


def parse_episode_arguments(parser: argparse.ArgumentParser) -> argparse.Namespace:
    """Add ``--episodes`` and ``--first-seed`` (the sweep's evaluation episodes) to ``parser`` and parse."""
    parser.add_argument("--episodes", type=int, default=10, help="deterministic episodes per model")
    parser.add_argument("--first-seed", type=int, default=10_000, help="the first episode's reset seed")
    args = parser.parse_args()
    if args.episodes < 1:
        raise SystemExit(f"--episodes must be at least 1, got {args.episodes}")
    return args


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("models", type=Path, nargs="+", help="saved RKHSSAC models (.zip)")
    parser.add_argument("--env", required=True, help="the Gymnasium id the models were trained on")
    args = parse_episode_arguments(parser)
    for path in args.models:
        report(path, args.env, args.episodes, args.first_seed)


if __name__ == "__main__":
    main()
