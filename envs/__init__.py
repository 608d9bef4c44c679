"""The paper's four benchmark tasks as Gymnasium environments, registered under the ``rkhs`` namespace.

Importing this package (or :mod:`sb3_rkhs`) registers ``rkhs/Toy-v0``, ``rkhs/MountainCar-v0``,
``rkhs/PendulumSwingup-v0`` and ``rkhs/Quadcopter-v0``; Gymnasium 1.x has no plugin loading, so
registration happens at import time. ``max_episode_steps`` is the paper's horizon for each task.
"""

from gymnasium.envs.registration import register, registry

#: id -> (entry point, horizon)
ENV_SPECS = {
    "rkhs/Toy-v0": ("sb3_rkhs.envs.toy:ToyEnv", 20),
    "rkhs/MountainCar-v0": ("sb3_rkhs.envs.mountain_car:MountainCarEnv", 100),
    "rkhs/PendulumSwingup-v0": ("sb3_rkhs.envs.pendulum:PendulumSwingupEnv", 400),
    "rkhs/Quadcopter-v0": ("sb3_rkhs.envs.quadcopter:QuadcopterEnv", 50),
}

#: Optimal expected returns from s0 (undiscounted, and discounted with γ = 0.99), by finite-horizon
#: value iteration on a fine grid: ``python benchmarks/optimum_dp.py --env all`` recomputes them.
#: The quadcopter has no known optimum.
REFERENCE_OPTIMA = {
    "rkhs/Toy-v0": {"undiscounted": 16.90, "discounted": 15.19},
    "rkhs/MountainCar-v0": {"undiscounted": 20.71, "discounted": 9.08},
    "rkhs/PendulumSwingup-v0": {"undiscounted": 368.8, "discounted": 71.7},
}


#: Optima of coarser value-iteration grids, the reference the Toy target (95% of 16.96) was set
#: against; kept beside the fine-grid figures above.
COARSE_OPTIMA = {
    "rkhs/Toy-v0": {"undiscounted": 16.96, "discounted": 15.25},
    "rkhs/MountainCar-v0": {"discounted": 9.4},
    "rkhs/PendulumSwingup-v0": {"undiscounted": 370.0, "discounted": 72.0},
}


def register_envs() -> None:
    """Register every ``rkhs/*`` id with Gymnasium (idempotent)."""
    for env_id, (entry_point, horizon) in ENV_SPECS.items():
        if env_id not in registry:
            register(id=env_id, entry_point=entry_point, max_episode_steps=horizon)


register_envs()

__all__ = ["COARSE_OPTIMA", "ENV_SPECS", "REFERENCE_OPTIMA", "register_envs"]
