"""A local patch for one experiment: RKHSSAC's actor takes the bandwidth given in ``BW_FIXED``.

Put this folder first on ``PYTHONPATH``; with ``BW_FIXED`` set (one comma-separated value per state
dimension, ``std`` keeping that dimension's own rule) the bandwidth the actor takes on its first
states, and again at each refresh, is replaced by those values times ``bandwidth_scale``.
"""

import os

_bw = os.environ.get("BW_FIXED")
if _bw:
    import numpy as np
    import torch as th

    from sb3_rkhs.rkhs_sac import policies as _p

    _orig = _p.KernelActor.initialize

    def initialize(self, observations):
        if self.initialized:
            return
        _orig(self, observations)
        vals = np.array([float(x) if x != "std" else np.nan for x in _bw.split(",")])
        bw = self._np("bandwidth").copy()
        bw = np.where(np.isnan(vals), bw, vals * self.bandwidth_scale)
        self.bandwidth.copy_(th.from_numpy(bw))
        if os.environ.get("BW_VERBOSE"):
            print("BW patched", bw, flush=True)

    _p.KernelActor.initialize = initialize
