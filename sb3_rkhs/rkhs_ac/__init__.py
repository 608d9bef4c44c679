from sb3_rkhs.rkhs_ac.policies import RKHSPolicy
from sb3_rkhs.rkhs_ac.rkhs_ac import RKHSActorCritic

__all__ = ["RKHSActorCritic", "RKHSPolicy"]
