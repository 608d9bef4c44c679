"""The hyperparameters of the kernel learners, declared once: name, default, documentation, and the
setting of another option under which an argument is used.

Each learner lists the hyperparameters it uses (:attr:`BaseKernelActorCritic.hyperparameters
<sb3_rkhs.common.base.BaseKernelActorCritic.hyperparameters>`); its constructor's signature and the
``:param:`` section of its docstring are made from that list, so a class declares exactly the
arguments it uses, and a parameter is documented in one place. An argument that only one rule
of an option uses (``min_ess_fraction`` only with ``step_size="importance"``) names that option in
:attr:`Hyperparameter.used_with`; setting it while another rule is chosen warns that it changes
nothing (:func:`unused_settings`).
"""

import dataclasses
import inspect
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import torch as th
from stable_baselines3.common.type_aliases import GymEnv, Schedule


@dataclass(frozen=True)
class Hyperparameter:
    """One constructor argument of a learner.

    :param name: the argument's name
    :param default: its default value
    :param doc: what it does (one sentence or a few, no trailing period needed)
    :param annotation: its type, shown in the signature
    :param used_with: ``(option, values)``: the argument is used only while the hyperparameter
        ``option`` takes one of ``values`` (None: always used)
    """

    name: str
    default: Any
    doc: str
    annotation: Any = Any
    used_with: tuple[str, tuple[Any, ...]] | None = None

    def but(self, **changes: Any) -> "Hyperparameter":
        """A copy with some fields changed (another default, a learner-specific doc)."""
        return dataclasses.replace(self, **changes)


# ----------------------------------------------------------------- the arguments every learner has
#: the SB3 arguments after the learner's own, in SB3's order
SB3_TAIL: tuple[inspect.Parameter, ...] = tuple(
    inspect.Parameter(name, inspect.Parameter.POSITIONAL_OR_KEYWORD, default=default, annotation=annotation)
    for name, default, annotation in (
        ("policy_kwargs", None, dict[str, Any] | None),
        ("stats_window_size", 100, int),
        ("tensorboard_log", None, str | None),
        ("seed", None, int | None),
        ("verbose", 0, int),
        ("device", "cpu", th.device | str),
        ("_init_setup_model", True, bool),
    )
)

SB3_TAIL_DOCS = """:param policy_kwargs: keyword arguments of the policy: what the policy *is* (its kernel, bandwidth,
    centres, initial σ, ...); how it learns is this constructor's
:param stats_window_size: window of episodes for ``rollout/ep_rew_mean``
:param tensorboard_log: TensorBoard log folder
:param seed: random seed
:param verbose: 0 none, 1 training information, 2 debug
:param device: torch device (the numerics are numpy on the CPU; torch is used only by the save format)
:param _init_setup_model: whether to build the policy at construction"""


def learner_signature(policy_annotation: Any, hyperparameters: Sequence[Hyperparameter]) -> inspect.Signature:
    """The constructor signature ``(self, policy, env, <hyperparameters>, <SB3's arguments>)``.

    :param policy_annotation: the type of the ``policy`` argument
    :param hyperparameters: the learner's hyperparameters, in signature order
    """
    kind = inspect.Parameter.POSITIONAL_OR_KEYWORD
    head = [
        inspect.Parameter("self", kind),
        inspect.Parameter("policy", kind, annotation=str | policy_annotation),
        inspect.Parameter("env", kind, annotation=GymEnv | str | None),
    ]
    own = [inspect.Parameter(h.name, kind, default=h.default, annotation=h.annotation) for h in hyperparameters]
    return inspect.Signature([*head, *own, *SB3_TAIL], return_annotation=None)


def parameter_docs(hyperparameters: Sequence[Hyperparameter], width: int = 100) -> str:
    """The ``:param:`` lines of a learner's hyperparameters: each doc, then its condition of use, if
    any, and its default.

    :param hyperparameters: the learner's hyperparameters
    :param width: the line width of the wrapped text
    """
    lines = [
        ":param policy: the policy class or its registered name",
        ":param env: the environment (a Gymnasium env, a VecEnv or a registered id)",
    ]
    for h in hyperparameters:
        doc = h.doc
        if h.used_with is not None:
            option, values = h.used_with
            doc += f" (used with {option} {' or '.join(repr(v) for v in values)})"
        doc += f"; default {h.default!r}"
        lines.append(textwrap.fill(f":param {h.name}: {doc}", width, subsequent_indent="    "))
    return "\n".join(lines) + "\n" + SB3_TAIL_DOCS


def unused_settings(values: dict[str, Any], hyperparameters: Sequence[Hyperparameter]) -> list[str]:
    """Messages for the arguments set to a value other than their default while the option they
    belong to picks a rule that does not use them.

    :param values: the constructor's arguments by name
    :param hyperparameters: the learner's hyperparameters
    """
    messages = []
    for h in hyperparameters:
        if h.used_with is None:
            continue
        option, used = h.used_with
        value, chosen = values[h.name], values[option]
        if _differs(value, h.default) and not any(_same(chosen, u) for u in used):
            messages.append(
                f"{h.name}={value!r} changes nothing: it is used only with {option}="
                f"{' or '.join(repr(u) for u in used)}, and {option}={chosen!r}"
            )
    return messages


def _same(value: Any, other: Any) -> bool:
    return isinstance(value, type(other)) and value == other


def _differs(value: Any, default: Any) -> bool:
    try:
        return bool(value != default)
    except (TypeError, ValueError):  # an array or a schedule: compare by identity
        return value is not default


#: arguments of other SB3 algorithms that have no place here, with what plays their part; a
#: constructor given one of them raises a TypeError that says so
FOREIGN_ARGUMENTS: dict[str, str] = {
    "learning_rate": "the step size is set by the learner's step rule (step_kl, step_size, ...)",
    "batch_size": "a batch is n_steps env steps per env (or n_episodes whole episodes); each update uses all of it",
    "ent_coef": "exploration is σ: sigma_init in policy_kwargs, and the learner's sigma_* options",
    "use_sde": "exploration is σ: sigma_init in policy_kwargs, and the learner's sigma_* options",
    "action_noise": "exploration is σ: sigma_init in policy_kwargs, and the learner's sigma_* options",
    "vf_coef": "the value function is fitted on its own",
    "max_grad_norm": "each step's size is set by its step rule, not by a gradient norm",
    "net_arch": "the policy is a kernel expansion: its options (kernel, bandwidth, ...) go in policy_kwargs",
    "buffer_size": "the algorithm is on-policy: there is no replay buffer",
    "learning_starts": "the algorithm is on-policy: there is no replay buffer",
    "train_freq": "the algorithm is on-policy: one update per batch",
    "gradient_steps": "the algorithm is on-policy: one update per batch",
}

# ----------------------------------------------------------------- the catalogue
#: the step_size values that name a line search
LINE_SEARCH = ("importance", "line_search")

GAMMA = Hyperparameter("gamma", 0.99, "discount factor γ in (0, 1]", float)
N_THREADS = Hyperparameter(
    "n_threads",
    1,
    "BLAS threads used during ``learn`` (None: the library default). The default, 1, is deliberate: the "
    "linear algebra here is small to medium sized, and several BLAS threads competing with other processes on "
    "few cores (parallel runs, a sweep with one process per core) are many times slower than one",
    int | None,
)
N_EPISODES = Hyperparameter(
    "n_episodes", 10, "whole episodes collected per iteration, rounded up to a multiple of the number of envs", int
)
BOOTSTRAP_TRUNCATED = Hyperparameter(
    "bootstrap_truncated", True, "bootstrap returns with V where an episode is truncated, not terminated", bool
)
SIGMA_MIN = Hyperparameter("sigma_min", 0.02, "floor of σ as a fraction of each action half-range", float)
PLOT_INTERVAL = Hyperparameter(
    "plot_interval",
    10,
    "when a TensorBoard output is configured, log the image of the mean function (``policy/mean_function``; "
    "more than two state dimensions are sliced through the start state of the latest batch) and the histogram "
    "of the coefficient norms ‖α_i‖ (``policy/coef_norms``) at iterations 1, 1 + N, 1 + 2N, ...; None or 0 "
    "disables both",
    int | None,
)

# the paper's compatible actor-critic loop (Algorithm 1)
STEP_SIZE = Hyperparameter(
    "step_size",
    "importance",
    '``"importance"`` (per-decision self-normalised importance sampling of the line-search grid on the '
    'current batch, no extra env steps), ``"line_search"`` (each candidate is scored on fresh episodes; '
    "those env steps count in ``num_timesteps``), or a fixed step in the representation's unit (one action "
    "half-range of the largest change of a Gaussian mean over the batch's states): a float, an SB3 schedule or "
    'a ``"lin_X"`` string',
    str | float | Schedule,
)
N_STEP_CANDIDATES = Hyperparameter(
    "n_step_candidates",
    50,
    "size of the line-search grid η_k = 0.01 (1.1^k − 1) + 1e-7",
    int,
    ("step_size", LINE_SEARCH),
)
LINE_SEARCH_EPISODES = Hyperparameter(
    "line_search_episodes", 1, "episodes per candidate of the rollout line search", int, ("step_size", ("line_search",))
)
LINE_SEARCH_DETERMINISTIC = Hyperparameter(
    "line_search_deterministic",
    True,
    "score the rollout line search's candidates with their mean action (True) or by sampling",
    bool,
    ("step_size", ("line_search",)),
)
MIN_ESS_FRACTION = Hyperparameter(
    "min_ess_fraction",
    0.3,
    "the importance line search considers candidates only until the effective sample size of the episode "
    "weights falls below this fraction of the episodes",
    float,
    ("step_size", ("importance",)),
)
SIGMA_MODE = Hyperparameter(
    "sigma_mode",
    "decay",
    'how σ changes after each update: ``"decay"`` (σ ← max(σ_min, σ·decay)), ``"schedule"`` (σ follows '
    '``sigma_schedule``), ``"gradient"`` (a likelihood-ratio step on log σ) or ``"natural"`` (the same step '
    "over log σ's Fisher information, 2)",
    str,
)
SIGMA_SCHEDULE = Hyperparameter(
    "sigma_schedule",
    None,
    'with ``sigma_mode="schedule"``, σ as a fraction of each action half-range after each update: a float, '
    'an SB3 schedule of the remaining progress, or ``"lin_X"``; the first batch is collected with the '
    "policy's initial σ (``sigma_init`` in ``policy_kwargs``), so give it the schedule's starting value",
    float | str | Schedule | None,
)
SIGMA_DECAY = Hyperparameter(
    "sigma_decay", 0.93, "multiplicative σ decay per iteration, in (0, 1]", float, ("sigma_mode", ("decay",))
)
SIGMA_LR = Hyperparameter("sigma_lr", 0.1, "step on log σ", float, ("sigma_mode", ("gradient", "natural")))
BASELINE = Hyperparameter(
    "baseline",
    "kernel",
    '``"kernel"`` (V fitted jointly with the critic on K_V + K_h), ``"constant"`` (the batch mean) or ``"none"``',
    str,
)
CRITIC = Hyperparameter(
    "critic", "ridge", '``"ridge"`` or ``"kmp"`` (kernel matching pursuit) fit of the compatible critic', str
)
CRITIC_RIDGE = Hyperparameter("critic_ridge", 0.1, "ridge of the critic fit, in units of the return variance", float)
CRITIC_MAX_CENTRES = Hyperparameter(
    "critic_max_centres", 200, "budget of points of the KMP critic", int, ("critic", ("kmp",))
)
CRITIC_MAX_POINTS = Hyperparameter(
    "critic_max_points",
    4000,
    "the critic is fitted on at most this many of the batch's steps (drawn without replacement when the batch "
    "has more), so that its Gram matrices stay bounded (M² float64 each); the advantages of all steps come from "
    "that fit",
    int,
)
GRADIENT = Hyperparameter(
    "gradient",
    "vanilla",
    '``"vanilla"`` (paper eq. 12, coefficients Â(z_t)∇ log π(a_t|s_t)) or ``"natural"`` (the compatible '
    "critic's weights, the natural gradient; Kakade 2001)",
    str,
)

#: the paper's loop (Algorithm 1), shared by PaperRKHSActorCritic and the comparators
COMPATIBLE_LOOP: tuple[Hyperparameter, ...] = (
    GAMMA, N_EPISODES, STEP_SIZE, N_STEP_CANDIDATES, LINE_SEARCH_EPISODES, LINE_SEARCH_DETERMINISTIC,
    MIN_ESS_FRACTION, SIGMA_MODE, SIGMA_SCHEDULE, SIGMA_DECAY, SIGMA_MIN, SIGMA_LR, BASELINE, CRITIC,
    CRITIC_RIDGE, CRITIC_MAX_CENTRES, CRITIC_MAX_POINTS, GRADIENT, BOOTSTRAP_TRUNCATED,
)  # fmt: skip

# kernel matching pursuit of an RKHS policy (PaperRKHSActorCritic, RKHS1)
MAX_CENTRES = Hyperparameter("max_centres", 100, "centre budget of the policy's kernel expansion", int)
TOLERANCE = Hyperparameter(
    "tolerance",
    1e-4,
    "relative KMP tolerance δ of the policy sparsification: matching pursuit stops once the best remaining atom "
    "would lower the squared approximation error by less than δ times the target's squared norm on the fitting "
    "points (0 keeps adding atoms up to the budget)",
    float,
)
GRAD_MAX_CENTRES = Hyperparameter(
    "grad_max_centres",
    None,
    "centre budget of the sparsified gradient (None: half of ``max_centres``; the paper found sparsifying the "
    "gradient harder than the policy works best)",
    int | None,
)
GRAD_TOLERANCE = Hyperparameter("grad_tolerance", 1e-3, "relative KMP tolerance of the gradient sparsification", float)
KMP_MAX_POINTS = Hyperparameter(
    "kmp_max_points", 2000, "fitting points of each sparsification are subsampled to at most this many", int
)
KMP_MAX_CANDIDATES = Hyperparameter(
    "kmp_max_candidates", 1000, "candidate centres of each KMP call are subsampled to at most this many", int
)
SPARSIFICATION: tuple[Hyperparameter, ...] = (
    MAX_CENTRES, TOLERANCE, GRAD_MAX_CENTRES, GRAD_TOLERANCE, KMP_MAX_POINTS, KMP_MAX_CANDIDATES,
)  # fmt: skip
