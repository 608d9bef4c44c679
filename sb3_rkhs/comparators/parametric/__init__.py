from sb3_rkhs.comparators.parametric.parametric import (
    NaturalActorCritic,
    ParametricActorCritic,
    ParametricCentresActorCritic,
    ParametricDirection,
)
from sb3_rkhs.comparators.parametric.policies import ParametricPolicy

__all__ = [
    "NaturalActorCritic",
    "ParametricActorCritic",
    "ParametricCentresActorCritic",
    "ParametricDirection",
    "ParametricPolicy",
]
