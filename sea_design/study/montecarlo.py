"""The Monte Carlo engine of `sea study`: tolerances -> sampled designs in seeded chunks -> checks (and simulation).

Study layer. The samples are cut into fixed-size chunks, each drawn from its own
``SeedSequence(seed, spawn_key=(chunk,))``, so a chunk's numbers depend only on the seed and its
index: the same ``--seed`` gives identical results in-process, on a local Dask cluster and on a
remote one, whatever the number of workers.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np

from sea_design.calc.checks import evaluate
from sea_design.calc.results import allowances
from sea_design.spec.errors import SpecError
from sea_design.spec.model import Spec
from sea_design.spec.scenario import Scenario
from sea_design.spec.tolerances import ToleranceSet, draw_values, nominal_value
from sea_design.study.evaluator import (
    VALID_ID,
    evaluate_batch,
    nominal_layout,
    with_allowances,
)

#: Designs per chunk: the unit of work and of seeding. It follows the number of samples, never the
#: number of workers: about 64 chunks, between CHUNK_MIN and CHUNK_MAX designs each.
CHUNK_MIN, CHUNK_MAX, CHUNKS_TARGET = 50, 5000, 64


#: A local cluster's worker runs one chunk at a time on its own core: the compiled batch kernels (numba
#: prange, which in-process spread over every core) keep to one thread there instead of oversubscribing.
WORKER_ENV = {"NUMBA_NUM_THREADS": "1"}


def chunk_size(samples: int) -> int:
    """Designs per chunk for a study of this many samples (the same on every scheduler)."""
    return int(min(CHUNK_MAX, max(CHUNK_MIN, math.ceil(samples / CHUNKS_TARGET))))


@dataclass(frozen=True)
class Input:
    """A toleranced input resolved against the spec: nominal value and SI width."""

    path: str
    dist: str
    nominal: float
    scale: float = 0.0
    values: tuple[float, ...] = ()
    source: str = ""
    assumption: bool = False

    def draw(self, rng: np.random.Generator, m: int) -> np.ndarray:
        return draw_values(self.dist, self.nominal, self.scale, self.values, rng, m)


@dataclass(frozen=True)
class StudyProblem:
    """Everything a worker needs for any chunk (picklable; sent once to a cluster)."""

    spec: Spec
    inputs: tuple[Input, ...]
    samples: int
    seed: int
    layout: tuple
    scenario: Scenario | None = None  # set: simulate each sample in it
    chunk: int = CHUNK_MIN
    engine: str = "auto"
    exclude: tuple[str, ...] = ()
    skipped: tuple[str, ...] = ()
    #: (check id, SI allowance): designed play the build may use up, from the nominal spec's checks
    allowances: tuple[tuple[str, float], ...] = ()

    @property
    def chunks(self) -> int:
        return math.ceil(self.samples / self.chunk)

    @property
    def names(self) -> list[str]:
        return [i.path for i in self.inputs]


def make_problem(spec: Spec, tolerances: ToleranceSet, samples: int, seed: int = 0,
                 scenario: Scenario | None = None, chunk: int | None = None, engine: str = "auto") -> StudyProblem:
    """Resolve the tolerances against the spec (and the scenario, when simulating)."""
    if samples < 1:
        raise SpecError(f"--samples: expected at least 1, got {samples}")
    inputs, skipped = [], []
    for t in tolerances.active(simulate=scenario is not None):
        try:
            nominal = nominal_value(t.path, spec, scenario)
        except SpecError:
            skipped.append(t.path)  # e.g. a contact tolerance and a scenario without contact
            continue
        inputs.append(Input(t.path, t.dist, nominal, t.scale(nominal) if t.dist != "choice" else 0.0, t.values,
                            t.source, t.assumption))
    ev = evaluate(spec)  # the batch's columns and the checks' allowances, from one evaluation
    return StudyProblem(spec, tuple(inputs), int(samples), int(seed), tuple(nominal_layout(spec, ev)), scenario,
                        int(chunk or chunk_size(samples)), engine, tuple(tolerances.exclude), tuple(skipped),
                        allowances(ev.checks))


def draw_chunk(problem: StudyProblem, index: int) -> dict[str, np.ndarray]:
    """The sampled inputs of one chunk, by path (in the problem's input order)."""
    start = index * problem.chunk
    m = min(problem.chunk, problem.samples - start)
    rng = np.random.default_rng(np.random.SeedSequence(problem.seed, spawn_key=(index,)))
    return {i.path: i.draw(rng, m) for i in problem.inputs}


def run_chunk(problem: StudyProblem, index: int) -> dict:
    """Evaluate (and simulate) one chunk; plain arrays out, so a Dask worker can send them back."""
    samples = draw_chunk(problem, index)
    spec_samples = {p: a for p, a in samples.items() if not p.startswith("scenario.")}
    if not spec_samples:  # no spec input varies: every design is the nominal one
        m = len(next(iter(samples.values()))) if samples else min(problem.chunk, problem.samples - index * problem.chunk)
        spec_samples = {"motor.rated_torque": np.full(m, problem.spec.motor.rated_torque)}
    res = with_allowances(evaluate_batch(problem.spec, spec_samples, problem.layout, problem.engine),
                          problem.allowances)
    out = {"index": index, "inputs": np.column_stack([samples[n] for n in problem.names]) if problem.names
           else np.zeros((res.n, 0)),
           "value": res.value, "bound": res.bound, "ok": res.ok, "derived": res.derived, "valid": res.valid,
           "errors": {index * problem.chunk + k: v for k, v in res.errors.items()}}
    if problem.scenario is not None:
        from sea_design.study.simulated import MissingDerived, simulate_batch

        try:
            out["sim"] = simulate_batch(problem.spec, samples, res, problem.scenario)
        except MissingDerived:  # the batched calculators skip a figure the simulator reads: the loop has it
            loop = evaluate_batch(problem.spec, spec_samples, problem.layout, "loop")
            out["sim"] = simulate_batch(problem.spec, samples, loop, problem.scenario)
    return out


# ----------------------------------------------------------------------------- running


@dataclass
class StudyRun:
    """The concatenated chunks of a study."""

    problem: StudyProblem
    inputs: np.ndarray
    value: np.ndarray
    bound: np.ndarray
    ok: np.ndarray
    derived: np.ndarray
    valid: np.ndarray
    sim: dict[str, np.ndarray] = field(default_factory=dict)
    errors: dict[int, str] = field(default_factory=dict)
    scheduler: str = "in-process"
    workers: int = 1
    seconds: float = 0.0


def _concat(problem: StudyProblem, parts: list[dict]) -> StudyRun:
    parts = sorted(parts, key=lambda p: p["index"])
    cat = {k: np.concatenate([p[k] for p in parts]) for k in ("inputs", "value", "bound", "ok", "derived", "valid")}
    sim = {}
    if problem.scenario is not None:
        sim = {k: np.concatenate([p["sim"][k] for p in parts]) for k in parts[0]["sim"]}
    errors = {k: v for p in parts for k, v in p["errors"].items()}
    return StudyRun(problem, sim=sim, errors=errors, **cat)


def run_study(problem: StudyProblem, scheduler=None, progress: bool = True) -> StudyRun:
    """Run every chunk: in-process (``scheduler=None``), on a new ``LocalCluster`` ('local'),
    on an existing cluster ('tcp://HOST:PORT'), or with a ``distributed.Client`` given.
    """
    import time

    t0 = time.perf_counter()
    if scheduler is None:
        parts = []
        with _progress(problem.chunks, progress, "in-process") as advance:
            for i in range(problem.chunks):
                parts.append(run_chunk(problem, i))
                advance()
        run, name, workers = _concat(problem, parts), "in-process", 1
    else:
        run, name, workers = _run_dask(problem, scheduler, progress)
    run.scheduler, run.workers, run.seconds = name, workers, time.perf_counter() - t0
    return run


def _run_dask(problem: StudyProblem, scheduler, progress: bool):
    from distributed import Client, as_completed

    owned = []
    if isinstance(scheduler, Client):
        client, name = scheduler, f"dask {scheduler.scheduler.address}"
    elif scheduler == "local":
        from distributed import LocalCluster

        cluster = LocalCluster(n_workers=os.cpu_count() or 1, threads_per_worker=1, processes=True,
                               dashboard_address=None, env=WORKER_ENV)
        client = Client(cluster)
        owned, name = [client, cluster], f"dask LocalCluster ({os.cpu_count()} workers)"
    else:
        client = connect(scheduler)
        owned, name = [client], f"dask {scheduler}"
    try:
        workers = len(client.scheduler_info().get("workers", {})) or 1
        shared = client.scatter(problem, broadcast=True)
        futures = [client.submit(run_chunk, shared, i, pure=False) for i in range(problem.chunks)]
        with _progress(problem.chunks, progress, name) as advance:
            for _ in as_completed(futures):
                advance()
        parts = client.gather(futures)
    finally:
        for obj in owned:
            obj.close()
    return _concat(problem, parts), name, workers


def connect(address: str):
    """A Client on an existing scheduler; SpecError (exit 2) if it cannot be reached."""
    from distributed import Client

    if not str(address).startswith(("tcp://", "tls://", "ws://", "wss://", "inproc://")):
        raise SpecError(f"--scheduler: expected 'local' or an address like tcp://HOST:8786, got {address!r}")
    try:
        return Client(address, timeout="10s")
    except (OSError, TimeoutError) as err:
        raise SpecError(f"--scheduler: cannot reach the Dask scheduler at {address}: {err}") from None


class _progress:
    """A rich progress bar on stderr (nothing when disabled)."""

    def __init__(self, total: int, enabled: bool, what: str):
        self.total, self.enabled, self.what = total, enabled, what

    def __enter__(self):
        if not self.enabled:
            return lambda: None
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self.bar = Progress("[progress.description]{task.description}", BarColumn(), MofNCompleteColumn(),
                            TimeElapsedColumn(), TimeRemainingColumn(), console=Console(stderr=True), transient=False)
        self.bar.start()
        task = self.bar.add_task(f"chunks ({self.what})", total=self.total)
        return lambda: self.bar.advance(task)

    def __exit__(self, *exc):
        if self.enabled:
            self.bar.stop()
        return False


__all__ = [
    "VALID_ID",
    "Input",
    "StudyProblem",
    "StudyRun",
    "chunk_size",
    "draw_chunk",
    "make_problem",
    "run_chunk",
    "run_study",
]
