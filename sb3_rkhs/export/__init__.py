"""Export a trained kernel policy's deterministic action: ONNX, a numpy-only predictor, a C header.

A kernel policy is a few arrays (centres, weights, a bandwidth, a linear part), so it can run
anywhere. :func:`export_policy` (also ``model.policy.export``) writes one of three forms:

- ``"onnx"``: ``<path>.onnx``, a graph from ``observation`` (batch, d) to ``action`` (batch, m),
  for onnxruntime and any ONNX runtime (needs the ``export`` extra: onnx, onnxruntime);
- ``"numpy"``: ``<path>.npz`` with the arrays, and ``kernel_policy.py`` beside it, a short predictor
  that needs numpy alone (copy both into any project);
- ``"c"``: ``<path>.h``, the arrays and a C function ``kernel_policy_act`` (``<math.h>`` only).

Each computes what ``model.predict(obs, deterministic=True)`` returns (tested on 1000 states of
each task: within 1e-5 in float64, 1e-4 relative in float32).
"""

import pathlib
import shutil
from typing import Any

import numpy as np

from sb3_rkhs.export import kernel_policy
from sb3_rkhs.export.c_header import c_header
from sb3_rkhs.export.form import PolicyForm
from sb3_rkhs.export.onnx_graph import build_onnx

#: the export formats and the file suffix each writes
FORMATS = {"onnx": ".onnx", "numpy": ".npz", "c": ".h"}
#: the arithmetic precisions an export can use
PRECISIONS = ("float32", "float64")

__all__ = [
    "FORMATS",
    "PRECISIONS",
    "ExportablePolicy",
    "PolicyForm",
    "build_onnx",
    "c_header",
    "export_policy",
    "policy_form",
]


def policy_form(policy: Any) -> PolicyForm:
    """The :class:`PolicyForm` of a kernel policy, or of the policy of a model.

    :param policy: a kernel policy (any policy with ``export_form()``), or an algorithm with one
    """
    target = getattr(policy, "policy", policy)
    form_of = getattr(target, "export_form", None)
    if form_of is None:
        raise TypeError(
            f"{type(target).__name__} cannot be exported: only this package's kernel policies can "
            "(export SB3's torch policies with torch.onnx.export)"
        )
    return form_of()


def export_policy(
    policy: Any, path: str | pathlib.Path, format: str = "onnx", precision: str | None = None
) -> list[pathlib.Path]:
    """Write a kernel policy's deterministic action in an export format.

    :param policy: a kernel policy, or an algorithm whose ``policy`` is one
    :param path: the file to write; the format's suffix (``.onnx``, ``.npz``, ``.h``) is added when missing
    :param format: ``"onnx"``, ``"numpy"`` or ``"c"`` (see the module docstring)
    :param precision: ``"float32"`` or ``"float64"``: the type of the ONNX graph's input, output and
        arithmetic (default float32, what runtimes and game engines feed), or of the C header's
        (default float64, ``double``); the numpy form is always float64
    :return: the files written
    """
    if format not in FORMATS:
        raise ValueError(f"unknown export format {format!r}; expected one of {sorted(FORMATS)}")
    if precision is not None and precision not in PRECISIONS:
        raise ValueError(f"precision must be one of {PRECISIONS}, got {precision!r}")
    if format == "numpy" and precision == "float32":
        raise ValueError("the numpy export is float64 only (precision=None or 'float64')")
    form = policy_form(policy)
    path = pathlib.Path(path)
    if path.suffix != FORMATS[format]:
        path = path.with_name(path.name + FORMATS[format])
    path.parent.mkdir(parents=True, exist_ok=True)
    if format == "onnx":
        path.write_bytes(build_onnx(form, precision or "float32").SerializeToString())
        return [path]
    if format == "c":
        guard = "".join(ch if ch.isalnum() else "_" for ch in path.name.upper())
        path.write_text(c_header(form, precision or "float64", guard=guard))
        return [path]
    np.savez(path, **form.arrays())  # type: ignore[arg-type]
    predictor = path.with_name("kernel_policy.py")
    shutil.copyfile(kernel_policy.__file__, predictor)
    return [path, predictor]


class ExportablePolicy:
    """The ``export`` method of the kernel policies; a policy class gives its form by ``export_form``."""

    def export_form(self) -> PolicyForm:
        """The deterministic action as arrays (see :class:`PolicyForm`)."""
        raise NotImplementedError(f"{type(self).__name__} has no export form")

    def export(
        self, path: str | pathlib.Path, format: str = "onnx", precision: str | None = None
    ) -> list[pathlib.Path]:
        """Write the deterministic action as an ONNX graph, a numpy-only predictor or a C header.

        :param path: the file to write (the format's suffix is added when missing)
        :param format: ``"onnx"``, ``"numpy"`` (a ``.npz`` and ``kernel_policy.py`` beside it) or ``"c"``
        :param precision: ``"float32"`` or ``"float64"`` (see :func:`export_policy`)
        :return: the files written
        """
        return export_policy(self, path, format=format, precision=precision)
