"""Mutation testing of the calculators, the controller laws and the plant, with cosmic-ray.

    .venv/bin/python mutation/run.py                       # every module in mutation/config.toml
    .venv/bin/python mutation/run.py calc/gears.py         # one module
    .venv/bin/python mutation/run.py --sample 60 --seed 1  # a seeded sample of each module's mutants
    .venv/bin/python mutation/run.py calc/layout.py --recheck  # the last run's survivors against today's tests

Each module is mutated in a copy of the repository (cosmic-ray edits the file it mutates in place), so the
working tree is never touched; the copy is imported through PYTHONPATH ahead of the editable install. A
mutant is killed when its module's fast tests fail (or time out). The mutants listed in
mutation/equivalent.toml are left out of the score, each with the reason it is equivalent. Results go to
mutation/results/<module>.json and a table on stdout: killed, survived, equivalent, score.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
HERE = ROOT / "mutation"
COPIED = ("sea_design", "tests", "specs", "pyproject.toml")


def load_config() -> dict:
    return tomllib.loads((HERE / "config.toml").read_text(encoding="utf-8"))


def equivalents() -> list[dict]:
    path = HERE / "equivalent.toml"
    return tomllib.loads(path.read_text(encoding="utf-8")).get("mutant", []) if path.exists() else []


def _copy_tree(dest: Path) -> None:
    for name in COPIED:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc", ".hypothesis"))
        else:
            shutil.copy2(src, dest / name)


def _cosmic_ray_config(module: str, tests: list[str], exclude: list[str], timeout: float) -> str:
    def q(s: str) -> str:
        return json.dumps(s)  # a TOML basic string

    command = f"{sys.executable} -m pytest -x -q -p no:cacheprovider --no-header -o addopts=--doctest-modules " \
              + " ".join(tests)
    return "\n".join([
        "[cosmic-ray]", f"module-path = {q('sea_design/' + module)}", f"timeout = {timeout}",
        "excluded-modules = []", f"test-command = {q(command)}", "",
        "[cosmic-ray.distributor]", 'name = "local"', "",
        "[cosmic-ray.filters.operators-filter]", "exclude-operators = [" + ", ".join(q(e) for e in exclude) + "]", ""])


def mutant_line(work_dir: Path, item) -> str:
    """The source line a mutant changes (its first line), stripped: how equivalent.toml names it."""
    m = item.mutations[0]
    lines = (work_dir / m.module_path).read_text(encoding="utf-8").splitlines()
    return lines[m.start_pos[0] - 1].strip()


def is_equivalent(module: str, operator: str, line: str, occurrence_on_line: int, listed: list[dict]):
    for e in listed:
        if e["module"] == module and e["operator"] == operator and e["line"] == line and \
                e.get("index", 0) == occurrence_on_line:
            return e["reason"]
    return None


def run_module(module: str, cfg: dict, sample: int | None, seed: int, keep: bool = False) -> dict:
    from cosmic_ray.work_db import WorkDB, use_db
    from cosmic_ray.work_item import TestOutcome, WorkerOutcome, WorkResult

    spec = cfg["module"][module]
    timeout = float(spec.get("timeout", cfg["defaults"]["timeout"]))
    work = Path(tempfile.mkdtemp(prefix="sea-mutation-"))
    try:
        _copy_tree(work)
        (work / "cr.toml").write_text(_cosmic_ray_config(module, spec["tests"], cfg["operators"]["exclude"], timeout))
        env = dict(os.environ, PYTHONPATH=str(work), **spec.get("env", {}))
        cr = [sys.executable, "-m", "cosmic_ray.cli"]
        command = tomllib.loads((work / "cr.toml").read_text())["cosmic-ray"]["test-command"]
        base = subprocess.run(command.split(), cwd=work, env=env, capture_output=True, text=True)
        if base.returncode != 0:  # the unmutated module must pass, or every mutant would count as killed
            raise SystemExit(f"error: {module}'s tests fail before any mutation:\n{base.stdout[-3000:]}")
        subprocess.run([*cr, "init", "cr.toml", "session.sqlite"], cwd=work, env=env, check=True)
        subprocess.run([sys.executable, "-m", "cosmic_ray.tools.filters.operators_filter", "session.sqlite",
                        "cr.toml"], cwd=work, env=env, check=True)
        with use_db(str(work / "session.sqlite"), WorkDB.Mode.open) as db:
            # In source order (a job id is a random uuid): the same seed draws the same mutants on every run.
            pending = sorted(db.pending_work_items, key=lambda w: (str(w.mutations[0].module_path),
                                                                   w.mutations[0].start_pos,
                                                                   w.mutations[0].operator_name,
                                                                   w.mutations[0].occurrence))
            if sample is not None and sample < len(pending):
                chosen = {w.job_id for w in random.Random(seed).sample(pending, sample)}
                db.set_multiple_results([w.job_id for w in pending if w.job_id not in chosen],
                                        WorkResult(worker_outcome=WorkerOutcome.SKIPPED))
        subprocess.run([*cr, "exec", "cr.toml", "session.sqlite"], cwd=work, env=env, check=True)
        listed = equivalents()
        rows = []
        with use_db(str(work / "session.sqlite"), WorkDB.Mode.open) as db:
            # A mutant's index among those of its operator on its line, over every mutant (sampled or not).
            index, seen = {}, {}
            for w in sorted(db.work_items, key=lambda w: (w.mutations[0].start_pos, w.mutations[0].occurrence)):
                k = (w.mutations[0].operator_name, mutant_line(work, w))
                seen[k] = seen.get(k, -1) + 1
                index[w.job_id] = seen[k]
            done = [(w, r) for w, r in db.completed_work_items if r.worker_outcome != WorkerOutcome.SKIPPED]
            for w, r in sorted(done, key=lambda wr: wr[0].mutations[0].start_pos):
                m = w.mutations[0]
                line = mutant_line(work, w)
                killed = r.test_outcome == TestOutcome.KILLED or r.worker_outcome == WorkerOutcome.ABNORMAL
                reason = None if killed else is_equivalent(module, m.operator_name, line, index[w.job_id], listed)
                rows.append({"job": w.job_id, "operator": m.operator_name, "line_no": m.start_pos[0], "line": line,
                             "index": index[w.job_id], "killed": bool(killed), "equivalent": reason,
                             "diff": (r.diff or "").strip()})
        survived = [x for x in rows if not x["killed"] and not x["equivalent"]]
        equiv = [x for x in rows if x["equivalent"]]
        killed = sum(x["killed"] for x in rows)
        scored = len(rows) - len(equiv)
        out = {"module": module, "tests": spec["tests"], "sample": sample, "seed": seed, "mutants": len(rows),
               "killed": killed, "equivalent": len(equiv), "survived": len(survived),
               "score": killed / scored if scored else None, "survivors": survived, "equivalents": equiv}
        return out
    finally:
        if not keep:
            shutil.rmtree(work, ignore_errors=True)


def recheck_module(module: str, cfg: dict) -> list[dict]:
    """Re-run the survivors of mutation/results/<module>.json (each applied with ``patch``) against the module's
    tests as mutation/config.toml lists them now: which a new test kills. Returns the survivors, each with
    ``killed`` and ``equivalent`` (its reason in mutation/equivalent.toml, or None) brought up to date."""
    spec = cfg["module"][module]
    path = HERE / "results" / f"{re.sub(r'[/.]', '_', module)}.json"
    res = json.loads(path.read_text(encoding="utf-8"))
    work = Path(tempfile.mkdtemp(prefix="sea-mutation-"))
    try:
        _copy_tree(work)
        env = dict(os.environ, PYTHONPATH=str(work), **spec.get("env", {}))
        command = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "--no-header",
                   "-o", "addopts=--doctest-modules", *spec["tests"]]
        listed, out = equivalents(), []
        for s in res["survivors"]:
            diff = s["diff"].split("\n", 1)[1] + "\n"  # after cosmic-ray's "--- mutation diff ---" line
            subprocess.run(["patch", "-p1", "-s"], input=diff, text=True, cwd=work, check=True)
            try:
                r = subprocess.run(command, cwd=work, env=env, capture_output=True, text=True,
                                   timeout=float(spec.get("timeout", cfg["defaults"]["timeout"])))
                killed = r.returncode != 0
            except subprocess.TimeoutExpired:
                killed = True
            subprocess.run(["patch", "-p1", "-s", "-R"], input=diff, text=True, cwd=work, check=True)
            reason = is_equivalent(module, s["operator"], s["line"], s["index"], listed)
            out.append({**s, "killed": killed, "equivalent": None if killed else reason})
        return out
    finally:
        shutil.rmtree(work, ignore_errors=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("modules", nargs="*", help="modules under sea_design/ (default: every one in config.toml)")
    ap.add_argument("--sample", type=int, default=None, help="mutants drawn per module (default: all)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--keep", action="store_true", help="keep the work folder (for cr-report)")
    ap.add_argument("--recheck", action="store_true",
                    help="re-run the survivors of each module's last results against its tests now")
    args = ap.parse_args(argv)
    cfg = load_config()
    modules = args.modules or list(cfg["module"])
    unknown = [m for m in modules if m not in cfg["module"]]
    if unknown:
        print(f"error: unknown module(s) {', '.join(unknown)}; expected some of {', '.join(cfg['module'])}",
              file=sys.stderr)
        return 2
    (HERE / "results").mkdir(exist_ok=True)
    if args.recheck:
        for m in modules:
            for s in recheck_module(m, cfg):
                verdict = "killed" if s["killed"] else ("equivalent" if s["equivalent"] else "SURVIVES")
                print(f"{m} line {s['line_no']} {s['operator']} #{s['index']}: {verdict}", flush=True)
        return 0
    print(f"{'module':28s} {'mutants':>7s} {'killed':>6s} {'equiv':>5s} {'surv':>5s} {'score':>6s}")
    for m in modules:
        res = run_module(m, cfg, args.sample, args.seed, args.keep)
        name = re.sub(r"[/.]", "_", m)
        (HERE / "results" / f"{name}.json").write_text(json.dumps(res, indent=1) + "\n", encoding="utf-8")
        score = "-" if res["score"] is None else f"{100 * res['score']:.1f}%"
        print(f"{m:28s} {res['mutants']:7d} {res['killed']:6d} {res['equivalent']:5d} {res['survived']:5d} {score:>6s}",
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
