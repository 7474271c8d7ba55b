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
    except (TypeError, ValueError, RecursionError) as error:  # RecursionError: a dict nested too deep for json
        invalid = InvalidInput(f"request: expected a dict of JSON values, got {error}")  # noqa: F405
        invalid.field = "request"
        raise invalid from None
    return _json.loads(_step_json(text))


__all__.append("step")

# The law names of the CLI and the scenarios (README, "Graceful degradation"): name -> (class,
# weighting, graceful degradation, inverse). The paper's four stop below three weighted points (and,
# invariant, with a singular S); "-graceful" keeps servoing what the features still fix (LawOptions
# defaults); "-continuous" also takes Mansard's continuous inverse.
def _law_kinds():
    kinds = {}
    for base, kind in (("ibvs", "ImageBasedLaw"), ("invariant", "InvariantLaw")):
        for weighted in (False, True):
            name = ("weighted-" if weighted else "") + base
            kinds[name] = (kind, weighted, False, "pseudo")
            kinds[name + "-graceful"] = (kind, weighted, True, "pseudo")
        kinds["weighted-" + base + "-continuous"] = (kind, True, True, "continuous")
    # The arena's comparators (docs/arena.md): wvs.ArenaLaw, graceful degradation on.
    for name, weighted in (("qp-visibility", False), ("weighted-qp-visibility", True), ("mpc-visibility", False),
                           ("weighted-mpc-visibility", True)):
        kinds[name] = ("ArenaLaw", weighted, True, "pseudo")
    return kinds


_LAWS = _law_kinds()


def _invalid(field, message):
    invalid = InvalidInput(f"{field}: {message}")  # noqa: F405
    invalid.field = field
    return invalid


def law(name, reference, options=None, **keywords):
    """The law of that name as the CLI and the scenarios name it (see law_names()): ibvs,
    weighted-ibvs, invariant, weighted-invariant (the paper's laws: minimum_weighted_points 3,
    invariant_fallback none), their "-graceful" variants (minimum_weighted_points 1, invariant law
    blending towards the weighted image-based law) and weighted-ibvs-continuous,
    weighted-invariant-continuous (graceful, inverse continuous). The name sets weighting,
    minimum_weighted_points, invariant_fallback and inverse; other options as in the constructors
    of ImageBasedLaw and InvariantLaw. Raises wvs.InvalidInput naming 'law' for an unknown name,
    and the field (e.g. 'weighting', 'minimum_weighted_points') if the options or keywords
    contradict the name."""
    if name not in _LAWS:
        raise _invalid("law", f"expected one of {', '.join(_LAWS)}, got '{name}'")
    kind, weighting, graceful, inverse = _LAWS[name]
    if kind == "ArenaLaw":  # its keywords: those of wvs.ArenaLaw (lambda_ required)
        if options is not None:
            raise _invalid("options", f"none for '{name}' (keywords of wvs.ArenaLaw)")
        return ArenaLaw(name, reference, **keywords)  # noqa: F405
    named = {"weighting": weighting,
             "minimum_weighted_points": 1 if graceful else 3,
             "invariant_fallback": InvariantFallback.blend_to_image_based if graceful  # noqa: F405
             else InvariantFallback.none,  # noqa: F405
             "inverse": getattr(TaskInverse, inverse)}  # noqa: F405

    def contradicts(built):
        for field, value in named.items():
            if getattr(built, field) != value:
                return _invalid(field, f"expected {value} for '{name}', got {getattr(built, field)}")
        return None

    if options is not None and (error := contradicts(options)) is not None:
        raise error
    built = globals()[kind](reference, options, **dict(named, **keywords))
    if (error := contradicts(built.options)) is not None:
        raise error
    return built


__all__.append("law")
