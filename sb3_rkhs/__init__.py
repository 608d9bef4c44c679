"""sb3-rkhs: policies in vector-valued RKHS (Lever & Stafford, AISTATS 2015) for Stable-Baselines3.

Importing the package registers the ``rkhs/*`` environments (see :mod:`sb3_rkhs.envs`).
"""

try:
    from sb3_rkhs import envs  # noqa: F401  (registers rkhs/Toy-v0, rkhs/MountainCar-v0, rkhs/PendulumSwingup-v0, rkhs/Quadcopter-v0)
except ImportError:  # the repository's envs/ folder becomes sb3_rkhs.envs only when installed
    from importlib.util import find_spec

    if find_spec("sb3_rkhs.envs") is not None:
        raise
    raise ImportError(
        f"sb3_rkhs was imported from the repository folder {__path__[0]}, which has no envs subpackage: the "
        "install maps the repository's envs/ into the package. In the repository, install it in editable mode "
        "(pip install -e . or make); with a regular install, run Python from outside the repository."
    ) from None

from stable_baselines3.common.base_class import BaseAlgorithm

from sb3_rkhs.comparators import (
    ExpFamilyPolicy,
    ExpFamilyRKHSActorCritic,
    NaturalActorCritic,
    ParametricActorCritic,
    ParametricCentresActorCritic,
    ParametricPolicy,
)
from sb3_rkhs.paper_rkhs_ac import PaperRKHSActorCritic
from sb3_rkhs.rkhs_ac import RKHSActorCritic, RKHSPolicy
from sb3_rkhs.rkhs_ac.rkhs_ac import PAPER_SETTINGS
from sb3_rkhs.rkhs_sac import RKHSSAC, RKHSSACPolicy

__version__ = "0.1.0"

#: every controller of the package by its rl-zoo key (the zoo entry points register these)
ALGOS: dict[str, type[BaseAlgorithm]] = {
    "rkhs_ac": RKHSActorCritic,
    "rkhs2": PaperRKHSActorCritic,
    "rkhs_sac": RKHSSAC,
    "para": ParametricActorCritic,
    "nat": NaturalActorCritic,
    "parac": ParametricCentresActorCritic,
    "rkhs1": ExpFamilyRKHSActorCritic,
}

__all__ = [
    "ALGOS",
    "PAPER_SETTINGS",
    "RKHSSAC",
    "ExpFamilyPolicy",
    "ExpFamilyRKHSActorCritic",
    "NaturalActorCritic",
    "PaperRKHSActorCritic",
    "ParametricActorCritic",
    "ParametricCentresActorCritic",
    "ParametricPolicy",
    "RKHSActorCritic",
    "RKHSPolicy",
    "RKHSSACPolicy",
    "__version__",
]
