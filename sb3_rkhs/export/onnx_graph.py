"""An ONNX graph that computes a kernel policy's deterministic action (needs the ``onnx`` package).

The graph has one input, ``observation`` of shape (batch, d), and one output, ``action`` of shape
(batch, m), with a free batch dimension. It computes the :class:`~sb3_rkhs.export.form.PolicyForm`
as the numpy predictor does: the differences of the bandwidth-scaled states and centres are formed
by broadcasting (batch, n, d), so that the kernel values keep full precision (no ‖x‖² − 2xᵀc + ‖c‖²
cancellation), then the kernel profile, the weights, the linear part and the head.
"""

from typing import Any

import numpy as np

from sb3_rkhs.export.form import PolicyForm

#: the ONNX operator set the graphs use
OPSET = 17
#: ONNX element types by precision
_ELEMENT_TYPES = {"float32": 1, "float64": 11}  # onnx.TensorProto.FLOAT, DOUBLE


def _onnx() -> Any:
    try:
        import onnx
    except ImportError as exc:
        raise ImportError(
            "exporting to ONNX needs the onnx package: pip install 'sb3-rkhs[export]' (onnx and onnxruntime)"
        ) from exc
    return onnx


def build_onnx(form: PolicyForm, precision: str = "float32", producer: str = "sb3-rkhs") -> Any:
    """The ONNX model (an ``onnx.ModelProto``) of a policy form.

    :param form: the policy's form
    :param precision: ``"float32"`` or ``"float64"``: the input's, the output's and the arithmetic's type
    :param producer: the model's producer name
    """
    onnx = _onnx()
    helper, numpy_helper = onnx.helper, onnx.numpy_helper
    dtype = np.dtype(precision)
    initializers: list[Any] = []
    nodes: list[Any] = []

    def const(name: str, value: np.ndarray | float | list[int], kind: Any = dtype) -> str:
        initializers.append(numpy_helper.from_array(np.asarray(value, dtype=kind), name))
        return name

    def node(op: str, inputs: list[str], output: str, **attributes: Any) -> str:
        nodes.append(helper.make_node(op, inputs, [output], **attributes))
        return output

    x = "observation"
    terms: list[str] = []
    if form.n_centres:
        b = form.bandwidth
        scaled = node("Div", [x, const("bandwidth", b)], "scaled_observation")
        expanded = node("Unsqueeze", [scaled, const("axis_1", [1], np.int64)], "scaled_observation_3d")
        diff = node("Sub", [expanded, const("scaled_centres", form.centres / b)], "differences")
        axes = const("axis_2", [2], np.int64)
        if form.kernel == "laplacian":
            distance = node("ReduceSum", [node("Abs", [diff], "abs_differences"), axes], "l1_distances", keepdims=0)
            values = node("Exp", [node("Neg", [distance], "neg_distances")], "kernel_values")
        else:
            squares = node(
                "ReduceSum", [node("Mul", [diff, diff], "squared_differences"), axes], "sq_distances", keepdims=0
            )
            if form.kernel == "rbf":
                values = node("Exp", [node("Mul", [squares, const("minus_half", -0.5)], "exponent")], "kernel_values")
            else:  # matern32: (1 + s) exp(−s), s = √3 r
                s = node("Mul", [node("Sqrt", [squares], "distances"), const("sqrt3", np.sqrt(3.0))], "s")
                values = node(
                    "Mul",
                    [
                        node("Add", [s, const("one", 1.0)], "one_plus_s"),
                        node("Exp", [node("Neg", [s], "neg_s")], "exp_neg_s"),
                    ],
                    "kernel_values",
                )
        terms.append(node("MatMul", [values, const("weights", form.weights)], "kernel_part"))
    if form.has_linear:
        centred = node("Sub", [x, const("feature_mean", form.feature_mean)], "centred_observation")
        standard = node("Div", [centred, const("feature_std", form.feature_std)], "standardised_observation")
        clipped = node(
            "Clip", [standard, const("clip_low", -form.clip), const("clip_high", form.clip)], "clipped_observation"
        )
        weighted = node("MatMul", [clipped, const("linear_weights", form.linear_weights[:-1])], "linear_weighted")
        terms.append(node("Add", [weighted, const("linear_bias", form.linear_weights[-1])], "linear_part"))
    if not terms:  # a constant policy still needs the batch dimension
        terms.append(node("MatMul", [x, const("zeros", np.zeros((form.obs_dim, form.n_outputs)))], "zero_part"))
    out = node("Add", [terms[0], const("offset", form.offset)], "out_0")
    for i, term in enumerate(terms[1:], start=1):
        out = node("Add", [out, term], f"out_{i}")
    if form.head == "clip":
        node("Max", [node("Min", [out, const("high", form.high)], "below_high"), const("low", form.low)], "action")
    elif form.head == "tanh":
        tanh_plus_one = node("Add", [node("Tanh", [out], "tanh"), const("one_", 1.0)], "tanh_plus_one")
        unit = node("Mul", [tanh_plus_one, const("half", 0.5)], "unit")
        node(
            "Add",
            [const("low", form.low), node("Mul", [unit, const("range", form.high - form.low)], "scaled_unit")],
            "action",
        )
    else:  # the first output within the relative tie tolerance of the largest
        best = node("ReduceMax", [out], "best", axes=[1], keepdims=1)
        scale = node("Max", [node("Abs", [best], "abs_best"), const("one__", 1.0)], "tie_scale")
        threshold = node(
            "Sub", [best, node("Mul", [scale, const("tie_tolerance", form.tie_tolerance)], "tie_gap")], "threshold"
        )
        tied = node(
            "Cast", [node("GreaterOrEqual", [out, threshold], "tied_bool")], "tied", to=_ELEMENT_TYPES[precision]
        )
        index = node("ArgMax", [tied], "index", axis=1, keepdims=0, select_last_index=0)
        node("Gather", [const("grid", form.grid), index], "action", axis=0)
    element = _ELEMENT_TYPES[precision]
    graph = helper.make_graph(
        nodes,
        "kernel_policy",
        [helper.make_tensor_value_info(x, element, ["batch", form.obs_dim])],
        [helper.make_tensor_value_info("action", element, ["batch", form.action_dim])],
        initializer=initializers,
    )
    model = helper.make_model(graph, producer_name=producer, opset_imports=[helper.make_opsetid("", OPSET)])
    model.ir_version = min(model.ir_version, 8)  # readable by runtimes of the last few years
    onnx.checker.check_model(model)
    return model
