"""The paper's comparison controllers (§3, §4), each a compatible actor-critic in the shared loop.

| paper | class | zoo key |
|---|---|---|
| Para | :class:`ParametricActorCritic` | ``para`` |
| Nat | :class:`NaturalActorCritic` (``ParametricActorCritic(natural=True)``) | ``nat`` |
| ParaC | :class:`ParametricCentresActorCritic` (``ParametricActorCritic(adapt_centres=True)``) | ``parac`` |
| RKHS1 | :class:`ExpFamilyRKHSActorCritic` | ``rkhs1`` |

Nat and ParaC are thin subclasses that only change one default, so that each has a zoo key and a
TensorBoard run name of its own; the options also combine on ParametricActorCritic.
"""

from sb3_rkhs.comparators.exp_family import ExpFamilyPolicy, ExpFamilyRKHSActorCritic
from sb3_rkhs.comparators.parametric import (
    NaturalActorCritic,
    ParametricActorCritic,
    ParametricCentresActorCritic,
    ParametricPolicy,
)

__all__ = [
    "ExpFamilyPolicy",
    "ExpFamilyRKHSActorCritic",
    "NaturalActorCritic",
    "ParametricActorCritic",
    "ParametricCentresActorCritic",
    "ParametricPolicy",
]
