"""Learning curves with honest step counts, shared by the benchmark scripts.

The code lives in :mod:`sb3_rkhs.experiments.curves` (the sweep runner uses it too); this module
keeps the benchmark scripts' ``from curves import ...`` working.
"""

from sb3_rkhs.experiments.curves import Curve, CurveCallback, evaluate, iteration_of

__all__ = ["Curve", "CurveCallback", "evaluate", "iteration_of"]
