"""The pluggable evaluator: N designs (a spec plus sampled field values) in, arrays of checks and derived figures out.

Study layer, the inner kernel of `sea study` and `sea sweep`. The reference implementation loops
:func:`sea_design.calc.checks.evaluate` over variant specs (and is the oracle the tests use); where
``sea_design.calc.batch`` exists, its vectorised calculators are used instead, after a spot check
against the loop on the first designs.
"""

from __future__ import annotations

import functools
import sys
from dataclasses import dataclass, field

import numpy as np

from sea_design.calc.checks import evaluate
from sea_design.calc.results import build_verdict
from sea_design.spec.errors import SpecError
from sea_design.spec.model import Spec
from sea_design.spec.tolerances import spec_variant, validate_rows

#: Pseudo-check of a sample whose spec is invalid (a sampled value out of range or a cross-field rule broken).
VALID_ID = "spec.valid"


@dataclass
class BatchResult:
    """Checks and derived figures of N designs; a row per design, a column per id."""

    check_ids: list[str]
    kinds: list[str]
    value: np.ndarray  # (N, C) SI
    bound: np.ndarray  # (N, C) SI
    ok: np.ndarray  # (N, C) bool
    derived_ids: list[str]
    derived: np.ndarray  # (N, D) SI
    valid: np.ndarray  # (N,) bool: the variant spec validated
    errors: dict[int, str] = field(default_factory=dict)  # row -> why the spec is invalid

    @property
    def n(self) -> int:
        return len(self.valid)


def nominal_layout(spec: Spec, ev=None) -> tuple[list[str], list[str], list[str]]:
    """(check ids, their kinds, derived ids) of the nominal spec (or its Evaluation ``ev``, if already made):
    the columns of every batch."""
    ev = ev or evaluate(spec)
    return [c.id for c in ev.checks], [c.kind for c in ev.checks], list(ev.derived)


def with_allowances(res: BatchResult, allowed) -> BatchResult:
    """The batch with each (check id, allowance) check's bound moved and its verdict taken again
    (:func:`sea_design.calc.results.build_verdict`): what a tolerance study counts."""
    for cid, allowance in allowed:
        if cid in res.check_ids:
            j = res.check_ids.index(cid)
            res.bound[:, j], ok = build_verdict(res.value[:, j], res.bound[:, j], res.kinds[j], allowance)
            res.ok[:, j] = res.valid & ok
    return res


def evaluate_loop(spec: Spec, samples: dict[str, np.ndarray], layout=None) -> BatchResult:
    """Reference evaluator: one :func:`evaluate` per design (about 15 to 30 ms each)."""
    check_ids, kinds, derived_ids = layout or nominal_layout(spec)
    n = _length(samples)
    c_index = {c: j for j, c in enumerate(check_ids)}
    d_index = {d: j for j, d in enumerate(derived_ids)}
    value = np.full((n, len(check_ids)), np.nan)
    bound = np.full((n, len(check_ids)), np.nan)
    ok = np.zeros((n, len(check_ids)), dtype=bool)
    derived = np.full((n, len(derived_ids)), np.nan)
    valid = np.zeros(n, dtype=bool)
    errors: dict[int, str] = {}
    for i in range(n):
        try:
            variant = spec_variant(spec, {p: _scalar(a[i]) for p, a in samples.items()})
        except SpecError as err:
            errors[i] = str(err)
            continue
        ev = evaluate(variant)
        valid[i] = True
        for c in ev.checks:
            j = c_index.get(c.id)
            if j is not None:
                value[i, j], bound[i, j], ok[i, j] = c.value, c.bound, c.ok
        for k, d in ev.derived.items():
            j = d_index.get(k)
            if j is not None:
                derived[i, j] = d.value
    return BatchResult(check_ids, kinds, value, bound, ok, derived_ids, derived, valid, errors)


def _scalar(x):
    x = x.item() if hasattr(x, "item") else x
    return x


def _length(samples: dict[str, np.ndarray]) -> int:
    lengths = {len(a) for a in samples.values()}
    if len(lengths) != 1:
        raise ValueError(f"samples must all have one length, got {sorted(lengths)}")
    return lengths.pop()


# ----------------------------------------------------------------------------- the plug-in point

#: Batched-calculator verdict per process: None (not yet tried), False (absent / disagrees), or the function.
_BATCH: dict[str, object] = {}


def batched_calculators():
    """A function ``(spec, samples) -> result`` running ``sea_design.calc.batch`` if it is importable, else None.

    PLUG-IN POINT for the vectorised calculators (issue 13, helper "design"). Their API, as written:
    ``batch.arrays_from_spec(spec, n) -> {field: array}`` (every field the calculators read) and
    ``batch.evaluate_batch(arrays) -> BatchResult(checks={id: BatchCheck(value, bound, ok, kind)},
    derived={id: array})``. The sampled fields overwrite the spec's arrays (a field the calculators do
    not read cannot move a check); validity comes from :func:`validate_rows` (the spec's own rules).
    Any other shape can be returned as a mapping ``{"checks": {id: {"value", "bound", "ok"}},
    "derived": {id: array}, "valid": array}``. The result is trusted only after it agrees with the loop
    on the first designs of the process (:func:`evaluate_batch`).
    """
    try:
        from sea_design.calc import batch
    except ImportError:
        return None
    if hasattr(batch, "arrays_from_spec") and hasattr(batch, "evaluate_batch"):
        return functools.partial(_design_batch, batch)
    return None


def _design_batch(batch, spec: Spec, samples: dict[str, np.ndarray]) -> dict:
    n = _length(samples)
    arrays = batch.arrays_from_spec(spec, n)
    for path, values in samples.items():
        if path in arrays:
            arrays[path] = np.asarray(values, dtype=float).copy()
    valid, errors = validate_rows(spec, samples)
    res = batch.evaluate_batch(arrays)
    checks = {k: {"value": c.value, "bound": c.bound, "ok": c.ok} for k, c in res.checks.items()}
    return {"checks": checks, "derived": res.derived, "valid": valid, "errors": errors}


def _get(obj, key):
    return obj[key] if isinstance(obj, dict) else getattr(obj, key)


def _adapt(result, check_ids, kinds, derived_ids, n: int) -> BatchResult:
    """Whatever shape the batched calculators return, as a BatchResult over our columns (a missing
    derived figure is NaN; a missing check is an error, so the loop takes over)."""
    checks, der = _get(result, "checks"), _get(result, "derived")

    def col(x, dtype=float):
        return np.broadcast_to(np.asarray(x, dtype=dtype), (n,))
    value = np.column_stack([col(_get(checks[c], "value")) for c in check_ids])
    bound = np.column_stack([col(_get(checks[c], "bound")) for c in check_ids])
    ok = np.column_stack([col(_get(checks[c], "ok"), bool) for c in check_ids])
    derived = np.column_stack([col(der[d]) if d in der else np.full(n, np.nan) for d in derived_ids])
    valid = np.asarray(result.get("valid", np.ones(n, dtype=bool)) if isinstance(result, dict) else
                       getattr(result, "valid", np.ones(n, dtype=bool)), dtype=bool)
    ok = ok & valid[:, None]
    errors = result.get("errors", {}) if isinstance(result, dict) else {}
    return BatchResult(list(check_ids), list(kinds), value, bound, ok, list(derived_ids), derived, valid,
                       dict(errors))


def _agrees(a: BatchResult, b: BatchResult, rtol: float = 1e-4) -> bool:
    """Same validity and verdicts, check values within rtol, derived figures where the batch gives them.

    rtol: the batched calculators find the spring and trochoid extrema analytically or by zooming,
    evaluate on a 2,001-point grid; they differ by up to about 5e-6 (measured on the reference).
    """
    both = a.valid & b.valid
    if not np.array_equal(a.valid, b.valid) or not np.array_equal(a.ok[both], b.ok[both]):
        return False
    given = ~np.all(np.isnan(a.derived), axis=0)
    return bool(np.allclose(a.value[both], b.value[both], rtol=rtol, atol=1e-12, equal_nan=True)
                and np.allclose(a.derived[both][:, given], b.derived[both][:, given], rtol=rtol, atol=1e-12,
                                equal_nan=True))


def evaluate_batch(spec: Spec, samples: dict[str, np.ndarray], layout=None, engine: str = "auto") -> BatchResult:
    """Checks and derived figures of N variant designs: batched calculators if present (``engine='auto'``), else the loop.

    ``engine='loop'`` forces the reference loop. The batched path must agree with the loop on the
    first (up to 4) designs of the first call in this process, or it is dropped with a warning.
    """
    layout = layout or nominal_layout(spec)
    fn = batched_calculators() if engine == "auto" else None
    if fn is None:
        return evaluate_loop(spec, samples, layout)
    n = _length(samples)
    try:
        result = _adapt(fn(spec, samples), *layout, n)
    except Exception as err:  # the plug-in is young: any failure falls back to the oracle
        _warn_once(f"calc.batch failed ({type(err).__name__}: {err}); using the evaluate loop")
        return evaluate_loop(spec, samples, layout)
    if "verified" not in _BATCH:
        k = min(n, 4)
        head = {p: a[:k] for p, a in samples.items()}
        ref = evaluate_loop(spec, head, layout)
        sub = BatchResult(result.check_ids, result.kinds, result.value[:k], result.bound[:k], result.ok[:k],
                          result.derived_ids, result.derived[:k], result.valid[:k])
        _BATCH["verified"] = _agrees(sub, ref)
        if not _BATCH["verified"]:
            _warn_once("calc.batch disagrees with evaluate on sampled designs; using the evaluate loop")
    if not _BATCH["verified"]:
        return evaluate_loop(spec, samples, layout)
    return result


def engine_name(engine: str = "auto") -> str:
    """Which evaluator runs: 'calc.batch' or 'evaluate loop'."""
    ok = engine == "auto" and batched_calculators() is not None and _BATCH.get("verified", True)
    return "calc.batch" if ok else "evaluate loop"


def _warn_once(message: str) -> None:
    if _BATCH.get("warned") != message:
        print(f"warning: {message}", file=sys.stderr)
        _BATCH["warned"] = message

