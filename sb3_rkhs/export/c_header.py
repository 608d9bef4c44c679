"""A C header with a kernel policy's arrays and one function that computes its deterministic action.

The header needs only ``<math.h>`` (link with ``-lm``): no allocation, no other library, so that
it builds for a microcontroller as for a desktop::

    #include "policy.h"
    kp_real action[KP_ACTION_DIM];   /* kp_real: double, or float with precision="float32" */
    kernel_policy_act(observation, action);   /* observation: KP_OBS_DIM values */

``precision="float32"`` stores the arrays and computes in ``float`` (the ``expf`` family), for
processors without double-precision hardware.
"""

import numpy as np

from sb3_rkhs.export.form import PolicyForm


def _array(name: str, values: np.ndarray, ctype: str, fmt: str) -> str:
    flat = np.asarray(values, dtype=np.float64).reshape(-1)
    rows = [", ".join(fmt % v for v in flat[i : i + 6]) for i in range(0, flat.size, 6)]
    body = ",\n    ".join(rows)
    return f"static const {ctype} {name}[{flat.size}] = {{\n    {body}\n}};\n"


def c_header(form: PolicyForm, precision: str = "float64", guard: str = "KERNEL_POLICY_H") -> str:
    """The C header's text for a policy form.

    :param form: the policy's form
    :param precision: ``"float64"`` (``double``) or ``"float32"`` (``float``)
    :param guard: the include guard's macro
    """
    single = precision == "float32"
    ctype, suffix = ("float", "f") if single else ("double", "")
    fmt = "%.8ef" if single else "%.16e"
    fn = {name: name + suffix for name in ("exp", "sqrt", "fabs", "tanh")}
    d, m, k, n = form.obs_dim, form.action_dim, form.n_outputs, form.n_centres
    arrays = [("kp_offset", form.offset)]
    if form.head != "argmax":
        arrays += [("kp_low", form.low), ("kp_high", form.high)]
    lines = [
        f"    {ctype} out[KP_N_OUTPUTS];",
        "    int i = 0, j = 0, r;",
        "    (void)i;",
        "    (void)j;",
        "    for (r = 0; r < KP_N_OUTPUTS; ++r) out[r] = kp_offset[r];",
    ]
    if n:
        arrays += [
            ("kp_inv_bandwidth", 1.0 / form.bandwidth),
            ("kp_scaled_centres", form.centres / form.bandwidth),
            ("kp_weights", form.weights),
        ]
        if form.kernel == "laplacian":
            accumulate, value = f"dist += {fn['fabs']}(diff);", f"{fn['exp']}(-dist)"
        elif form.kernel == "rbf":
            accumulate, value = "dist += diff * diff;", f"{fn['exp']}(({ctype})-0.5 * dist)"
        else:
            accumulate = "dist += diff * diff;"
            value = f"(1 + {fn['sqrt']}(({ctype})3 * dist)) * {fn['exp']}(-{fn['sqrt']}(({ctype})3 * dist))"
        lines += [
            "    for (i = 0; i < KP_N_CENTRES; ++i) {",
            f"        {ctype} dist = 0, kv;",
            "        for (j = 0; j < KP_OBS_DIM; ++j) {",
            f"            {ctype} diff = observation[j] * kp_inv_bandwidth[j] - kp_scaled_centres[i * KP_OBS_DIM + j];",
            f"            {accumulate}",
            "        }",
            f"        kv = {value};",
            "        for (r = 0; r < KP_N_OUTPUTS; ++r) out[r] += kv * kp_weights[i * KP_N_OUTPUTS + r];",
            "    }",
        ]
    if form.has_linear:
        arrays += [
            ("kp_feature_mean", form.feature_mean),
            ("kp_feature_std", form.feature_std),
            ("kp_linear_weights", form.linear_weights),
        ]
        lines += [
            "    for (j = 0; j <= KP_OBS_DIM; ++j) {",
            f"        {ctype} z = 1;",
            "        if (j < KP_OBS_DIM) {",
            "            z = (observation[j] - kp_feature_mean[j]) / kp_feature_std[j];",
            "            z = z < -KP_CLIP ? -KP_CLIP : (z > KP_CLIP ? KP_CLIP : z);",
            "        }",
            "        for (r = 0; r < KP_N_OUTPUTS; ++r) out[r] += z * kp_linear_weights[j * KP_N_OUTPUTS + r];",
            "    }",
        ]
    if form.head == "clip":
        lines += [
            "    for (r = 0; r < KP_ACTION_DIM; ++r)",
            "        action[r] = out[r] < kp_low[r] ? kp_low[r] : (out[r] > kp_high[r] ? kp_high[r] : out[r]);",
        ]
    elif form.head == "tanh":
        lines += [
            "    for (r = 0; r < KP_ACTION_DIM; ++r)",
            f"        action[r] = kp_low[r] + ({ctype})0.5 * ({fn['tanh']}(out[r]) + 1) * (kp_high[r] - kp_low[r]);",
        ]
    else:
        arrays.append(("kp_grid", form.grid))
        lines += [
            f"    {{ {ctype} best = out[0], threshold;",
            "    for (r = 1; r < KP_N_OUTPUTS; ++r) if (out[r] > best) best = out[r];",
            f"    threshold = best - KP_TIE_TOLERANCE * ({fn['fabs']}(best) > 1 ? {fn['fabs']}(best) : 1);",
            "    for (j = 0; out[j] < threshold; ++j) {} }",
            "    for (r = 0; r < KP_ACTION_DIM; ++r) action[r] = kp_grid[j * KP_ACTION_DIM + r];",
        ]
    defines = [
        f"#define KP_OBS_DIM {d}",
        f"#define KP_ACTION_DIM {m}",
        f"#define KP_N_OUTPUTS {k}",
        f"#define KP_N_CENTRES {n}",
        f"#define KP_TIE_TOLERANCE (({ctype}){fmt % form.tie_tolerance})",
        f"#define KP_CLIP (({ctype}){fmt % (form.clip if form.has_linear else 0.0)})",
    ]
    head_doc = {
        "clip": "clipped to the action box",
        "tanh": "tanh, rescaled to the action box",
        "argmax": "the grid action of the largest output",
    }
    return "\n".join(
        [
            f"/* A kernel policy exported by sb3-rkhs: {n} {form.kernel} centres"
            f"{', a linear part' if form.has_linear else ''}, head: {head_doc[form.head]}.",
            " * kernel_policy_act(observation, action) writes the deterministic action (KP_ACTION_DIM values)",
            " * of an observation (KP_OBS_DIM values). Needs <math.h> only (link with -lm). */",
            f"#ifndef {guard}",
            f"#define {guard}",
            "#include <math.h>",
            "",
            f"typedef {ctype} kp_real;",
            *defines,
            "",
            *[_array(name, values, ctype, fmt) for name, values in arrays],
            "static void kernel_policy_act(const kp_real *observation, kp_real *action) {",
            *lines,
            "}",
            "",
            f"#endif /* {guard} */",
            "",
        ]
    )
