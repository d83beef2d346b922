"""The `sea` command line: parse, call, print, exit code. It computes nothing itself.

Exit codes: 0 every check passes, 1 a check fails, 2 the input is invalid
(one ``error:`` line per problem on stderr, nothing on stdout, nothing written),
3 an internal error (a bug: ``error: internal error: ...`` with the exception's
one-line summary and where it arose; please report it with the spec).
"""

from __future__ import annotations

import json
import math
import os
import sys
import traceback
from pathlib import Path
from typing import Optional

import typer
import typer.core

from sea_design.files import json_safe

#: click's base of every usage error, wherever typer takes click from (typer 0.29 vendors it as typer._click).
_CLICK_EXCEPTION = next(c for c in typer.BadParameter.__mro__ if c.__name__ == "ClickException")
#: Exceptions typer itself handles (an exit code, --help, a usage error): passed through untouched.
_TYPER_FLOW = (typer.Exit, typer.Abort, _CLICK_EXCEPTION)

#: Exit code of an unexpected exception: not the user's input (2), not a failed check (1).
EXIT_INTERNAL = 3
#: The reader of stdout went away (`sea check SPEC | head`): a shell's exit status for SIGPIPE, 128 + 13.
EXIT_BROKEN_PIPE = 141


def _emit_errors(message: str) -> None:
    """Every line of a message on stderr, each starting with 'error: '."""
    lines = str(message).splitlines() or [""]
    typer.echo("\n".join(line if line.startswith("error: ") else f"error: {line}" for line in lines), err=True)


def _internal_error(err: BaseException) -> None:
    where = ""
    for frame in reversed(traceback.extract_tb(err.__traceback__)):
        path = Path(frame.filename)
        if "sea_design" in path.parts:
            where = f" (at {'/'.join(path.parts[path.parts.index('sea_design'):])}:{frame.lineno})"
            break
    summary = " ".join(str(err).split())[:200]
    _emit_errors(f"internal error: {type(err).__name__}: {summary}{where}; this is a bug in sea-design, "
                 "please report it with the input that caused it")


def _flags_without_metavar(params):
    """A flag's help shows no '<bool>' after it (the command's and the group's options alike)."""
    for p in params:
        if isinstance(p, typer.core.TyperOption) and p.is_flag and p.metavar is None:
            p.metavar = ""
    return params


class _Command(typer.core.TyperCommand):
    """Help that reads as words: no '<bool>' after a flag, no '<path>' after SPEC, 'SPEC' not '{spec}'."""

    def get_params(self, ctx):
        params = _flags_without_metavar(super().get_params(ctx))
        for p in params:
            if isinstance(p, typer.core.TyperArgument):
                p.display_type_rich = lambda ctx: None
        return params

    def collect_usage_pieces(self, ctx):
        pieces = [self.options_metavar] if self.options_metavar else []
        for p in self.get_params(ctx):
            if isinstance(p, typer.core.TyperArgument):
                name = p.metavar or p.name.upper()
                pieces.append(name if p.required else f"[{name}]")
            else:
                pieces.extend(p.get_usage_pieces(ctx))
        return pieces


class _RequirementsCommand(_Command):
    """`sea design` and `sea init`: the help ends with the requirements file's format, from its schema."""

    def format_epilog(self, ctx, formatter) -> None:
        from sea_design.design.request_format import fixed_fields_text, format_rows

        for title, rows in format_rows():
            with formatter.section(title):
                formatter.write_dl(rows)
        formatter.write_paragraph()
        formatter.write_text(fixed_fields_text())
        super().format_epilog(ctx, formatter)


class _Group(typer.core.TyperGroup):
    """Runs a command; bad input that escapes a command exits 2, any other exception exits 3, never a traceback."""

    def get_params(self, ctx):
        return _flags_without_metavar(super().get_params(ctx))

    def invoke(self, ctx):
        from sea_design.files import OutputError

        try:
            return super().invoke(ctx)
        except _TYPER_FLOW:
            raise
        except (OutputError, _spec_error()) as err:
            _emit_errors(str(err))
            raise typer.Exit(2) from None
        except BrokenPipeError:  # not a bug: stop quietly, and let nothing flush into the closed pipe at exit
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            raise typer.Exit(EXIT_BROKEN_PIPE) from None
        except Exception as err:  # noqa: BLE001 - the one place that turns a bug into exit 3, not a traceback
            _internal_error(err)
            raise typer.Exit(EXIT_INTERNAL) from None


def _spec_error() -> type[Exception]:
    from sea_design.spec.errors import SpecError

    return SpecError


app = typer.Typer(
    cls=_Group,
    add_completion=True,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,  # help as plain text: rich markup would swallow '[requirements]' and '[design]'
    context_settings={"help_option_names": ["-h", "--help"]},
    help="Design checks, meshes, reports and control simulation for compact rotary series elastic actuators. "
         "Exit codes: 0 pass, 1 a check fails, 2 invalid input, 3 internal error.",
)

SpecArg = typer.Argument(..., metavar="SPEC", help="Spec file (TOML), e.g. specs/he2026_wrist.toml.",
                         show_default=False)
CONTROLLER_HELP = ("dob: the paper's disturbance observer on the spring torque (He 2026 Sec. III-B); "
                   "p: proportional torque loop (Sergi 2015); pi: proportional-integral k(s+a)/s (Senturk 2018); "
                   "pi2: two cascaded PIs k((s+a)/s)^2 (Wyeth 2008). a is the spec's controller.pi_zero.")


def _version(value: bool) -> None:
    if value:
        from sea_design import __version__

        typer.echo(f"sea-design {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                 help="Print the version and exit."),
) -> None:
    """Design checks, meshes, reports and control simulation for compact rotary series elastic actuators.

    Exit codes: 0 every check passes, 1 a check fails, 2 invalid input, 3 internal error (a bug).
    """
    _notes_on_stderr()


def _notes_on_stderr() -> None:
    """The package's notes (a kernel compiling on its first run) as 'note: ...' lines on stderr."""
    import logging

    class Notes(logging.Handler):
        def emit(self, record):  # the stderr of the moment (a test runner swaps it per command)
            sys.stderr.write(f"note: {record.getMessage()}\n")

    log = logging.getLogger("sea_design")
    if not any(type(h).__name__ == "Notes" for h in log.handlers):
        log.addHandler(Notes())
        log.setLevel(logging.INFO)
        log.propagate = False


def _non_finite(node, path: str = "") -> list[str]:
    """Paths of the NaN and infinite floats in a JSON-like payload (JSON cannot carry them)."""
    if isinstance(node, float):
        return [] if node == node and abs(node) != float("inf") else [path or "value"]
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, (list, tuple)) else ()
    out: list[str] = []
    for key, value in items:
        key = value.get("id", key) if isinstance(value, dict) and isinstance(node, list) else key
        out += _non_finite(value, f"{path}.{key}" if path else str(key))
    return out


def _fail_input(message: str) -> None:
    _emit_errors(message)
    raise typer.Exit(code=2)


def _refuse_a_spec_as_requirements(path: Optional[Path]) -> None:
    """`sea design` / `sea init` given a spec (a [gearbox], no [design]): exit 2 with a hint, before any work."""
    from sea_design.spec import SpecError
    from sea_design.spec.load import is_spec, read_toml

    if path is None:
        return
    try:
        data = read_toml(path, "requirements file")
    except SpecError:
        return  # read_request reports it
    if is_spec(data):
        _fail_input(f"{path}: this is a spec ([gearbox], no [design]), not a requirements file: check it with "
                    "`sea check SPEC`; a requirements file has [requirements] and [design] (see specs/requirements/)")


def _check_out(out: Optional[Path]) -> None:
    """A bad --out (a file, a dangling link, a folder that cannot be written) exits 2 before any work."""
    from sea_design.files import OutputError, check_output_folder

    if out is None:
        return
    try:
        check_output_folder(out)
    except OutputError as err:
        _fail_input(f"--out {err}")


def _load(spec_path: Path):
    from sea_design.spec import SpecError, load_spec
    from sea_design.spec.units import UnitError

    try:
        return load_spec(spec_path)
    except (SpecError, UnitError) as err:
        _fail_input(str(err))


def _evaluate(spec_path: Path, cad: bool = False):
    """Load and evaluate a spec; a bad spec (or a reference id it cannot compare) exits 2."""
    from sea_design.geometry.pipeline import evaluate
    from sea_design.spec import SpecError

    loaded = _load(spec_path)
    try:
        return loaded, evaluate(loaded, cad=cad)
    except SpecError as err:  # a [[reference]] the calculators cannot compare: name the file too
        _fail_input("\n".join(line if line.startswith(str(spec_path)) else f"{spec_path}: {line}"
                               for line in str(err).splitlines()))


@app.command(cls=_Command, short_help="Every check of a spec, with value, bound and margin; exit 1 if one fails.")
def check(
    spec: Path = SpecArg,
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object on stdout and nothing else."),
    cad: bool = typer.Option(False, "--cad/--no-cad", help="Also build the assembly and check its envelope, "
                             "interference, clearances and watertightness (adds about 2 s and the geometry "
                             "libraries; sea mesh always runs these)."),
) -> None:
    """Check a design against its requirements and limits; print checks, derived figures, paper vs model."""
    _, ev = _evaluate(spec, cad=cad)
    if as_json:
        payload = ev.to_dict()
        bad = _non_finite(payload)
        if bad:  # a calculator bug, not the user's input: exit 3 naming the figures
            raise FloatingPointError(f"the calculators returned non-finite values: {', '.join(bad[:8])}")
        if not ev.passed:  # fix hints on each failed calculator check (design/levers.py)
            from sea_design.design.levers import levers

            hints = levers(ev.spec)
            for c in payload["checks"]:
                if not c["ok"]:
                    c["levers"] = [lv.to_dict() for lv in hints.get(c["id"], [])]
        typer.echo(json.dumps(payload, indent=2, allow_nan=False))
    else:
        from sea_design.report.terminal import evaluation_table

        typer.echo(evaluation_table(ev))
    raise typer.Exit(code=0 if ev.passed else 1)


SCENARIO_HELP = ("'duty' (default): the joint's own duty from the spec's [requirements] (its payloads at the "
                 "joint radius, gravity, the rotation in its time, the contact forces); 'paper': He 2026 Sec. IV-A's "
                 "pendulum experiment, the reference's validation; or a scenario TOML file (sea schema --scenario).")


@app.command(cls=_Command, short_help="Closed-loop simulation of the spec's SEA on its duty or a scenario.")
def simulate(
    spec: Path = SpecArg,
    controller: str = typer.Option("dob", "--controller", "-c", metavar="NAME", help=CONTROLLER_HELP),
    scenario: str = typer.Option("duty", "--scenario", "-s", metavar="NAME|FILE", help=SCENARIO_HELP),
    mri: bool = typer.Option(False, "--mri", help="MRI mode: the metal springs gain viscous damping (Sec. IV-A)."),
    losses: bool = typer.Option(False, "--losses", help="Gearbox friction and backlash from the scenario (Appendix A)."),
    nonlinear_spring: bool = typer.Option(False, "--nonlinear-spring", help="Use the spring element's rate curve."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", metavar="DIR", help="Folder for traces.csv, traces.npz, metrics.json, traces.png."),
    as_json: bool = typer.Option(False, "--json", help="Print the result as one JSON object on stdout."),
) -> None:
    """Run the closed-loop simulation of the spec's SEA in a scenario (its own duty by default) and report its metrics."""
    from sea_design.control.duty import simulate_scenario
    from sea_design.control.simulation import CONTROLLERS, SEASystem
    from sea_design.spec import SpecError

    if controller not in CONTROLLERS:
        _fail_input(f"--controller: expected one of {', '.join(CONTROLLERS)}, got {controller!r}")
    _check_out(out)
    loaded, ev = _evaluate(spec)
    system = SEASystem.from_spec(loaded, ev, nonlinear_spring=nonlinear_spring)
    try:
        run = simulate_scenario(system, loaded, ev, scenario, controller, mri=mri, losses=losses)
    except SpecError as err:
        _fail_input(str(err))
    result = run.result
    payload = json_safe(run.to_dict())
    payload["options"] = {"mri": mri, "losses": losses, "nonlinear_spring": nonlinear_spring}
    if out is not None:
        _write_simulation(out, run, payload, f"{loaded.name}: {result.scenario}", controller)
    if as_json:
        typer.echo(json.dumps(payload, indent=2))
    else:
        _simulation_text(loaded.name, controller, run, payload)
        if out is not None:
            typer.echo(f"  wrote {out}/traces.csv, traces.npz, traces.png, metrics.json")
    raise typer.Exit(code=0 if run.passed else 1)


def _write_simulation(out: Path, run, payload: dict, title: str, controller: str) -> None:
    from sea_design.files import atomic_folder
    from sea_design.report.plots import save, simulation_traces

    band = run.duty.error_band if run.duty is not None else None
    with atomic_folder(out) as tmp:
        run.result.save_csv(tmp / "traces.csv")
        run.result.save_npz(tmp / "traces.npz")
        save(simulation_traces({controller: run.result}, title, band=band, band_label="duty"), tmp / "traces.png")
        (tmp / "metrics.json").write_text(json.dumps(payload, indent=2) + "\n")


def _simulation_text(name: str, controller: str, run, payload: dict) -> None:
    m = payload["metrics"]
    head = f"sea simulate: {name}, controller {controller}, scenario {run.result.scenario}: "
    if run.duty is not None:
        runs = payload["members"]
        stable = sum(r["metrics"]["stable"] for r in runs)
        typer.echo(head + ("passes" if run.passed else "FAILS") + f" ({stable} of {len(runs)} runs stable)")
        for line in run.duty.lines():
            typer.echo(f"  {line}")
        for r in runs:
            mm = r["metrics"]
            typer.echo(f"  {r['payload_mass']:g} kg (m_e {r['inertia']:.4g} kg*m^2): {mm['verdict']}, |error| max "
                       f"{_num(r['error_banded'], '.4f')} N*m (banded phases), peak deflection "
                       f"{_num(mm['peak_deflection'], '.4f')} of {_num(mm['deflection_limit'], '.4f')} rad, "
                       f"{mm['time_in_saturation']:.3f} s in saturation")
        typer.echo(f"  phases of the {runs[0]['payload_mass']:g} kg run:")
    else:
        typer.echo(head + m["verdict"])
    for st in m["steps"]:
        ts = st["settling_time_5pct"]
        typer.echo(f"  torque step {st['size']:+.3g} N*m at {st['time']:.3g} s: 5 % settling "
                   + (f"{ts:.4f} s" if ts is not None else "never"))
    for ph in m["phases"]:
        typer.echo(_phase_line(ph))
    typer.echo(f"  peak velocity command {_num(m['peak_velocity_command'], '.3f')} rad/s, "
               f"{m['time_in_saturation']:.3f} s in saturation; peak spring deflection "
               f"{_num(m['peak_deflection'], '.4f')} of {_num(m['deflection_limit'], '.4f')} rad")
    for c in payload.get("checks", []):
        typer.echo(f"  {'pass' if c['ok'] else 'FAIL'} {c['id']}: {_num(c['value'], '.5g')} "
                   f"{'<=' if c['ok'] else '>'} {_num(c['bound'], '.5g')} {c['unit']} ({c['text']})"
                   .replace(" 1 (", " ("))
    for line in m["failures"] + ([m["reason"]] if m["reason"] else []):
        typer.echo(f"  ! {line}")


def _num(v, fmt: str) -> str:
    """A metric for the terminal: None (not finite) prints as 'n/a'."""
    return "n/a" if v is None else format(v, fmt)


def _phase_line(ph: dict) -> str:
    err = ph["angle_error_end"]
    return (f"  {ph['name']:<12s} {ph['start']:.2f}-{ph['end']:.2f} s  |error| max "
            f"{_num(ph['steady_state_error_max'], '.4f')} N*m  mean {_num(ph['mean_error'], '+.4f')} N*m  "
            f"angle at end {'n/a' if err is None else format(math.degrees(err), '+.2f')} deg")


@app.command(cls=_Command, short_help="Printable parts, the assembly and the print plates.")
def mesh(
    spec: Path = SpecArg,
    out: Path = typer.Option(..., "--out", "-o", metavar="DIR", help="Folder for the part files, the assembly and manifest.json."),
    as_json: bool = typer.Option(False, "--json", help="Print the manifest as JSON on stdout."),
    slice_plates: bool = typer.Option(False, "--slice", help="Slice every print plate with PrusaSlicer (if "
                                      "installed) and record its print time and material in the manifest."),
) -> None:
    """Generate the printable parts (STL and 3MF), the assembly (3MF, GLB), the print set (print/) and manifest.json."""
    _check_out(out)
    loaded, ev = _evaluate(spec)
    from sea_design.geometry.pipeline import cad_blockers

    blockers = cad_blockers(ev)
    if blockers:
        for c in blockers:
            typer.echo(f"FAIL {c.id}: {c.text}", err=True)
        typer.echo("error: the parts cannot be built while these checks fail; no mesh was made", err=True)
        raise typer.Exit(code=1)
    from sea_design.geometry.export import write_module

    manifest, cad_checks = write_module(loaded, ev, out, slice_plates=slice_plates)
    bad = {k: v for k, v in manifest["assembly"]["interference_mm3"].items() if v > 0}
    if as_json:
        typer.echo(json.dumps(manifest, indent=2))
    else:
        typer.echo(f"sea mesh: {loaded.name} -> {out}")
        for p in manifest["parts"]:
            typer.echo(f"  {p['name']:<18s} {p['volume_mm3']:>10.1f} mm^3 {p['mass_g']:>8.2f} g  x{p['count']}  "
                       f"{'watertight' if p['watertight'] else 'NOT WATERTIGHT'}  {p['triangles']} triangles")
        typer.echo(f"  assembly: {len(manifest['assembly']['bodies'])} bodies, interference "
                   + ("none" if not bad else ", ".join(f"{k} {v:.3f} mm^3" for k, v in bad.items())))
        for k, plate in enumerate(manifest["print"]["plates"], start=1):
            sliced = manifest["print"].get("slicing", {}).get(f"plate-{k}", {})
            typer.echo(f"  print/plate-{k}.3mf: " + ", ".join(f"{n} x{q}" for n, q in plate["contents"].items())
                       + (f"  ({sliced['summary']})" if sliced.get("summary") else ""))
        for c in cad_checks:
            typer.echo(f"  {'pass' if c.ok else 'FAIL'} {c.id}: {c.text}")
        for w in manifest["print"].get("warnings", []):  # FDM supports: counted, not a failed check
            typer.echo(f"  warn {w['id']}: {w['text']}")
    ok = not bad and all(p["watertight"] for p in manifest["parts"]) and all(c.ok for c in cad_checks)
    raise typer.Exit(code=0 if ok else 1)


@app.command(cls=_Command, short_help="The design report: HTML, Markdown, figures and JSON.")
def report(
    spec: Path = SpecArg,
    out: Path = typer.Option(..., "--out", "-o", metavar="DIR", help="Folder for report.html, report.md, figures/ and report.json."),
    stamp: bool = typer.Option(True, "--stamp/--no-stamp", help="Record the version and the time (off: same bytes "
                               "for the same spec)."),
    pdf: bool = typer.Option(False, "--pdf", help="Also print report.pdf (needs Debian's chromium)."),
    scenario: str = typer.Option("duty", "--scenario", "-s", metavar="NAME|FILE", help="Scenario of the simulation "
                                 "section: " + SCENARIO_HELP + " A spec with [[reference]] entries is compared with "
                                 "the paper's experiment whichever is shown."),
    slice_plates: bool = typer.Option(True, "--slice/--no-slice", help="Slice the print plates with PrusaSlicer "
                                      "for print time and material (when prusa-slicer is installed)."),
    cad: Optional[Path] = typer.Option(None, "--cad", metavar="DIR", help="Read print time and material from the "
                                       "manifest `sea mesh SPEC --out DIR --slice` wrote, instead of slicing."),
    study_dir: Optional[Path] = typer.Option(None, "--study", metavar="DIR", help="Add the tolerance section from "
                                             "the folder `sea study SPEC --out DIR` wrote."),
    design_dir: Optional[Path] = typer.Option(None, "--design", metavar="DIR", help="The `sea design` folder the "
                                              "spec came from (default: the spec's folder, when `sea design` wrote it)."),
) -> None:
    """Write the design report: tables, plots, part previews, print set, simulation and linear analysis
    (and, for a designed spec or with --study, the design and tolerance sections)."""
    from sea_design.report.browser import BrowserMissing, require_chromium
    from sea_design.report.document import write_report
    from sea_design.spec import SpecError
    from sea_design.spec.scenario import load_scenario

    if pdf:  # before anything is computed: a missing browser would otherwise fail at the very end
        try:
            require_chromium()
        except BrowserMissing as err:
            _fail_input(str(err))
    _check_out(out)
    _load(spec)  # a bad spec or scenario exits 2 before anything is computed
    try:
        sc = scenario if scenario == "duty" else load_scenario(scenario)
        if study_dir is not None:  # not a study folder: exit 2 before the report is computed
            from sea_design.study.summary import study_summary

            study_summary(study_dir)
        write_report(spec, out, stamp=stamp, progress=lambda line: typer.echo(line, err=True), pdf=pdf, scenario=sc,
                     slicing="auto" if slice_plates else "off", cad_dir=cad, study_dir=study_dir, design_dir=design_dir)
    except SpecError as err:
        _fail_input(str(err))
    except RuntimeError as err:  # chromium failed to print: nothing was written
        _fail_input(str(err))


def _study_frame(spec: Path, out: Path, compute):
    """`study` and `sweep`: the output folder and the spec checked before any work, then compute(spec);
    returns (spec, result), or exits 2 on a SpecError with nothing written."""
    from sea_design.spec import SpecError

    _check_out(out)
    loaded = _load(spec)
    try:
        return loaded, compute(loaded)
    except SpecError as err:
        _fail_input(str(err))


def _json_exit(payload) -> None:
    """Print a command's JSON (and nothing else) and exit 0."""
    typer.echo(json.dumps(json_safe(payload), indent=2, allow_nan=False))
    raise typer.Exit(code=0)


@app.command(cls=_Command, short_help="Monte Carlo over the tolerances: yield and its drivers.")
def study(
    spec: Path = SpecArg,
    samples: int = typer.Option(1000, "--samples", "-n", metavar="N", help="Monte Carlo samples (built modules)."),
    tolerances: Optional[Path] = typer.Option(None, "--tolerances", "-t", metavar="FILE", help="TOML overriding the default "
                                              "tolerances (sea_design/spec/tolerances.toml), same field paths as the spec."),
    simulate: bool = typer.Option(False, "--simulate", help="Also simulate every sample in the scenario (DOB control)."),
    scenario: str = typer.Option("paper", "--scenario", "-s", metavar="paper|FILE",
                                 help="Scenario for --simulate: 'paper' or a TOML file."),
    seed: int = typer.Option(0, "--seed", metavar="S", help="Random seed: the same seed gives the same numbers on "
                             "any scheduler."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", metavar="local|tcp://HOST:PORT", help="'local' (a Dask LocalCluster of this "
                                            "machine's cores) or tcp://HOST:PORT of a running Dask scheduler; "
                                            "default: in-process."),
    out: Path = typer.Option(..., "--out", "-o", metavar="DIR", help="Folder for summary.json, samples.csv, histograms.png, "
                             "sensitivity.png."),
    as_json: bool = typer.Option(False, "--json", help="Print {samples, yield, yield_ci, quantities, drivers} only."),
) -> None:
    """Monte Carlo over the tolerances: yield with its interval, spread of every figure, drivers of each failure."""
    def compute(loaded):
        from sea_design.spec.tolerances import load_tolerances
        from sea_design.study.study import study as run_study

        ts = load_tolerances(tolerances)
        if scenario != "paper" or simulate:
            from sea_design.spec.scenario import load_scenario

            load_scenario(scenario)
        return run_study(loaded, samples, ts, simulate=simulate, seed=seed, scheduler=scheduler, out=out)

    _, res = _study_frame(spec, out, compute)
    s, d = res["summary"], res["details"]
    if as_json:
        _json_exit(s)
    from sea_design.study.summary import text_lines

    for line in text_lines(s, d):
        typer.echo(line)
    typer.echo(f"  wrote {out}/{', '.join(d.get('files', [])) or 'summary.json'}")


@app.command(cls=_Command, short_help="Full-factorial sweep of spec inputs and the feasible region.")
def sweep(
    spec: Path = SpecArg,
    vary: list[str] = typer.Option(..., "--vary", metavar="FIELD=START..STOP:N", help="FIELD=START..STOP:N with units, e.g. "
                                   "'spring_element.wire_diameter=0.8..1.1 mm:13'; repeat for a full-factorial grid."),
    out: Path = typer.Option(..., "--out", "-o", metavar="DIR", help="Folder for grid.csv, checks_*.png, figures_*.png, "
                             "feasible.png (2 inputs) and summary.json."),
    as_json: bool = typer.Option(False, "--json", help="Print the sweep's summary as JSON."),
) -> None:
    """Full-factorial sweep of spec inputs: every check and derived figure over the grid, and the feasible region."""
    from sea_design.study.evaluator import VALID_ID
    from sea_design.study.sweep import first_invalid, parse_vary, summary, sweep as run_sweep, write_sweep

    axes = []

    def compute(loaded):
        axes.extend(parse_vary(v) for v in vary)
        return run_sweep(loaded, axes)

    loaded, result = _study_frame(spec, out, compute)
    write_sweep(result, loaded.name, out)
    payload = summary(result)
    if as_json:
        _json_exit(payload)
    typer.echo(f"sea sweep: {loaded.name}, {payload['points']} points over "
               + " x ".join(f"{a.path} ({len(a.values)})" for a in axes)
               + f": {payload['feasible']} feasible ({payload['feasible_fraction']:.1%})")
    for lo, hi in payload["feasible_ranges"]:
        typer.echo(f"  feasible {axes[0].path} from {axes[0].text(lo)} to {axes[0].text(hi)}")
    for c, k in payload["failing"].items():
        typer.echo(f"  {c}: fails at {k} of {payload['points']} points")
    if payload["failing"].get(VALID_ID):  # the spec's own rule, e.g. the coaxial condition a tooth count breaks
        typer.echo(f"    first invalid point {first_invalid(result)}")
    typer.echo(f"  wrote {out}/grid.csv, summary.json and plots")



@app.command(cls=_RequirementsCommand, short_help="Synthesise a module from a joint's requirements.")
def design(
    requirements: Path = typer.Argument(..., metavar="REQUIREMENTS", help="Requirements file (TOML): format_version, name, [requirements], "
                                        "[design]; any spec field given is fixed.", show_default=False),
    out: Path = typer.Option(..., "--out", "-o", metavar="DIR", help="Folder for spec.toml, candidates.csv/.json and "
                      "pareto.png; a search that finds nothing writes candidates.json only."),
    as_json: bool = typer.Option(False, "--json", help="Print {found, spec, objective, derived, binding, yield} only."),
    top: int = typer.Option(50, "--top", min=1, metavar="N", help="Pareto-front designs written to "
                            "candidates.csv/.json (at least 1)."),
    seed: int = typer.Option(0, "--seed", metavar="S", help="Seed for the order ties are met in (same seed, same "
                             "design)."),
) -> None:
    """Synthesise a module from a joint's requirements: exit 0 found, 1 none feasible, 2 bad input."""
    _check_out(out)
    _refuse_a_spec_as_requirements(requirements)
    from sea_design.design.synthesis import read_request, summary, synthesise, write_outputs
    from sea_design.spec import SpecError

    try:
        request = read_request(requirements)
    except SpecError as err:
        _fail_input(str(err))
    result = synthesise(request, seed=seed, progress=lambda line: typer.echo(f"sea design: {line}", err=True))
    write_outputs(result, out, top=top)
    if as_json:
        payload = summary(result)
        payload["spec"] = str(out / "spec.toml") if result.found else None
        typer.echo(json.dumps({k: payload[k] for k in ("found", "spec", "objective", "derived", "binding", "yield")},
                              indent=2, default=float))
    elif result.found:
        f = result.chosen.figures
        typer.echo(f"sea design: {request.name} -> {out}/spec.toml: {result.chosen.motor.name}, N_i^o {f['ratio']:.4f}, "
                   f"k_s {f['stiffness']:.2f} N*m/rad, {f['power_density'] / 1e3:.2f} W/L, length {f['length'] * 1e3:.1f} mm"
                   + _yield_text(result.chosen.yield_estimate))
    else:
        typer.echo(f"sea design: {request.name}: no feasible design; binding:")
        for b in result.binding:
            typer.echo(f"  {b['text']}")
    raise typer.Exit(code=0 if result.found else 1)


@app.command(cls=_Command, short_help="Size every joint of an arm together (a URDF and a module per joint).")
def arm(
    arm_file: Path = typer.Argument(..., metavar="ARM", help="Arm file (TOML): format_version, name, gravity, "
                                    "[payload], one [[joint]] per joint, base first (see specs/arms/).",
                                    show_default=False),
    out: Path = typer.Option(..., "--out", "-o", metavar="DIR", help="Folder for arm.json, arm.urdf, report.html/.md, "
                             "the figures, and one folder per joint (what sea design, sea mesh and sea tune write)."),
    as_json: bool = typer.Option(False, "--json", help="Print {found, joints, total_mass, iterations, urdf} only."),
    seed: int = typer.Option(0, "--seed", metavar="S", help="As for sea design."),
    quick: bool = typer.Option(False, "--quick", help="Size the modules only: no print set, no tuned controller."),
) -> None:
    """Size every joint of a serial arm together, tip first, and write its URDF: exit 0 every joint designed,
    1 one cannot be, 2 bad input."""
    _check_out(out)
    from sea_design.design import arm as sizing
    from sea_design.design.arm_chain import pinocchio
    from sea_design.files import atomic_folder
    from sea_design.report.arm import write_arm_report
    from sea_design.spec import SpecError

    try:
        model = sizing.read_arm(arm_file)
        pinocchio()
    except (SpecError, ImportError) as err:
        _fail_input(str(err))
    with atomic_folder(out, last=("arm.json",)) as tmp:
        res = sizing.size_arm(model, tmp, seed, lambda line: typer.echo(f"sea arm: {line}", err=True),
                              workers=1 if (os.cpu_count() or 1) > 1 else 0, finish=not quick,
                              source=str(arm_file), final=out)
        names = sizing.write_arm(res, tmp) + write_arm_report(model, sizing.arm_record(res), tmp)
    if as_json:
        typer.echo(json.dumps(json_safe(sizing.summary(res, out)), indent=2, allow_nan=False))
    else:
        for line in sizing.text_lines(res, out, names):
            typer.echo(line)
    raise typer.Exit(code=0 if res.found else 1)


def _yield_text(est) -> str:
    return "" if est is None else f", tolerance yield {est.value:.3f} [{est.ci[0]:.3f}, {est.ci[1]:.3f}]"


#: The first line of every spec `sea init` writes (the template's, or `sea design`'s synthesised one).
_SEA_SPEC_FIRST_LINES = ("# Template written by `sea init`", "synthesised by `sea design` from")


def _check_out_file(out: Path, force: bool) -> None:
    """`sea init --out FILE`: exit 2 before any work for a folder, a dangling link, or a file sea did not write."""
    if out.is_symlink() and not out.exists():
        _fail_input(f"--out {out}: a symbolic link to {os.readlink(out)}, which does not exist")
    if out.is_dir():
        _fail_input(f"--out {out}: a folder; give the spec file to write, e.g. {out / 'spec.toml'}")
    if not out.exists() or force:
        return
    try:
        with out.open(encoding="utf-8", errors="replace") as f:
            first = f.readline()
    except OSError as err:
        _fail_input(f"--out {out}: cannot read it ({err.strerror})")
    if not any(mark in first for mark in _SEA_SPEC_FIRST_LINES):
        _fail_input(f"--out {out}: exists and sea did not write it; give a new file name, "
                    "or add --force to replace it")


@app.command(cls=_RequirementsCommand, short_help="Write a starting spec (synthesised, or the template).")
def init(
    requirements: Optional[Path] = typer.Argument(None, metavar="REQUIREMENTS", help="Requirements file; without it a commented template.",
                                                  show_default=False),
    out: Path = typer.Option(..., "--out", "-o", metavar="FILE", help="The spec file to write (an existing file "
                             "only if sea init or sea design wrote it, or with --force)."),
    seed: int = typer.Option(0, "--seed", metavar="S", help="As for sea design."),
    force: bool = typer.Option(False, "--force", help="Replace an existing file that sea did not write."),
) -> None:
    """Write a starting spec: the synthesised one for REQUIREMENTS, or a commented template."""
    from sea_design.design.synthesis import init_spec
    from sea_design.spec import SpecError

    _check_out_file(out, force)
    _refuse_a_spec_as_requirements(requirements)
    try:
        text, found = init_spec(requirements, seed=seed, progress=lambda line: typer.echo(f"sea init: {line}", err=True))
    except SpecError as err:
        _fail_input(str(err))
    if not found:
        typer.echo("error: no feasible design for these requirements (run sea design for the binding checks)", err=True)
        raise typer.Exit(code=1)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(out)
    typer.echo(f"sea init: wrote {out}")


@app.command(cls=_Command, short_help="Tune the controller's gains over the spec's load range.")
def tune(
    spec: Path = SpecArg,
    out: Path = typer.Option(..., "--out", "-o", metavar="DIR", help="Folder for spec.toml (tuned), tuning.md, tuning.html, PNGs."),
    controller: str = typer.Option("dob", "--controller", "-c", metavar="NAME", help=CONTROLLER_HELP),
    scenario: str = typer.Option("duty", "--scenario", "-s", metavar="NAME|FILE", help="Scenario the gains are "
                                 "verified on: " + SCENARIO_HELP + " On the duty the ranges the guarantees hold over "
                                 "are the joint's own (payload range x radius^2, its contact), unless [controller] "
                                 "sets tuning_* fields."),
    as_json: bool = typer.Option(False, "--json", help="Print the result as one JSON object on stdout."),
    iterations: int = typer.Option(30, "--iterations", min=1, max=500, metavar="N", help="Generations of the "
                                   "differential evolution, 1 to 500 (fewer: faster, the result is still checked "
                                   "against every constraint)."),
) -> None:
    """Tune the controller's gains on the sampled-data loop over the spec's load range; check them on the scenario."""
    _check_out(out)
    from sea_design.control import CONTROLLERS

    if controller not in CONTROLLERS:
        _fail_input(f"--controller: expected one of {', '.join(CONTROLLERS)}, got {controller!r}")
    loaded, ev = _evaluate(spec)
    from sea_design.design.tuning import tune as run_tuning, tuning_levers
    from sea_design.design.tuning_report import write_report
    from sea_design.files import atomic_folder
    from sea_design.spec import SpecError
    from sea_design.spec.scenario import load_scenario

    try:
        sc = scenario if scenario == "duty" else load_scenario(scenario)
        result = run_tuning(loaded, ev, controller, scenario=sc, maxiter=iterations)
    except SpecError as err:
        _fail_input(str(err))
    with atomic_folder(out) as tmp:
        names = write_report(result, tmp, spec.read_text(encoding="utf-8"))
    payload = result.to_dict()
    if as_json:
        typer.echo(json.dumps(payload, indent=2, allow_nan=False))
    else:
        typer.echo(f"sea tune: {loaded.name}, controller {controller}: "
                   + ("constraints met" if result.met else "constraints NOT met"))
        r = result.range
        typer.echo(f"  scenario {result.search['scenario']}; stable over m_e {r.inertia[0]:.4g}..{r.inertia[1]:.4g} "
                   f"kg*m^2; phase margin >= {r.phase_margin:g} deg over m_e {r.margin_inertia[0]:.4g}.."
                   f"{r.margin_inertia[1]:.4g} kg*m^2; contacts free"
                   + (f" and {r.contact_stiffness[0]:.4g}..{r.contact_stiffness[1]:.4g} N*m/rad"
                      if r.contact_stiffness[1] > 0 else " only") + f"; error band {r.error_band:.4g} N*m")
        for what, source in r.sources.items():
            typer.echo(f"    {what}: {source}")
        for name, value in payload["gains"].items():
            typer.echo(f"  {name:<22s} {result.before.parameters[name]:>10.4g} -> {value:.4g}")
        for c in result.after.constraints:
            op = ("≥" if c.kind == ">=" else "≤") if c.ok else ("<" if c.kind == ">=" else ">")
            unit = "" if c.unit == "1" else f" {c.unit}"
            typer.echo(f"  {'pass' if c.ok else 'FAIL'} {c.id}: {c.value:.5g} {op} {c.bound:.5g}{unit}")
        typer.echo(f"  wrote {out}/" + ", ".join(names))
    if not result.met:
        for c in result.binding:
            typer.echo(f"binding: {c.id}: {c.value:.4g} vs bound {c.bound:.4g} {c.unit} ({c.text})", err=True)
        for lever in tuning_levers(result):
            typer.echo(f"lever: {lever}", err=True)
    raise typer.Exit(code=0 if result.met else 1)


DATASHEET_CONTROLLER = "Controller whose loop the bandwidth, impedance and Z-width are read from: dob | p | pi | pi2."
CAD_MASS = "Build the parts for the mass (a few seconds); --no-cad leaves the mass out, with the reason."


def _require_browser(pdf: bool) -> None:
    if pdf:  # before anything is computed: a missing browser would otherwise fail at the very end
        from sea_design.report.browser import BrowserMissing, require_chromium

        try:
            require_chromium()
        except BrowserMissing as err:
            _fail_input(str(err))


@app.command(cls=_Command, short_help="The module's datasheet: envelope, torques, bandwidth, impedance, mass.")
def datasheet(
    spec: Path = SpecArg,
    out: Path = typer.Option(..., "--out", "-o", metavar="DIR", help="Folder for datasheet.html, datasheet.json, "
                             "figures/ (and datasheet.pdf)."),
    as_json: bool = typer.Option(False, "--json", help="Print the datasheet (datasheet.json without its curves) "
                                 "as one JSON object on stdout."),
    pdf: bool = typer.Option(False, "--pdf", help="Also print datasheet.pdf (needs Debian's chromium)."),
    controller: str = typer.Option("dob", "--controller", "-c", metavar="NAME", help=DATASHEET_CONTROLLER),
    cad: bool = typer.Option(True, "--cad/--no-cad", help=CAD_MASS),
    stamp: bool = typer.Option(True, "--stamp/--no-stamp", help="Version and time in the page's footer."),
) -> None:
    """What the module can do, on one page: torque-speed envelope, peak and continuous torque, torque bandwidth,
    output impedance, renderable impedance range, resolution, losses, mass and size; exit 1 if a required
    operating point lies outside the envelope."""
    from sea_design.design.datasheet import CONTROLLERS, datasheet as build
    from sea_design.report.datasheet import write_datasheet

    if controller not in CONTROLLERS:
        _fail_input(f"--controller: expected one of {', '.join(CONTROLLERS)}, got {controller!r}")
    _require_browser(pdf)
    _check_out(out)
    loaded, ev = _evaluate(spec)
    ds = build(loaded, ev, controller, cad=cad)
    try:
        names = write_datasheet(ds, out, pdf=pdf, stamp=stamp)
    except RuntimeError as err:  # chromium failed to print: nothing was written
        _fail_input(str(err))
    if as_json:
        typer.echo(json.dumps(ds.to_dict(curves=False), indent=2, allow_nan=False))
    else:
        from sea_design.report.datasheet import datasheet_lines

        for line in datasheet_lines(ds):
            typer.echo(line)
        typer.echo(f"  wrote {out}/" + ", ".join(names))
    raise typer.Exit(code=0 if ds.inside else 1)


@app.command(cls=_Command, short_help="Modules side by side, published ones too, differences marked.")
def compare(
    specs: list[Path] = typer.Argument(..., metavar="SPEC...", help="Spec files (TOML), one column each.",
                                       show_default=False),
    out: Path = typer.Option(..., "--out", "-o", metavar="DIR", help="Folder for compare.html, compare.json, figures/."),
    published: list[str] = typer.Option([], "--published", "-p", metavar="ID", help="Add a published module as a "
                                        "column (repeatable): he2026, opensea2025 (sea_design/spec/catalogues/"
                                        "published.toml)."),
    as_json: bool = typer.Option(False, "--json", help="Print the comparison as one JSON object on stdout."),
    controller: str = typer.Option("dob", "--controller", "-c", metavar="NAME", help=DATASHEET_CONTROLLER),
    cad: bool = typer.Option(True, "--cad/--no-cad", help=CAD_MASS),
    stamp: bool = typer.Option(True, "--stamp/--no-stamp", help="Version and time in the page's footer."),
) -> None:
    """Modules side by side: every datasheet figure and every check's margin, differences marked, the torque-speed
    envelopes overlaid; exit 1 if a spec's required operating point lies outside its envelope."""
    from sea_design.design.compare import compare as build_comparison
    from sea_design.design.datasheet import CONTROLLERS, datasheet as build
    from sea_design.report.datasheet import write_compare
    from sea_design.spec import SpecError
    from sea_design.spec.published import load_published

    if controller not in CONTROLLERS:
        _fail_input(f"--controller: expected one of {', '.join(CONTROLLERS)}, got {controller!r}")
    if len(specs) + len(published) < 2:
        _fail_input("sea compare needs at least two columns: two specs, or a spec and --published ID")
    _check_out(out)
    try:
        modules = [load_published().get(p) for p in published]
    except SpecError as err:
        _fail_input(str(err))
    evaluated = _evaluate_all(specs)
    cmp = build_comparison([build(s, ev, controller, cad=cad) for s, ev in evaluated], modules)
    names = write_compare(cmp, out, stamp=stamp)
    if as_json:
        typer.echo(json.dumps(cmp.to_dict(), indent=2, allow_nan=False))
    else:
        from sea_design.report.datasheet import compare_lines

        for line in compare_lines(cmp):
            typer.echo(line)
        typer.echo(f"  wrote {out}/" + ", ".join(names))
    raise typer.Exit(code=0 if cmp.inside else 1)


def _evaluate_all(paths: list[Path]):
    """Load and evaluate every spec; each one that fails is reported with its own error, then exit 2."""
    from sea_design.geometry.pipeline import evaluate
    from sea_design.spec import SpecError, load_spec
    from sea_design.spec.units import UnitError

    done, errors = [], []
    for path in paths:
        try:
            loaded = load_spec(path)
            done.append((loaded, evaluate(loaded)))
        except (SpecError, UnitError) as err:
            errors += [line if line.startswith(str(path)) else f"{path}: {line}" for line in str(err).splitlines()]
    if errors:
        _fail_input("\n".join(errors))
    return done


@app.command(cls=_Command, short_help="JSON Schema of the spec, scenario, requirements or arm format.")
def schema(
    scenario: bool = typer.Option(False, "--scenario", help="The scenario format (sea simulate --scenario FILE) "
                                  "instead of the spec's."),
    requirements: bool = typer.Option(False, "--requirements", help="The requirements file format (sea design "
                                      "REQUIREMENTS) instead of the spec's."),
    arm_file: bool = typer.Option(False, "--arm", help="The arm file format (sea arm ARM) instead of the spec's."),
) -> None:
    """Print the JSON Schema of the spec format, or of the scenario, requirements or arm file format (for editor
    completion); each quantity field says its unit (x-unit), its SI unit (x-si-unit) and its range (x-range)."""
    if scenario + requirements + arm_file > 1:
        _fail_input("--scenario, --requirements and --arm: give one of them (or none, for the spec format)")
    if arm_file:
        from sea_design.spec.arm import arm_json_schema

        typer.echo(json.dumps(arm_json_schema(), indent=2))
    elif scenario:
        from sea_design.spec.scenario import scenario_json_schema

        typer.echo(json.dumps(scenario_json_schema(), indent=2))
    elif requirements:
        from sea_design.design.request_format import requirements_json_schema

        typer.echo(json.dumps(requirements_json_schema(), indent=2))
    else:
        from sea_design.spec import spec_json_schema

        typer.echo(json.dumps(spec_json_schema(), indent=2))


def main() -> None:  # pragma: no cover - console entry
    app()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
