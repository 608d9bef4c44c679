"""How well RKHSSAC's function class can represent a better policy: imitate a trained teacher.

RKHSSAC's actor is μ(s) = Σ_i κ(c_i, s) α_i + Wᵀ f(s) on at most ``max_centres`` centres, with a
bandwidth and a standardisation taken from states. If a run of it ends below another learner,
either its function class cannot represent the better policy (the kernel too narrow or too wide,
too few centres, the linear part's clipped features) or its training does not find it. This
script measures the first: for each setting of the class it fits the actor to a saved teacher's
deterministic actions and evaluates the imitation, so that no actor step rule is involved.

The fit is :meth:`KernelActor.fit` (the refresh's ridge fit, in the RKHS norm) of the teacher's
pre-squash actions, artanh of its deterministic action clipped to ±``ACTION_CLIP`` (a tanh policy
cannot reach ±1 exactly), on states the teacher visits. Imitation alone drifts off the teacher's
states, so it is followed by DAgger rounds: the imitation acts, the teacher labels the states it
visits, and the actor is fitted again on all states so far. Statistics ``teacher`` takes the
bandwidth and the standardisation on those states (what a refresh does in training);
``random`` takes them on ``learning_starts`` random-action states and keeps them (what RKHSSAC
does when training starts). Returns are the mean over the sweep's deterministic evaluation
episodes (reset seeds 10000, 10001, ...); the fitted states come from other episodes.

``--optimise N1 N2 ...`` measures the training's step rule instead: a fresh actor (statistics taken
on random-action states, as RKHSSAC starts) takes RKHSSAC's own actor steps (its dictionary growth,
projected functional gradient and Adam step) on minibatches of the teacher's visited states,
against the teacher's critics, frozen, and its entropy coefficient; it is evaluated after N1,
N2, ... steps. If it reaches the teacher's return, the step rule can find the policy once the
critic is good, and what holds a run back is the critic it trains with. ``--student sac`` runs
the control: a fresh SB3 SAC actor (an MLP, its own Adam step) on the same minibatches against the
same frozen critics, so that what the frozen critic does to any actor is told apart from what the
kernel actor's step rule does.

    python benchmarks/log_run.py --env HalfCheetah-v5 --algo sac --set defaults --seed 2 --out sac2
    python benchmarks/rkhs_sac_capacity.py --env HalfCheetah-v5 --teacher-algo sac sac2/model.zip \\
        --bandwidth-scales 0.5 1 2 4 --max-centres 500 2000 --statistics random teacher
"""

import argparse
import itertools
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch as th
from rkhs_sac_coverage import visited_states
from stable_baselines3 import SAC
from stable_baselines3.common.base_class import BaseAlgorithm

from sb3_rkhs import RKHSSAC
from sb3_rkhs.experiments.configs import algorithm_classes
from sb3_rkhs.rkhs_sac.rkhs_sac import min_q_action_gradient

#: the teacher's actions (in [-1, 1]) are clipped to ± this before artanh: pre-squash targets within ±3
ACTION_CLIP = 0.995
#: reset seeds of the episodes whose states are fitted (apart from the evaluation's, from 10000)
DATA_SEED = 20_000
STATISTICS = ("random", "teacher")


def pre_squash_targets(teacher: BaseAlgorithm, states: np.ndarray) -> np.ndarray:
    """(N, m) artanh of the teacher's deterministic actions at the states, rescaled to [-1, 1] and clipped.

    :param teacher: a trained model on a Box action space
    :param states: (N, d) states
    """
    actions, _ = teacher.predict(states, deterministic=True)
    scaled = teacher.policy.scale_action(np.asarray(actions, dtype=np.float64))
    return np.arctanh(np.clip(scaled, -ACTION_CLIP, ACTION_CLIP))


def random_action_states(env_id: str, n_steps: int, seed: int) -> np.ndarray:
    """(n_steps, d) the states of ``n_steps`` uniformly random actions from a reset with ``seed``, as
    RKHSSAC's first ``learning_starts`` steps visit (restarting when an episode ends)."""
    env = gym.make(env_id)
    env.action_space.seed(seed)
    obs, _ = env.reset(seed=seed)
    states = []
    for _ in range(n_steps):
        states.append(np.asarray(obs, dtype=np.float64))
        obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            obs, _ = env.reset()
    env.close()
    return np.array(states)


def imitate(
    teacher: BaseAlgorithm,
    env_id: str,
    policy_kwargs: dict,
    statistics: str,
    rounds: int,
    data_episodes: int,
    eval_episodes: int,
    seed: int,
) -> list[tuple[int, float, float]]:
    """Fit an RKHSSAC actor to the teacher, then ``rounds`` DAgger rounds.

    :param teacher: the trained model to imitate
    :param env_id: its Gymnasium id
    :param policy_kwargs: the student's ``policy_kwargs`` (``max_centres`` is RKHSSAC's own and
        may be given here too)
    :param statistics: ``"random"`` or ``"teacher"`` (see the module docstring)
    :param rounds: DAgger rounds after the first fit
    :param data_episodes: episodes of fitted states per round
    :param eval_episodes: deterministic evaluation episodes per round
    :param seed: the student's seed (its random-action states)
    :return: per round, (fitted states, RMS error of tanh μ against the teacher's actions on them, return)
    """
    kwargs = dict(policy_kwargs)
    student = RKHSSAC(
        "RKHSSACPolicy", env_id, max_centres=kwargs.pop("max_centres", 500), policy_kwargs=kwargs, seed=seed
    )
    actor = student.policy.actor
    if statistics == "random":
        actor.initialize(random_action_states(env_id, student.learning_starts, seed))
    states, _ = visited_states(teacher, env_id, data_episodes, DATA_SEED)
    rows = []
    for r in range(rounds + 1):
        if r > 0:  # DAgger: the states the imitation visits, labelled by the teacher
            visited, _ = visited_states(student, env_id, data_episodes, DATA_SEED + r * data_episodes)
            states = np.vstack([states, visited])
        targets = pre_squash_targets(teacher, states)
        actor.fit(states, targets, take_statistics=statistics == "teacher")
        error = float(np.sqrt(np.mean((actor.deterministic_action(states) - np.tanh(targets)) ** 2)))
        _, returns = visited_states(student, env_id, eval_episodes, 10_000)
        rows.append((states.shape[0], error, float(np.mean(returns))))
    return rows


def entropy_coefficient(model: BaseAlgorithm) -> float:
    """α of a trained SAC-like model (learnt or fixed)."""
    log_ent_coef = getattr(model, "log_ent_coef", None)
    if log_ent_coef is not None:
        return float(th.exp(log_ent_coef.detach()).item())
    return float(model.ent_coef_tensor.item())


def optimise_against(
    teacher: BaseAlgorithm,
    env_id: str,
    policy_kwargs: dict,
    checkpoints: list[int],
    data_episodes: int,
    eval_episodes: int,
    seed: int,
) -> tuple[list[tuple[int, float]], RKHSSAC]:
    """Train a fresh RKHSSAC actor with RKHSSAC's actor step against the teacher's frozen critics.

    :param teacher: a trained SAC-like model (``critic`` twin Q-networks on [-1, 1] actions)
    :param env_id: its Gymnasium id
    :param policy_kwargs: the student's ``policy_kwargs`` (and ``max_centres``)
    :param checkpoints: the numbers of actor steps after which the actor is evaluated
    :param data_episodes: deterministic teacher episodes whose states the minibatches are drawn from
    :param eval_episodes: deterministic evaluation episodes
    :param seed: the student's seed
    :return: per checkpoint, (actor steps, return); and the trained student
    """
    kwargs = dict(policy_kwargs)
    # no refresh: the minibatches come from a fixed set of states, not from a growing replay buffer
    student = RKHSSAC(
        "RKHSSACPolicy",
        env_id,
        max_centres=kwargs.pop("max_centres", 500),
        refresh_interval=0,
        policy_kwargs=kwargs,
        seed=seed,
    )
    rng, alpha = np.random.default_rng(seed), entropy_coefficient(teacher)
    student.actor.initialize(random_action_states(env_id, student.learning_starts, seed))
    states, _ = visited_states(teacher, env_id, data_episodes, DATA_SEED)
    rows = []
    for step in range(1, max(checkpoints) + 1):
        obs = states[rng.integers(states.shape[0], size=student.batch_size)]
        gram, noise, actions, _ = student._sample_actions(obs, rng)  # grows the dictionary as train() does
        _, action_gradient = min_q_action_gradient(teacher.critic, th.as_tensor(obs, dtype=th.float32), actions)
        student._actor_step(obs, noise, actions, action_gradient, alpha, gram)
        student._n_updates += 1
        if step in checkpoints:
            _, returns = visited_states(student, env_id, eval_episodes, 10_000)
            rows.append((step, float(np.mean(returns))))
    return rows, student


def optimise_sac_actor_against(
    teacher: BaseAlgorithm, env_id: str, checkpoints: list[int], data_episodes: int, eval_episodes: int, seed: int
) -> tuple[list[tuple[int, float]], SAC]:
    """The control of :func:`optimise_against`: a fresh SB3 SAC actor (its defaults: an MLP, Adam at
    3e-4) takes SAC's actor step, min E[α log π(a|s) − min_i Q_i(s, a)], on the same minibatches of
    the teacher's visited states against the teacher's frozen critics and α.

    :return: per checkpoint, (actor steps, return); and the trained student
    """
    student = SAC("MlpPolicy", env_id, seed=seed, device="cpu")
    actor, rng, alpha = student.actor, np.random.default_rng(seed), entropy_coefficient(teacher)
    teacher.critic.requires_grad_(False)
    states, _ = visited_states(teacher, env_id, data_episodes, DATA_SEED)
    rows = []
    for step in range(1, max(checkpoints) + 1):
        obs = th.as_tensor(states[rng.integers(states.shape[0], size=student.batch_size)], dtype=th.float32)
        actions, log_prob = actor.action_log_prob(obs)
        min_q = th.min(th.cat(teacher.critic(obs, actions), dim=1), dim=1)[0]
        loss = (alpha * log_prob - min_q).mean()
        actor.optimizer.zero_grad()
        loss.backward()
        actor.optimizer.step()
        if step in checkpoints:
            _, returns = visited_states(student, env_id, eval_episodes, 10_000)
            rows.append((step, float(np.mean(returns))))
    return rows, student


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("teacher", type=Path, help="the saved model (.zip) to imitate")
    parser.add_argument("--env", required=True, help="the Gymnasium id the teacher was trained on")
    algos = algorithm_classes()
    parser.add_argument("--teacher-algo", required=True, choices=sorted(algos), help="the teacher's algorithm")
    parser.add_argument("--bandwidth-scales", type=float, nargs="+", default=[1.0])
    parser.add_argument("--max-centres", type=int, nargs="+", default=[500])
    parser.add_argument("--clip-observations", type=float, nargs="+", default=[5.0])
    parser.add_argument("--statistics", nargs="+", choices=STATISTICS, default=list(STATISTICS))
    parser.add_argument("--rounds", type=int, default=2, help="DAgger rounds after the first fit")
    parser.add_argument("--data-episodes", type=int, default=5, help="episodes of fitted states per round")
    parser.add_argument("--eval-episodes", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--optimise", type=int, nargs="+", default=None, metavar="N", help="train against the teacher's critics instead"
    )
    parser.add_argument("--student", choices=("rkhs_sac", "sac"), default="rkhs_sac", help="with --optimise")
    args = parser.parse_args()
    if args.rounds < 0 or args.data_episodes < 1 or args.eval_episodes < 1:
        parser.error("--rounds must be >= 0 and --data-episodes, --eval-episodes >= 1")
    teacher = algos[args.teacher_algo].load(args.teacher, device="cpu")
    if not isinstance(teacher.action_space, gym.spaces.Box):
        parser.error(f"the teacher must act on a Box action space, got {teacher.action_space}")
    _, teacher_returns = visited_states(teacher, args.env, args.eval_episodes, 10_000)
    print(f"teacher {args.teacher}: return {np.mean(teacher_returns):.1f} on {args.eval_episodes} episodes")
    if args.optimise is not None:
        if min(args.optimise) < 1:
            parser.error("--optimise takes numbers of actor steps >= 1")
        print(f"actor steps against the teacher's critics, alpha {entropy_coefficient(teacher):.4g}")
        if args.student == "sac":
            print("SB3 SAC's actor | actor steps | return")
            rows, _ = optimise_sac_actor_against(
                teacher, args.env, sorted(args.optimise), args.data_episodes, args.eval_episodes, args.seed
            )
            for steps, value in rows:
                print(f"MlpPolicy | {steps} | {value:.1f}", flush=True)
            return
        print("bandwidth_scale | max_centres | clip | actor steps | return")
        for scale, centres, clip in itertools.product(args.bandwidth_scales, args.max_centres, args.clip_observations):
            kwargs = {"bandwidth_scale": scale, "max_centres": centres, "clip_observations": clip}
            rows, _ = optimise_against(
                teacher, args.env, kwargs, sorted(args.optimise), args.data_episodes, args.eval_episodes, args.seed
            )
            for steps, value in rows:
                print(f"{scale:g} | {centres} | {clip:g} | {steps} | {value:.1f}", flush=True)
        return
    print("statistics | bandwidth_scale | max_centres | clip | round | states | action RMSE | return")
    grid = itertools.product(args.statistics, args.bandwidth_scales, args.max_centres, args.clip_observations)
    for statistics, scale, centres, clip in grid:
        kwargs = {"bandwidth_scale": scale, "max_centres": centres, "clip_observations": clip}
        rows = imitate(
            teacher, args.env, kwargs, statistics, args.rounds, args.data_episodes, args.eval_episodes, args.seed
        )
        for r, (n, error, value) in enumerate(rows):
            print(
                f"{statistics} | {scale:g} | {centres} | {clip:g} | {r} | {n} | {error:.3f} | {value:.1f}", flush=True
            )


if __name__ == "__main__":
    main()
