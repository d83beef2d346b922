"""Benchmarks of `sea study`: sampled designs per second in-process (the evaluate loop, and calc.batch where
present), simulated samples per second, a LocalCluster of 1 vs 2 workers, and the scheduler's overhead.

    python benchmarks/bench_study.py            # the figures in benchmarks/README.md
    python benchmarks/bench_study.py --full     # 1,000,000 samples with calc.batch, 100,000 with --simulate

SEA_BATCH_FROM=PATH/calc/batch.py loads a batched-calculator module from another checkout (before it is
merged) as sea_design.calc.batch. The machine is shared: compare ratios within one run.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import time

from sea_design.spec import load_scenario, load_spec, reference_spec_path
from sea_design.spec.tolerances import load_tolerances


def _inject_batch() -> None:
    path = os.environ.get("SEA_BATCH_FROM")
    if path:
        spec = importlib.util.spec_from_file_location("sea_design.calc.batch", path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules["sea_design.calc.batch"] = mod
        spec.loader.exec_module(mod)


def _run(spec, n, engine="auto", scheduler=None, scenario=None, seed=1):
    from sea_design.study.montecarlo import make_problem, run_study

    p = make_problem(spec, load_tolerances(), n, seed=seed, engine=engine, scenario=scenario)
    t, cpu = time.perf_counter(), time.process_time()
    run = run_study(p, scheduler, progress=False)
    _CPU["last"] = time.process_time() - cpu  # this process's CPU (every thread; not a cluster's workers)
    return time.perf_counter() - t, run


_CPU: dict[str, float] = {}


def _line(what: str, n: int, seconds: float, checks: int) -> None:
    cpu = f"  (CPU {_CPU['last']:.1f} s)" if "in-process" in what and "last" in _CPU else ""
    print(f"{what:58s} {n:>9d} samples {seconds:8.2f} s  {n / seconds:10.0f} samples/s  "
          f"{n * checks / seconds:12.0f} checks/s{cpu}", flush=True)


def _cluster(workers: int):
    from distributed import Client, LocalCluster

    t = time.perf_counter()
    from sea_design.study.montecarlo import WORKER_ENV

    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                           env=WORKER_ENV)
    client = Client(cluster)
    client.run(lambda: __import__("sea_design.study.montecarlo"))  # warm the workers' imports
    client.run(_inject_batch)  # SEA_BATCH_FROM reaches the workers too
    return cluster, client, time.perf_counter() - t


def _overhead(spec) -> None:
    """LocalCluster start, sending the problem to the workers, and a chunk's round trip with no work in it."""
    from distributed import wait

    from sea_design.study.montecarlo import make_problem

    cluster, client, start = _cluster(2)
    try:
        p = make_problem(spec, load_tolerances(), 1000, seed=1)
        t = time.perf_counter()
        shared = client.scatter(p, broadcast=True)
        scatter = time.perf_counter() - t
        t = time.perf_counter()
        wait([client.submit(len, shared.result().names, pure=False) for _ in range(200)])
        trip = (time.perf_counter() - t) / 200
    finally:
        client.close()
        cluster.close()
    print(f"scheduler overhead: LocalCluster(2) start {start:.2f} s, problem sent to the workers {scatter * 1e3:.0f} ms, "
          f"a chunk's round trip with no work {trip * 1e3:.2f} ms")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--full", action="store_true",
                    help="also 1,000,000 samples with calc.batch; 100,000 (not 10,000) with --simulate")
    ap.add_argument("--part", choices=("all", "inprocess", "cluster"), default="all")
    ap.add_argument("--loop", type=int, default=50, help="samples through the evaluate loop (about 0.1 to 0.3 s each)")
    ap.add_argument("--cluster-samples", type=int, default=200_000, help="samples on the 1- and 2-worker clusters")
    args = ap.parse_args()
    _inject_batch()
    from sea_design.study.evaluator import batched_calculators, nominal_layout

    spec = load_spec(reference_spec_path())
    checks = len(nominal_layout(spec)[0])
    print(f"reference spec, default tolerances, {checks} checks per sample, {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.1f}")
    _run(spec, 20, "loop")  # warm imports
    has_batch = batched_calculators() is not None
    if args.part != "cluster":
        _inprocess(spec, checks, has_batch, args.full, args.loop)
    if args.part != "inprocess":
        _clusters(spec, checks, has_batch, args.cluster_samples, args.loop)
        _overhead(spec)


def _inprocess(spec, checks: int, has_batch: bool, full: bool, loop: int) -> None:
    s, _ = _run(spec, loop, "loop")
    _line("in-process, evaluate loop", loop, s, checks)
    if has_batch:
        _run(spec, 2000, "auto")
        for n in ([100_000, 1_000_000] if full else [100_000]):
            s, _ = _run(spec, n, "auto")
            _line("in-process, calc.batch", n, s, checks)
    else:
        print("calc.batch not importable: batched figures skipped")
    _run(spec, 200, "auto", scenario=load_scenario("paper"))  # the simulator's kernel loaded
    n = 100_000 if full else 10_000
    s, _ = _run(spec, n, "auto", scenario=load_scenario("paper"))
    print(f"{'in-process, --simulate (paper, dob), calculators + simulator':58s} {n:>9d} samples {s:8.2f} s  "
          f"{n / s:10.1f} samples/s  (CPU {_CPU['last']:.1f} s)")


def _clusters(spec, checks: int, has_batch: bool, samples: int, loop: int) -> None:
    for engine, n in (("loop", 2 * loop), *((("auto", samples),) if has_batch else ())):
        times = {}
        for w in (1, 2):
            cluster, client, start = _cluster(w)
            try:
                times[w], _ = _run(spec, n, engine, client)
            finally:
                client.close()
                cluster.close()
            _line(f"LocalCluster {w} worker(s), {engine} (start {start:.1f} s not included)", n, times[w], checks)
        print(f"{'  speedup 2 vs 1 worker':58s} {times[1] / times[2]:.2f}x")


if __name__ == "__main__":
    main()
