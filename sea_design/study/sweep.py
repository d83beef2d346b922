"""`sea sweep`: a full-factorial grid over one or more spec inputs, every check and derived figure on it.

Study layer. ``--vary "spring_element.wire_diameter=0.8..1.1 mm:13"`` is parsed with the spec's
unit rules; a grid point whose spec is invalid counts as infeasible (pseudo-check ``spec.valid``).
"""

from __future__ import annotations

import itertools
import json
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sea_design.files import atomic_folder
from sea_design.spec.errors import SpecError, UnitError
from sea_design.spec.model import Spec
from sea_design.spec.tolerances import field_target
from sea_design.spec.units import parse_quantity
from sea_design.study.evaluator import (
    VALID_ID,
    BatchResult,
    evaluate_batch,
    nominal_layout,
)

#: Largest grid accepted (points), to catch a typo before a day-long run.
MAX_POINTS = 200_000


@dataclass(frozen=True)
class Axis:
    """One swept input: its field path, the grid values (SI) and the unit they are in."""

    path: str
    values: tuple[float, ...]
    unit: str
    display: str = ""  # unit the plots use (the field's display unit, e.g. mm)
    factor: float = 1.0  # display value = SI value * factor
    integer: bool = False  # a whole-number field (tooth counts, planets): its values pass as ints

    def text(self, value: float) -> str:
        """A grid value in the display unit: '18' for a whole-number field, '0.9 mm' for a length."""
        if self.integer:
            return str(int(value))
        return f"{value * self.factor:.6g}" + (f" {self.display}" if self.display else "")

    def label(self) -> str:
        return f"{self.path} [{self.display or self.unit}]"


def parse_vary(text: str) -> Axis:
    """'FIELD=START..STOP:N' (a unit on either end or both) -> Axis; SpecError naming the problem.

    >>> a = parse_vary("spring_element.wire_diameter=0.8..1.1 mm:4")
    >>> a.path, [round(v * 1e3, 2) for v in a.values], a.unit
    ('spring_element.wire_diameter', [0.8, 0.9, 1.0, 1.1], 'm')
    """
    m = re.fullmatch(r"\s*([\w.]+)\s*=\s*(.+?)\s*\.\.\s*(.+?)\s*:\s*(\d+)\s*", text)
    if not m:
        raise SpecError(f"--vary {text!r}: expected FIELD=START..STOP:N, e.g. "
                        "'spring_element.wire_diameter=0.8..1.1 mm:13'")
    path, a, b, n = m.group(1), m.group(2), m.group(3), int(m.group(4))
    if n < 1:
        raise SpecError(f"--vary {text!r}: N must be at least 1")
    model, name, dim = field_target(path)
    if path.startswith("scenario."):
        raise SpecError(f"--vary {path}: sweeps take spec fields (section.field), not scenario fields")
    unit_b = re.sub(r"^[-+0-9.eE\s]+", "", b).strip()
    if unit_b and not re.search(r"[A-Za-z%°]", a):
        a = f"{a} {unit_b}"
    annotation = model.model_fields[name].annotation
    try:
        lo, hi = ((parse_quantity(x, dim) for x in (a, b)) if dim is not None else (float(a), float(b)))
    except (UnitError, ValueError) as err:
        raise SpecError(f"--vary {path}: {err}") from None
    values = np.linspace(lo, hi, n)
    if annotation is int:
        if lo != int(lo) or hi != int(hi):
            raise SpecError(f"--vary {path}: an integer field takes integer ends, got {a}..{b}")
        values = np.unique(np.round(values))
    elif dim is None and annotation is not float:
        raise SpecError(f"--vary {path}: not a numeric field")
    if dim is None:
        return Axis(path, tuple(float(v) for v in values), "1", integer=annotation is int)
    return Axis(path, tuple(float(v) for v in values), dim.si, dim.display, _factor(dim))


def _factor(dim) -> float:
    from sea_design.spec.units import Q_

    if dim.angular and dim.display == "Hz":
        return 1.0 / (2.0 * np.pi)
    return float(Q_(1.0, dim.si).to(dim.display).magnitude)


@dataclass
class SweepResult:
    axes: list[Axis]
    result: BatchResult
    shape: tuple[int, ...]

    @property
    def feasible(self) -> np.ndarray:
        return self.result.valid & np.all(self.result.ok, axis=1)


def sweep(spec: Spec, axes: list[Axis], engine: str = "auto") -> SweepResult:
    """Evaluate the full-factorial grid of the axes (the first axis varies slowest)."""
    if not axes:
        raise SpecError("--vary: give at least one FIELD=START..STOP:N")
    paths = [a.path for a in axes]
    if len(set(paths)) != len(paths):
        raise SpecError(f"--vary: a field is given twice: {', '.join(paths)}")
    shape = tuple(len(a.values) for a in axes)
    if int(np.prod(shape)) > MAX_POINTS:
        raise SpecError(f"--vary: {int(np.prod(shape))} grid points; at most {MAX_POINTS}")
    grid = np.array(list(itertools.product(*[a.values for a in axes])), dtype=float)
    samples = {a.path: grid[:, k].astype(np.int64) if a.integer else grid[:, k] for k, a in enumerate(axes)}
    return SweepResult(list(axes), evaluate_batch(spec, samples, nominal_layout(spec), engine), shape)


def feasible_ranges(sw: SweepResult) -> list[list[float]]:
    """For one axis: the [first, last] values of each run of feasible grid points."""
    if len(sw.axes) != 1:
        return []
    x, ok = sw.axes[0].values, sw.feasible
    runs, start = [], None
    for k, good in enumerate(ok):
        if good and start is None:
            start = k
        if start is not None and (not good or k == len(ok) - 1):
            end = k if good else k - 1
            runs.append([x[start], x[end]])
            start = None
    return runs


def first_failing(sw: SweepResult) -> np.ndarray:
    """The first failing check's id at each grid point ('' where feasible, 'spec.valid' where invalid)."""
    ids = np.array(sw.result.check_ids + [""])
    bad = ~sw.result.ok
    first = np.where(bad.any(axis=1), np.argmax(bad, axis=1), len(sw.result.check_ids))
    out = ids[first].astype(object)
    out[~sw.result.valid] = VALID_ID
    return out


def point_text(sw: SweepResult, row: int) -> str:
    """A grid point as the user wrote it: 'gearbox.sun_teeth=16, spring_element.wire_diameter=0.85 mm'."""
    index = np.unravel_index(row, sw.shape)
    return ", ".join(f"{a.path}={a.text(a.values[k])}" for a, k in zip(sw.axes, index))


def first_invalid(sw: SweepResult) -> str:
    """Why the first invalid grid point's spec is invalid, with the point ('' when every point is valid)."""
    if not sw.result.errors:
        return ""
    row = min(sw.result.errors)
    return f"at {point_text(sw, row)}: {sw.result.errors[row]}"


def summary(sw: SweepResult) -> dict:
    """The sweep's --json payload."""
    res, ok = sw.result, sw.feasible
    failing = {c: int(np.sum(~res.ok[res.valid, j])) for j, c in enumerate(res.check_ids) if np.any(~res.ok[res.valid, j])}
    if not res.valid.all():
        failing[VALID_ID] = int(np.sum(~res.valid))
    inputs = {a.path: {"values": [int(v) for v in a.values] if a.integer else list(a.values), "unit": a.unit}
              for a in sw.axes}
    return {"points": len(ok), "inputs": inputs,
            "feasible": int(ok.sum()), "feasible_fraction": float(ok.mean()),
            "feasible_ranges": feasible_ranges(sw), "failing": failing}


def write_sweep(sw: SweepResult, spec_name: str, out: Path) -> None:
    """grid.csv, checks.png, figures.png, feasible.png (2 axes) and summary.json."""
    from sea_design.study.sweep_plots import plot_sweep

    res = sw.result
    names = [a.path for a in sw.axes] + ["valid", "feasible"] + [f"check:{c}" for c in res.check_ids] \
        + [f"ok:{c}" for c in res.check_ids] + list(res.derived_ids)
    grid = np.array(list(itertools.product(*[a.values for a in sw.axes])), dtype=float)
    table = np.hstack([grid, res.valid[:, None], sw.feasible[:, None], res.value, res.ok, res.derived]).astype(float)
    with atomic_folder(out, last=("summary.json",)) as tmp:
        np.savetxt(tmp / "grid.csv", table, delimiter=",", header=",".join(names), comments="", fmt="%.10g")
        files = ["grid.csv", *plot_sweep(sw, spec_name, tmp, first_failing(sw))]
        payload = {**summary(sw), "spec": spec_name, "files": [*files, "summary.json"],
                   "invalid_examples": dict(sorted(res.errors.items())[:5])}
        (tmp / "summary.json").write_text(json.dumps(payload, indent=2, allow_nan=False, default=_num) + "\n")


def _num(x):
    return float(x) if np.isfinite(x) else None
