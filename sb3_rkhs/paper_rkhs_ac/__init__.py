from sb3_rkhs.paper_rkhs_ac.paper_rkhs_ac import PAPER_POLICY_DEFAULTS, PaperRKHSActorCritic
from sb3_rkhs.paper_rkhs_ac.policies import RKHSPolicy

__all__ = ["PAPER_POLICY_DEFAULTS", "PaperRKHSActorCritic", "RKHSPolicy"]
