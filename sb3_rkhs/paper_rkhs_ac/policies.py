"""The policy of PaperRKHSActorCritic: the same Gaussian policy with an RKHS mean as RKHSActorCritic's."""

from sb3_rkhs.rkhs_ac.policies import RKHSPolicy

__all__ = ["RKHSPolicy"]
