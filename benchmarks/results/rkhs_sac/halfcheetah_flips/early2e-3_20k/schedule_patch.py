"""Scratch: RKHSSAC's critic step as a step schedule in env steps, from SCHED="hi,lo,switch"."""

import os

_spec = os.environ.get("SCHED")
if _spec:
    hi, lo, switch = (float(x) for x in _spec.split(","))
    import sb3_rkhs.experiments.configs as _configs

    _orig = _configs.build_model

    class _StepSchedule:
        def __init__(self, model):
            self.model = model

        def __call__(self, progress_remaining):
            return hi if self.model.num_timesteps < switch else lo

    def build_model(config, seed):
        built = _orig(config, seed)
        built.model.lr_schedule = _StepSchedule(built.model)
        print(f"[sched] critic step {hi} until {int(switch)} steps, then {lo}", flush=True)
        return built

    _configs.build_model = build_model
