"""Whether a trained HalfCheetah-v5 policy runs upright or on its back (the flipped local optimum).

HalfCheetah's returns at 100k steps fall into two groups: runs near 1000–1500 and runs above 2500.
A common cause of the low group is a cheetah that has flipped onto its back and learnt to run on
it, more slowly. The torso's pitch is the observation's dimension 1 (the angle of the root's hinge,
in radians, unwrapped: 0 upright, ±π on its back) and the forward velocity is dimension 8. For each
saved model, over the deterministic episodes of the sweep's evaluation (episode i reset with seed
``first_seed + i``), this prints the return, the mean pitch, the share of states with the torso
upside down (cos(pitch) < 0), the mean forward velocity and the verdict.

    python benchmarks/log_run.py --env HalfCheetah-v5 --algo sac --set defaults --seed 0 --timesteps 100000 --out sac0
    python benchmarks/halfcheetah_posture.py --algo sac sac0/model.zip
"""

import argparse
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from rkhs_sac_coverage import parse_episode_arguments, visited_states

from sb3_rkhs.experiments.configs import algorithm_classes

ENV_ID = "HalfCheetah-v5"
#: the observation's dimensions of the torso's pitch and of the forward velocity
PITCH, VELOCITY = 1, 8
#: a run is called flipped when more than this share of its states has the torso upside down
FLIPPED_SHARE = 0.5


@dataclass
class Posture:
    """How a HalfCheetah runs, from the states it visits.

    :param mean_pitch: the mean torso pitch (radians, unwrapped)
    :param upside_down: the share of states with cos(pitch) < 0
    :param mean_velocity: the mean forward velocity (m/s)
    """

    mean_pitch: float
    upside_down: float
    mean_velocity: float

    @property
    def flipped(self) -> bool:
        """Whether most states have the torso upside down."""
        return self.upside_down > FLIPPED_SHARE


def posture(states: np.ndarray) -> Posture:
    """The posture of (N, 17) HalfCheetah-v5 observations."""
    states = np.asarray(states, dtype=np.float64)
    if states.ndim != 2 or states.shape[1] != 17 or states.shape[0] == 0:
        raise ValueError(f"posture() takes (N, 17) HalfCheetah-v5 observations with N >= 1, got shape {states.shape}")
    pitch = states[:, PITCH]
    return Posture(float(pitch.mean()), float(np.mean(np.cos(pitch) < 0.0)), float(states[:, VELOCITY].mean()))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("models", type=Path, nargs="+", help="saved models (.zip) trained on HalfCheetah-v5")
    algos = algorithm_classes()
    parser.add_argument("--algo", required=True, choices=sorted(algos), help="the algorithm the models were saved by")
    args = parse_episode_arguments(parser)
    for path in args.models:
        model = algos[args.algo].load(path, device="cpu")
        states, returns = visited_states(model, ENV_ID, args.episodes, args.first_seed)
        found = posture(states)
        print(
            f"{path}: {args.episodes} deterministic episodes, return {np.mean(returns):.1f}; "
            f"mean pitch {found.mean_pitch:.2f} rad, upside down on {found.upside_down:.0%} of states, "
            f"mean forward velocity {found.mean_velocity:.2f} m/s: {'flipped' if found.flipped else 'upright'}"
        )


if __name__ == "__main__":
    main()
