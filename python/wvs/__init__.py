"""wvs: weighted visual servoing from Python.

The control laws of Garcia-Aracil, Perez, Sabater, Malis et al., "Preserving the continuity of
visual servoing despite changing image features" (IROS 2004), as the C++ library wvs implements
them, with numpy arrays:

- weights: ``bell`` (gamma and its derivative, Section III-A), ``point_weights`` (gamma_uv and its
  gradient), ``redistribute_weights`` (Eq. 10), ``BellShape``;
- laws: ``ImageBasedLaw`` (Section III) and ``InvariantLaw`` (Section IV), built from a
  ``Reference`` and options (``ImageBasedLawOptions`` / ``LawOptions``, or keyword arguments);
  ``law.compute(pixels, depths)`` returns a ``LawOutput`` (twist, weights, errors, diagnostics);
- ``tune`` / ``exact_pair`` / ``check``: the weight shape (n, m) from Eq. (2);
- ``simulate`` (``wvs simulate``), ``verify`` and ``sweep`` (``wvs verify [--sweep]``) on a
  scenario file, a dict of its keys or a ``Scenario``; ``step`` (``wvs step``) on a request dict;
- depth estimation: ``ModelBasedDepthEstimator``, ``ModelFreeDepthEstimator``, ``DepthFallback``.

Conventions: points cross as (n, 2) float arrays, row i = (u_i, v_i) in pixels (the C++ API's
2 x n matrices, transposed; a C-contiguous float64 array is read in place). A point not measured
is a NaN row, or False in a ``measured`` mask. Twists are (vx, vy, vz, wx, wy, wz) in the camera
frame, m/s and rad/s. The gain is ``lambda_`` (``lambda`` is a Python keyword); messages and
``InvalidInput.field`` use the C++ name ``lambda``.

Errors: ``wvs.Error`` (a RuntimeError) is the base; ``wvs.InvalidInput`` (also a ValueError) names
the bad field in ``.field``; ``wvs.InsufficientFeatures`` (``.needed``, ``.got``),
``wvs.DegenerateConfiguration`` and ``wvs.InfeasibleTuning`` as in C++. Long runs (simulate,
verify, sweep, tune) release the GIL. See docs/python.md.
"""

import json as _json

from ._wvs import *  # noqa: F401,F403 (the bindings, documented one by one)
from ._wvs import _step_json

__all__ = [name for name in dir() if not name.startswith("_")]


def step(request):
    """``wvs step``: one iteration of a law from a request dict (README, "wvs step"); returns the
    response dict (velocity, weights, error, task_error, diagnostics). Raises wvs.InvalidInput
    naming the field, as the CLI reports it."""
    try:
        text = _json.dumps(request, allow_nan=False)
    except (TypeError, ValueError) as error:
        invalid = InvalidInput(f"request: expected a dict of JSON values, got {error}")  # noqa: F405
        invalid.field = "request"
        raise invalid from None
    return _json.loads(_step_json(text))


__all__.append("step")

_LAWS = {"ibvs": ("ImageBasedLaw", False), "weighted-ibvs": ("ImageBasedLaw", True),
         "invariant": ("InvariantLaw", False), "weighted-invariant": ("InvariantLaw", True)}


def law(name, reference, options=None, **keywords):
    """One of the four laws of the paper by the name the scenarios and reports use (see
    law_names()): ImageBasedLaw or InvariantLaw with weighting off or on, other options as in
    their constructors. Raises wvs.InvalidInput naming 'law' for an unknown name, and
    'weighting' if the options contradict the name."""
    if name not in _LAWS:
        invalid = InvalidInput(f"law: expected one of {', '.join(_LAWS)}, got '{name}'")  # noqa: F405
        invalid.field = "law"
        raise invalid
    kind, weighting = _LAWS[name]
    if options is not None and options.weighting != weighting:
        invalid = InvalidInput(f"weighting: expected {weighting} for '{name}', got {options.weighting}")  # noqa: F405
        invalid.field = "weighting"
        raise invalid
    return globals()[kind](reference, options, **dict(keywords, weighting=weighting))


__all__.append("law")
