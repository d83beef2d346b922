"""What a report shows, computed once by the layers below: checks, the CAD set, simulations, linear analysis.

Report layer: calls the calculators (evaluate), the geometry (the assembly and
its checks) and the control layer (simulate, linear analysis) and keeps their
results in one :class:`Design` for the section builders; it computes no figure itself.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sea_design.files import json_safe

#: Load inertias of the Bode plots, [kg*m^2] (issue 7's range, with the paper's pendulum at 2.0e-3).
M_SWEEP = (1e-4, 1e-3, 2e-3, 1e-2, 1e-1)
#: Range of load inertia over which poles and the stability boundary are searched, [kg*m^2].
M_RANGE = (1e-4, 1e-1)
#: Load inertias of the pole maps, [kg*m^2].
POLE_GRID = np.logspace(-4, -1, 25)
#: Controllers the report simulates and analyses, with their names in the text.
CONTROLLERS = {"dob": "DOB", "p": "direct P"}


@dataclass
class Analysis:
    """Linear analysis of the closed loops over the load inertia m_e."""

    bode: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]  # controller -> (omega, mags, phases)
    poles: dict[str, dict[float, np.ndarray]]  # controller -> m_e -> coupled-loop poles
    minimum_stable_inertia: dict[str, float | None]  # controller -> m_e [kg*m^2]; None: stable over M_RANGE


@dataclass
class PrintPlan:
    """The print set of the CAD set (as `sea mesh` writes it), its process checks and PrusaSlicer's estimates."""

    print_set: Any  # geometry.printing.PrintSet
    checks: list
    derived: dict
    slicing: dict  # plate-N -> slice_plate's result, or {"skipped": why}
    source: str  # where the estimates come from: this run, a `sea mesh --slice` manifest, or why there are none


#: Why a report has no slicer estimates, as its print section says.
NOT_INSTALLED = "not sliced: prusa-slicer not installed (Debian: apt-get install prusa-slicer)"


@dataclass
class Design:
    """A spec and everything computed from it for the report."""

    spec_path: Path
    spec: Any
    ev: Any  # Evaluation, with the assembly checks once the CAD set is built
    scenario: Any
    paper_scenario: bool  # the scenario is the paper's Sec. IV-A experiment
    sources: dict[str, str] = field(default_factory=dict)  # the spec file's comments (see sources.py)
    duty: Any = None  # control.duty.Duty when the scenario is the joint's own duty (the default)
    scenario_source: str = ""  # where the scenario comes from, as the simulation section says
    paper_runs: dict = field(default_factory=dict)  # controller -> run of the paper's experiment, for the
    # paper comparison of a spec with [[reference]] whose report shows another scenario
    duty_checks: dict = field(default_factory=dict)  # controller -> the duty's checks of its run
    cad: Any = None  # CadSet; None while not built or when the gear train fails
    cad_skipped: str = ""  # why the CAD set was not built
    system: Any = None
    runs: dict = field(default_factory=dict)  # controller -> SimulationResult
    analysis: Analysis | None = None
    printing: PrintPlan | None = None  # the print set, its checks and the slicer's estimates
    design: dict | None = None  # candidates.json of the `sea design` folder the spec came from, else None
    study: dict | None = None  # study_summary of a `sea study` folder, else None
    notes: list[str] = field(default_factory=list)  # said on the terminal (e.g. a folder matched by name only)
    datasheet: Any = None  # design.datasheet.Datasheet, once the simulations have run

    @property
    def has_reference(self) -> bool:
        """The spec lists published figures ([[reference]]) to compare with."""
        return bool(self.spec.reference)

    @property
    def paper_comparison(self) -> bool:
        """Compare the simulation with the paper's Sec. IV-A: a spec with [[reference]] (its own run on the
        paper's scenario, or the paper's experiment run beside the duty)."""
        return self.has_reference and (self.paper_scenario or bool(self.paper_runs))

    @property
    def paper_view(self) -> tuple[dict, Any]:
        """(runs, scenario) of the paper's experiment: the report's own, or the one run beside the duty."""
        if self.paper_scenario:
            return self.runs, self.scenario
        from sea_design.spec.scenario import load_scenario

        return self.paper_runs, load_scenario("paper")


def evaluate_spec(spec_path: Path, scenario="duty") -> Design:
    """Load and check the spec; ``scenario`` is 'duty' (the joint's own), 'paper', a scenario file or a Scenario."""
    from sea_design.control.duty import Duty, resolve_scenario
    from sea_design.geometry.pipeline import evaluate
    from sea_design.report.sources import spec_sources
    from sea_design.spec import load_spec
    from sea_design.spec.scenario import load_scenario

    spec = load_spec(spec_path)
    ev = evaluate(spec)
    chosen, source = resolve_scenario(spec, ev, scenario)
    duty = chosen if isinstance(chosen, Duty) else None
    sc = duty.scenario if duty is not None else chosen
    return Design(Path(spec_path), spec, ev, sc, sc == load_scenario("paper"), spec_sources(spec_path), duty=duty,
                  scenario_source=source)


#: The first line `sea design` writes into its spec.toml (design/synthesis.py, header()).
DESIGNED_MARK = "synthesised by `sea design`"


def design_folder(spec_path: Path) -> Path | None:
    """The spec's folder when `sea design` wrote the spec there (its header line and candidates.json beside it)."""
    spec_path = Path(spec_path)
    try:
        first = spec_path.read_text(encoding="utf-8").splitlines()[:1]
    except (OSError, UnicodeDecodeError):
        return None
    if first and DESIGNED_MARK in first[0] and (spec_path.parent / "candidates.json").is_file():
        return spec_path.parent
    return None


def attach_design(d: Design, folder: Path | None = None) -> None:
    """The `sea design` folder's candidates.json (requirements, Pareto front, chosen design), if there is one.

    ``folder`` None: the spec's own folder when `sea design` wrote the spec (see :func:`design_folder`).
    A folder given that is not a `sea design` output, or is another spec's, is a SpecError.
    """
    from sea_design.spec import SpecError
    from sea_design.spec.load import read_json

    explicit = folder is not None
    folder = Path(folder) if explicit else design_folder(d.spec_path)
    if folder is None:
        return
    path = folder / "candidates.json"
    record = read_json(path, f"--design {folder}: no candidates.json (run `sea design REQUIREMENTS --out {folder}`)")
    if not isinstance(record, dict) or "pareto_front" not in record:
        raise SpecError(f"{path}: not a `sea design` candidates file (no pareto_front)")
    name = (record.get("request") or {}).get("name")
    if name is not None and name != d.spec.name:
        raise SpecError(f"--design {folder}: its design is {name!r}, the spec is {d.spec.name!r}")
    record["folder"] = str(folder)
    d.design = record


def attach_study(d: Design, folder: Path | None) -> None:
    """The tables and figures of a `sea study` folder (study/summary.py), checked to be of this spec."""
    if folder is None:
        return
    from sea_design.spec import SpecError
    from sea_design.study.summary import study_summary

    summary = study_summary(folder)
    if summary["spec"] and summary["spec"] != d.spec.name:
        raise SpecError(f"--study {folder}: the study is of spec {summary['spec']!r}, not {d.spec.name!r}")
    note = same_content("--study", folder / "summary.json", summary.get("spec_hash"), d.spec,
                        f"run `sea study {d.spec_path} --out {folder}` again")
    if note:
        d.notes.append(note)
    summary["folder"] = str(folder)
    d.study = summary


def same_content(option: str, path: Path, recorded: str | None, spec, fix: str) -> str:
    """Check a folder's recorded spec hash against this spec: SpecError naming both when they differ.

    Returns a note when the folder has no hash (written before it was recorded; matched by name only), else ''.
    """
    from sea_design.spec import SpecError
    from sea_design.spec.load import spec_hash

    if recorded is None:
        return (f"note: {option} {path.parent}: {path.name} has no spec hash (written by an older sea-design), "
                f"so it is matched to this spec by name ({spec.name!r}) only")
    mine = spec_hash(spec)
    if recorded != mine:
        raise SpecError(f"{option} {path.parent}: {path.name} was written for spec {spec.name!r} with content "
                        f"{recorded}, but this spec's content is {mine} (same name, other values): {fix}")
    return ""


def build_assembly(d: Design) -> None:
    """The CAD set at every checked phase and its checks, from the evaluation's Module, unless a check the parts
    need fails (:func:`sea_design.geometry.pipeline.cad_blockers`, as for `sea check --cad` and `sea mesh`)."""
    from sea_design.geometry import assembly as cad
    from sea_design.geometry.pipeline import cad_blockers

    blockers = cad_blockers(d.ev)
    if blockers:
        d.cad_skipped = f"not built: {', '.join(c.id for c in blockers)} failed"
        return
    d.cad = cad.build(d.ev)
    checks, derived = cad.cad_checks(d.cad)
    d.ev.checks.extend(checks)
    d.ev.derived.update(derived)


def plan_print(d: Design, slicing: str = "auto", cad_dir: Path | None = None) -> None:
    """The print set and its checks; the plates' print time and material from PrusaSlicer.

    ``slicing``: 'auto' slices every plate in this run when prusa-slicer is installed (a line saying it is not,
    otherwise); 'off' does not slice. ``cad_dir``: read the estimates from the manifest `sea mesh --slice` wrote
    there instead (SpecError if it is not this spec's or its plates hold other parts).
    """
    import shutil
    import tempfile

    from sea_design.geometry import export, printing

    if d.cad is None:
        return
    ps = printing.plan(d.cad, d.spec.print)
    checks, derived = printing.print_checks(d.cad, ps)
    if cad_dir is not None:
        slicing, source = _manifest_slicing(Path(cad_dir), d, ps)
    elif slicing == "off":
        slicing, source = {"skipped": "not sliced (--no-slice)"}, "not sliced (--no-slice)"
    elif shutil.which(printing.PRUSA_SLICER) is None:
        slicing, source = {"skipped": NOT_INSTALLED}, NOT_INSTALLED
    else:
        with tempfile.TemporaryDirectory(prefix="sea-report-print-") as tmp:
            export.write_print_set(d.cad, ps, Path(tmp))
            slicing = printing.slice_all(Path(tmp), ps)
        source = "PrusaSlicer in this run, on the plates `sea mesh` writes (print/plate-N.3mf)"
    d.printing = PrintPlan(ps, checks, derived, slicing, source)


def _manifest_slicing(folder: Path, d: Design, ps) -> tuple[dict, str]:
    """The slicer's estimates from a `sea mesh --slice` manifest, checked against this spec and its print set."""
    from sea_design.spec import SpecError
    from sea_design.spec.load import read_json

    path = folder / "manifest.json"
    manifest = read_json(path, f"--cad {folder}: no manifest.json (run `sea mesh SPEC --out {folder} --slice`)")
    if manifest.get("spec") != d.spec.name:
        raise SpecError(f"--cad {folder}: its manifest is for spec {manifest.get('spec')!r}, not {d.spec.name!r}")
    note = same_content("--cad", path, manifest.get("spec_hash"), d.spec,
                        f"run `sea mesh {d.spec_path} --out {folder} --slice` again")
    if note:
        d.notes.append(note)
    plates = [p.get("contents") for p in manifest.get("print", {}).get("plates", [])]
    planned = [{n: sum(pl.part == n for pl in plate) for n in sorted({pl.part for pl in plate})} for plate in ps.plates]
    if plates != planned:
        raise SpecError(f"--cad {folder}: its print plates hold {plates}, this spec's {planned}: "
                        "run `sea mesh --slice` again for this spec")
    slicing = manifest["print"].get("slicing")
    if not slicing:
        why = f"not sliced: {path} was written without --slice"
        return {"skipped": why}, why
    return slicing, f"PrusaSlicer, read from {path} (`sea mesh --slice`)"


def run_simulations(d: Design) -> None:
    """Each controller on the scenario (on the duty: one batch over its payloads, heaviest first), and for a
    spec with [[reference]] shown on another scenario, the paper's experiment too."""
    from sea_design.control import SEASystem, simulate
    from sea_design.control.duty import duty_checks, run_duty
    from sea_design.spec.scenario import load_scenario

    d.system = SEASystem.from_spec(d.spec, d.ev)
    if d.duty is not None:
        d.runs = {name: run_duty(d.system, d.duty, name) for name in CONTROLLERS}
        d.duty_checks = {name: duty_checks(d.duty, run) for name, run in d.runs.items()}
    else:
        d.runs = {name: simulate(d.system, d.scenario, name) for name in CONTROLLERS}
    if d.has_reference and not d.paper_scenario:
        d.paper_runs = {name: simulate(d.system, load_scenario("paper"), name) for name in CONTROLLERS}


def duty_members(duty, run) -> list[dict]:
    """Each payload's run of the duty in brief (its full metrics: `sea simulate --json`)."""
    from sea_design.control.duty import UNBANDED, banded_error

    keys = ("verdict", "stable", "passed", "peak_deflection", "time_in_saturation", "peak_motor_torque")
    return [{"payload_mass": float(m), "inertia": float(j), "gravity_torque": float(g),
             "error_banded": banded_error(x, UNBANDED), **{k: x[k] for k in keys}}
            for m, j, g, x in zip(duty.payload_mass, duty.inertia, duty.gravity_torque, run.metrics)]


def scenario_record(d: Design) -> dict:
    """The scenario the report shows, as data (as `sea simulate --json` writes it)."""
    from sea_design.control.duty import scenario_record as record

    return d.duty.record() if d.duty is not None else record(d.scenario, d.scenario_source)


def datasheet_of(d: Design):
    """The spec's datasheet (design/datasheet.py), its mass from the CAD set already built."""
    from sea_design.design.datasheet import datasheet

    return datasheet(d.spec, d.ev, cad=d.cad if d.cad is not None else d.cad_skipped or "the parts were not built")


def linear_analysis(d: Design) -> None:
    from sea_design.control import linear

    bode, poles = {}, {}
    for ctl in CONTROLLERS:
        bode[ctl] = linear.bode_data(ctl, d.system, M_SWEEP)
        family = linear.loop_family(ctl, d.system, sampled=False)  # interconnected once, over every m_e
        poles[ctl] = {float(m): family.poles(m) for m in POLE_GRID}
    m_min = {"p": linear.minimum_stable_inertia("p", d.system, M_RANGE, points=61),
             "dob": linear.minimum_stable_inertia("dob", d.system, M_RANGE, points=31)}
    d.analysis = Analysis(bode, poles, m_min)


def report_data(d: Design) -> dict:
    """report.json: the checks (as `sea check --json --cad`), each simulation (as `sea simulate --json`), the analysis.

    A minimum stable inertia of ``"inf"`` means unstable over the whole range; ``null``, stable over all of it.
    """
    data: dict[str, Any] = {"spec": d.spec.name, "check": d.ev.to_dict()}
    if d.printing is not None:
        data["print"] = print_data(d.printing)
    if d.study is not None:
        data["study"] = json_safe({k: d.study[k] for k in ("yield", "quantities", "failures", "simulation", "stacks")})
    if d.design is not None:
        chosen = next((r for r in d.design["pareto_front"] if r.get("chosen")), None)
        data["design"] = json_safe({"folder": d.design["folder"], "objective": d.design.get("objective"),
                                    "chosen_rank": chosen.get("rank") if chosen else None,
                                    "front": len(d.design["pareto_front"])})
    data["simulate"] = {name: json_safe({"controller": name, "scenario": d.scenario.name,
                                         "stable": r.metrics[0]["stable"], "metrics": r.metrics[0]})
                        for name, r in d.runs.items()}
    data["scenario_run"] = json_safe(scenario_record(d))
    if d.duty is not None:
        for name, checks in d.duty_checks.items():
            data["simulate"][name]["checks"] = json_safe([c.to_dict() for c in checks])
            data["simulate"][name]["passed"] = all(c.ok for c in checks)
            data["simulate"][name]["members"] = json_safe(duty_members(d.duty, d.runs[name]))
    if d.paper_runs:
        data["simulate_paper"] = {name: json_safe({"controller": name, "scenario": "paper",
                                                   "stable": r.metrics[0]["stable"], "metrics": r.metrics[0]})
                                  for name, r in d.paper_runs.items()}
    if d.analysis is not None:
        a = d.analysis
        data["analysis"] = {
            "max_real_pole": {ctl: {f"{m:.4g}": float(np.max(p.real)) for m, p in poles.items()}
                              for ctl, poles in a.poles.items()},
            **{f"{ctl}_minimum_stable_inertia": "inf" if m == math.inf else m
               for ctl, m in a.minimum_stable_inertia.items()}}
    return data


def print_data(pp: PrintPlan) -> dict:
    """report.json's ``print``: process, plates with their contents and estimates, the process checks (and for
    FDM the parts printed on supports, with their areas)."""
    from sea_design.geometry.printing import support_warnings

    ps = pp.print_set
    plates = []
    for k, plate in enumerate(ps.plates, start=1):
        contents = {n: sum(pl.part == n for pl in plate) for n in sorted({pl.part for pl in plate})}
        est = pp.slicing.get(f"plate-{k}", {})
        plates.append({"plate": k, "contents": contents,
                       **{key: est.get(key) for key in ("seconds", "time", "filament_g", "filament_cm3", "errors",
                                                         "repairs") if key in est}})
    return json_safe({"process": ps.process, "bed_mm": list(ps.bed_mm), "plates": plates,
                      "slicing": pp.source, "unplaced": list(ps.unplaced),
                      "checks": [c.to_dict() for c in pp.checks],
                      "derived": {k: v.to_dict() for k, v in pp.derived.items()},
                      **({"warnings": support_warnings(ps)} if ps.process == "fdm" else {})})
