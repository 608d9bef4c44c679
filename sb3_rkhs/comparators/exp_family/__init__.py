from sb3_rkhs.comparators.exp_family.exp_family import ExpFamilyRKHSActorCritic
from sb3_rkhs.comparators.exp_family.policies import ExpFamilyPolicy

__all__ = ["ExpFamilyPolicy", "ExpFamilyRKHSActorCritic"]
