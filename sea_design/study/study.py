"""`sea study` end to end: spec + tolerances -> Monte Carlo run -> summary, samples table and figures in a folder.

Study layer; the CLI calls :func:`study` and prints what it returns.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from sea_design.files import atomic_folder
from sea_design.files import json_safe as json_clean
from sea_design.spec.load import spec_hash
from sea_design.spec.model import Spec
from sea_design.spec.scenario import load_scenario
from sea_design.spec.tolerances import load_tolerances
from sea_design.study.analysis import details, margins, passes, summarise
from sea_design.study.montecarlo import StudyRun, make_problem, run_study
from sea_design.study.stats import drivers

#: Checks shown in the sensitivity map besides the failing ones (those with the least margin at 5 %).
CLOSEST = 4


def study(spec: Spec, samples: int, tolerances=None, simulate: bool = False, seed: int = 0, scheduler=None,
          out: Path | None = None, progress: bool = True, scenario: str = "paper", engine: str = "auto") -> dict:
    """Run a tolerance study; write its folder if ``out``; return {'summary', 'details', 'run'}."""
    ts = tolerances if hasattr(tolerances, "active") else load_tolerances(tolerances)
    sc = load_scenario(scenario) if simulate else None
    problem = make_problem(spec, ts, samples, seed, sc, engine=engine)
    run = run_study(problem, scheduler, progress)
    summary, more = summarise(run), details(run)
    if out is not None:
        more["files"] = write_study(run, summary, more, Path(out))
    return {"summary": summary, "details": more, "run": run}


def write_study(run: StudyRun, summary: dict, more: dict, out: Path) -> list[str]:
    """summary.json, samples.csv (or .parquet with pyarrow), histograms.png, sensitivity.png; returns the names."""
    from sea_design.study import plots

    with atomic_folder(out, last=("summary.json",)) as tmp:
        name = write_samples(run, tmp)
        plots.histograms(_histogram_columns(run), f"{run.problem.spec.name}: {len(run.valid)} samples, "
                         f"yield {summary['yield']:.4f}", tmp / "histograms.png")
        inputs, checks, share, rho = sensitivity_table(run)
        plots.sensitivity_map(inputs, checks, share, rho, f"{run.problem.spec.name}: drivers of the check margins",
                              tmp / "sensitivity.png")
        files = [name, "histograms.png", "sensitivity.png", "summary.json"]
        payload = {**summary, **more, "files": files, "spec_hash": spec_hash(run.problem.spec)}
        (tmp / "summary.json").write_text(json.dumps(json_clean(payload), indent=2, allow_nan=False) + "\n")
    return files


def sample_table(run: StudyRun) -> tuple[list[str], np.ndarray]:
    """Column names and the (N, K) table of the samples: inputs, verdicts, check values, derived, simulated."""
    check_ids, _, derived_ids = run.problem.layout
    cols = [np.arange(len(run.valid), dtype=float)[:, None], run.inputs, run.valid[:, None].astype(float),
            passes(run)[:, None].astype(float), run.value, run.ok.astype(float)]
    names = ["sample", *run.problem.names, "valid", "pass", *[f"check:{c}" for c in check_ids],
             *[f"ok:{c}" for c in check_ids]]
    varying = [j for j in range(len(check_ids)) if np.nanmax(run.bound[:, j], initial=-np.inf)
               != np.nanmin(run.bound[:, j], initial=np.inf)]
    cols.append(run.bound[:, varying])
    names += [f"bound:{check_ids[j]}" for j in varying]
    cols.append(run.derived)
    names += list(derived_ids)
    for k, v in run.sim.items():
        cols.append(v[:, None])
        names.append(k)
    return names, np.hstack(cols)


def write_samples(run: StudyRun, folder: Path) -> str:
    """samples.parquet if pyarrow is installed, else samples.csv; returns the file name."""
    names, table = sample_table(run)
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        header = ",".join(names)
        np.savetxt(folder / "samples.csv", table, delimiter=",", header=header, comments="", fmt="%.10g")
        return "samples.csv"
    pq.write_table(pa.table({n: table[:, k] for k, n in enumerate(names)}), folder / "samples.parquet")
    return "samples.parquet"


def _histogram_columns(run: StudyRun):
    check_ids, _, derived_ids = run.problem.layout
    v = run.valid
    cols = [(f"check {c}", run.value[v, j], float(np.nanmedian(run.bound[v, j])) if v.any() else None)
            for j, c in enumerate(check_ids) if np.any(~run.ok[v, j])]
    cols += [(k, x, None) for k, x in run.sim.items() if k != "sim.stable"]
    spread = []
    for j, d in enumerate(derived_ids):
        x = run.derived[v, j]
        x = x[np.isfinite(x)]
        if x.size > 1 and np.mean(x) != 0 and np.std(x) > 0:
            spread.append((np.std(x) / abs(np.mean(x)), d, run.derived[v, j]))
    spread.sort(key=lambda t: -t[0])
    cols += [(d, x, None) for _, d, x in spread]
    return cols


def sensitivity_table(run: StudyRun):
    """(inputs, checks, share (I, C), rho (I, C)) for the failing checks and the closest-to-failing ones."""
    check_ids = run.problem.layout[0]
    names, v = run.problem.names, run.valid
    m = margins(run)
    failing = [j for j in range(len(check_ids)) if np.any(~run.ok[v, j])]
    p05 = [(_p05(m[v, j]), j) for j in range(len(check_ids)) if j not in failing]
    chosen = failing + [j for _, j in sorted(p05)[:max(0, CLOSEST - len(failing))]]
    share = np.zeros((len(names), len(chosen)))
    rho = np.zeros_like(share)
    for k, j in enumerate(chosen):
        for name, s, r in drivers(names, run.inputs[v], m[v, j]) if names else []:
            i = names.index(name)
            share[i, k], rho[i, k] = s, r
    return names, [check_ids[j] for j in chosen], share, rho


def _p05(x: np.ndarray) -> float:
    x = x[~np.isnan(x)]
    with np.errstate(invalid="ignore"):  # infinite margins: the point between two of them is inf - inf
        return float(np.percentile(x, 5)) if x.size else np.inf

