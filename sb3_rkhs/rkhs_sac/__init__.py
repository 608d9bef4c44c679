from sb3_rkhs.rkhs_sac.policies import KernelActor, RKHSSACPolicy
from sb3_rkhs.rkhs_sac.rkhs_sac import RKHSSAC

__all__ = ["RKHSSAC", "KernelActor", "RKHSSACPolicy"]
