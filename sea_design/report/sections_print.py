"""The report's print section: the plates `sea mesh` writes, each part's orientation, the process checks, and
PrusaSlicer's print time and material per plate.

Report layer, presentation only: the print set, its checks and the estimates come from
:func:`sea_design.report.gather.plan_print` (geometry.printing underneath).
"""

from __future__ import annotations

import math

import numpy as np

from sea_design.calc.results import _fmt
from sea_design.geometry.printing import profile_name, support_warnings
from sea_design.report.content import Section, Table
from sea_design.report.gather import Design

AXES = {(0, 0, -1): "-z", (0, 0, 1): "+z", (1, 0, 0): "+x", (-1, 0, 0): "-x", (0, 1, 0): "+y", (0, -1, 0): "-y"}


def face_down(normal) -> str:
    """The face on the bed in words: '-z face (the module's axis)' for an axis, else its outward normal."""
    n = np.asarray(normal, float)
    for axis, name in AXES.items():
        if np.dot(n, axis) > 1 - 1e-6:
            return f"{name} face down" + (" (axis vertical)" if name in ("-z", "+z") else "")
    return "face with outward normal (" + ", ".join(f"{x:+.3f}" for x in n) + ") down"


def estimate(est: dict) -> tuple[str, str, str]:
    """(time, material, slicer notes) of one plate's slice_plate result."""
    if not est or est.get("seconds") is None:
        errors = "; ".join(est.get("errors", [])) if est else ""
        return "not sliced", "—", errors or "—"
    grams, cm3 = est.get("filament_g"), est.get("filament_cm3")
    material = (f"{grams:.1f} g" if grams is not None else "—") + (f" ({cm3:.2f} cm^3)" if cm3 is not None else "")
    notes = []
    if est.get("repairs"):
        notes.append("repaired: " + ", ".join(f"{k} {v}" for k, v in est["repairs"].items()))
    if est.get("errors"):
        notes.append("errors: " + "; ".join(est["errors"]))
    hours = est["seconds"] / 3600
    return f"{est['time']} ({hours:.2f} h)", material, "; ".join(notes) or "no errors, no repairs"


def plate_rows(d: Design) -> list[list[str]]:
    pp = d.printing
    rows = []
    for k, plate in enumerate(pp.print_set.plates, start=1):
        contents = {n: sum(pl.part == n for pl in plate) for n in sorted({pl.part for pl in plate})}
        if "skipped" in pp.slicing:
            time, material, notes = pp.slicing["skipped"], "—", "—"
        else:
            time, material, notes = estimate(pp.slicing.get(f"plate-{k}", {}))
        rows.append([f"print/plate-{k}.3mf", ", ".join(f"{n} x{q}" for n, q in contents.items()),
                     str(sum(contents.values())), time, material, notes])
    return rows


def part_rows(d: Design) -> list[list[str]]:
    ps = d.printing.print_set
    where = {}
    for k, plate in enumerate(ps.plates, start=1):
        for pl in plate:
            where.setdefault(pl.part, set()).add(k)
    rows = []
    for name, o in ps.orientations.items():
        plates = ", ".join(str(k) for k in sorted(where.get(name, ()))) or "fits no bed"
        row = [name, str(o.quantity), face_down(o.down), " x ".join(f"{x:.1f}" for x in o.size),
               f"{o.contact_mm2:.0f}", f"{o.overhang_mm2:.0f}"]
        if ps.process == "fdm":
            row += [f"{o.support_mm2:.0f}", f"{o.support_free.get('bridged', 0):.0f}"]
        rows.append(row + [plates])
    return rows


def check_rows(d: Design) -> list[list[str]]:
    rows = []
    for c in d.printing.checks:
        m = c.margin
        rows.append([c.id, _fmt(c.value, c.unit, c.display), ("≥ " if c.kind == ">=" else "≤ ")
                     + _fmt(c.bound, c.unit, c.display), "inf" if math.isinf(m) else f"{m * 100:+.1f} %",
                     "pass" if c.ok else "FAIL", c.text])
    return rows


def printing(d: Design) -> Section:
    """Plates, parts and quantities, orientation, process checks and the slicer's estimates."""
    if d.printing is None:
        return Section("Print set", f"Print set {d.cad_skipped or 'not planned'}.")
    pp = d.printing
    ps = pp.print_set
    copies = sum(o.quantity for o in ps.orientations.values())
    failed = [c.id for c in pp.checks if not c.ok]
    text = (f"{ps.process.upper()}: {copies} printed parts for one module on {len(ps.plates)} plate"
            f"{'s' if len(ps.plates) != 1 else ''} of the {ps.bed_mm[0]:g} x {ps.bed_mm[1]:g} x {ps.bed_mm[2]:g} mm "
            f"bed, as `sea mesh` writes them (print/plate-N.3mf). "
            f"{len(pp.checks) - len(failed)} of {len(pp.checks)} process checks pass"
            + (f"; failing: {', '.join(failed)}." if failed else ".") + f" Print time and material: {pp.source}.")
    if ps.unplaced:
        text += f" Larger than the bed: {', '.join(ps.unplaced)}."
    warnings = support_warnings(ps)
    if ps.process == "fdm":
        total = ps.support_area_mm2
        text += (f" Supports: {total:.0f} mm^2 in all" + (" (" + "; ".join(
            f"{w['part']} {w['support_mm2']:.0f} mm^2" for w in warnings) + "): a warning, not a failed check; "
            "the plates with these parts are sliced with supports on." if warnings else
            ": every part prints without support."))
    tables = [
        Table(["plate", "parts", "copies", "print time", "material", "slicer"], plate_rows(d),
              _slicer_note(d)),
        Table(["part", "quantity", "orientation", "size on the bed [mm]", "on the bed [mm^2]",
               "overhang > 45 deg [mm^2]"] + (["on supports [mm^2]", "bridged [mm^2]"] if ps.process == "fdm" else [])
              + ["plate"], part_rows(d), f"Orientation rule ({ps.process.upper()}): {ps.rule}."),
        Table(["check", "value", "bound", "margin", "result", "what"], check_rows(d)),
    ]
    return Section("Print set", text, tables,
                   how="geometry/printing.py: each printed part laid on its best face (convex-hull faces and the six "
                       "axes), turned to its smallest footprint, every copy shelf-packed (first fit, decreasing "
                       "size) on as few plates as fit the bed; the minimum feature from the process's published "
                       "figure (FDM: one 1.125 x nozzle line). Sliced with PrusaSlicer's command line "
                       "(--export-gcode) and its estimated printing time (normal mode) and filament used.")


def _slicer_note(d: Design) -> str:
    ps = d.printing.print_set
    if ps.process == "fdm":
        return profile_name(ps) + "."
    return (f"An {ps.process.upper()} service builds the plate in one powder/resin job; the time and material here "
            "are PrusaSlicer's filament estimate on the same bed (0.4 mm nozzle, 2 perimeters, 15 % infill, PA at "
            "1.01 g/cm^3): an order of magnitude and a check that the plate slices, not the service's quote.")
