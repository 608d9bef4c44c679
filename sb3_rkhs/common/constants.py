"""Numerical constants shared by several modules of the actor-critic loop."""

#: env seeds drawn from an algorithm's generator lie in [0, SEED_BOUND) (NumPy's legacy seed range)
SEED_BOUND = 2**31 - 1

#: a standard deviation at or below this counts as zero: targets or advantages that are constant
#: on a batch are not rescaled by it (they carry no signal to normalise)
SCALE_EPS = 1e-12
