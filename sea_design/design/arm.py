"""`sea arm`: every joint of a serial arm sized together, tip first, to a fixed point of the chain's loads.

Design layer. Each joint's requirement comes from the chain (design/arm_chain.py: Pinocchio on the
arm's URDF) with the modules already designed in it; the joint is designed by `sea design`
(design/synthesis.py) on a requirements file written for it, and its module's mass and inertia
(geometry/mass.py) go into the chain for the joints before it. Sweeps over the arm repeat until no
joint's requirement moves by more than :data:`TOLERANCE`. The print set and the tuned controller of
each designed module are made by :func:`finish_module`, in a worker process while the next joint is
designed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from sea_design.design import synthesis
from sea_design.design.arm_chain import ModuleBody, chain_loads
from sea_design.spec import SpecError
from sea_design.spec.arm import Arm, Joint, load_arm
from sea_design.spec.units import ACCELERATION, ANGLE, FORCE, INERTIA, LENGTH, MASS, TIME, format_quantity

#: A joint's requirement may move by this fraction between sweeps and count as unchanged (the fixed point).
TOLERANCE = 0.01
#: Sweeps over the arm before the fixed point is given up.
MAX_SWEEPS = 6
#: A payload closer than this to a joint's axis gives it no contact torque; its requirement's radius is then
#: the fallback (the equivalent mass carries the torque).
MIN_LEVER, FALLBACK_RADIUS = 1e-3, 0.05
#: The equivalent payload of a joint that only presses (a requirements file's payload mass must be positive), kg.
TINY_MASS = 1e-9
_TUNING_FIELDS = ("tuning_inertia_min", "tuning_margin_inertia_min", "tuning_margin_inertia_max", "tuning_inertia_max")


def read_arm(path: str | Path) -> Arm:
    """Read an arm file and check every joint's [joint.design] and fixed spec sections as `sea design` would
    (before any work); raises SpecError naming the file, the joint and the field."""
    arm = load_arm(path)
    errors: list[str] = []
    for k, joint in enumerate(arm.joint):
        placeholder = {"payload_mass_min": "1 kg", "payload_mass_max": "1 kg", "joint_radius": "0.1 m",
                       "rotation_angle": "90 deg", "rotation_time": "1 s", "contact_force_min": "0 N",
                       "contact_force_max": "0 N"}
        try:
            synthesis.request_from_dict(_request_dict(arm, joint, placeholder), f"{path}: joint {joint.name!r} "
                                        f"(joint {k + 1})")
        except SpecError as err:
            errors += str(err).splitlines()
    if errors:
        raise SpecError("\n".join(errors))
    return arm


def _request_dict(arm: Arm, joint: Joint, requirements: dict, controller: dict | None = None) -> dict:
    fixed = {k: dict(v) for k, v in joint.fixed.items()}
    if controller:
        fixed["controller"] = {**controller, **fixed.get("controller", {})}
    return {"format_version": 1, "name": f"{arm.name}-{joint.name}"[:80],
            "title": f"{arm.title or arm.name}: joint {joint.name}", "requirements": requirements,
            "design": dict(joint.design), **fixed}


def requirements_table(arm: Arm, joint: Joint, load) -> dict[str, str]:
    """The joint's [requirements] for `sea design`, which takes the torque as payload_mass_max x gravity x
    joint_radius + contact_force_max x joint_radius: the radius is the payload's lever, the contact force the
    payload's, and the payload mass the equivalent one there whose weight gives the gravity and inertial
    torques (so requirements.torque is the chain's requirement)."""
    g = arm.gravity
    on_axis = load.lever < MIN_LEVER
    r = FALLBACK_RADIUS if on_axis else load.lever
    if load.torque_required <= 0:
        raise SpecError(f"joint {joint.name!r}: carries nothing: no weight, inertia or contact force after it has "
                        "a lever about its axis (no payload, link or module mass, or all of it on the axis, as a "
                        "point payload on a roll axis): give the payload or its links a mass off the axis, or leave "
                        "the joint out")
    m_max = max((load.gravity + load.inertia) / (g * r), TINY_MASS)  # a requirements file's mass is > 0
    m_min = min(m_max, max((load.gravity_min + load.inertia_torque_min) / (g * r), TINY_MASS))
    p = arm.payload
    f_min, f_max = (0.0, 0.0) if on_axis else (p.contact_force_min, p.contact_force_max)
    return {"payload_mass_min": format_quantity(m_min, MASS, 7),
            "payload_mass_max": format_quantity(m_max, MASS, 7),
            "joint_radius": format_quantity(r, LENGTH, 7), "rotation_angle": format_quantity(joint.rotation_angle, ANGLE, 7),
            "rotation_time": format_quantity(joint.rotation_time, TIME, 7),
            "contact_force_min": format_quantity(f_min, FORCE, 7), "contact_force_max": format_quantity(f_max, FORCE, 7),
            "gravity": format_quantity(g, ACCELERATION, 7)}


def tuning_range(joint: Joint, load) -> dict[str, str]:
    """[controller] tuning ranges that cover both the template's and the inertia this joint's output sees
    (lightest payload, most folded pose .. heaviest payload, stretched); none where the joint fixes its own."""
    if any(k in joint.fixed.get("controller", {}) for k in _TUNING_FIELDS):
        return {}
    from sea_design.spec import load_spec, reference_spec_path

    c = load_spec(reference_spec_path()).controller
    lo, hi = load.inertia_min, load.inertia_max
    values = (min(c.tuning_inertia_min, lo), min(c.tuning_margin_inertia_min, lo),
              max(c.tuning_margin_inertia_max, hi), max(c.tuning_inertia_max, hi))
    return {k: format_quantity(v, INERTIA, 7) for k, v in zip(_TUNING_FIELDS, values)}


def requirements_text(data: dict, arm: Arm, joint: Joint, load, source: str) -> str:
    """The requirements file `sea arm` writes for a joint (DIR/JOINT/requirements.toml), commented."""
    import tomlkit

    p = load.gravity_parts
    head = [f"Requirements of joint {joint.name!r} of arm {arm.name!r} ({source}), written by `sea arm` from the",
            f"chain's loads with the modules after it: gravity {load.gravity:.4g} N*m (payload {p['payload']:.4g}, "
            f"modules {p['modules']:.4g}, links {p['links']:.4g}),",
            f"inertia {load.inertia:.4g} N*m, contact {load.contact:.4g} N*m: {load.torque_required:.4g} N*m in all.",
            "`sea design` takes the torque as payload_mass_max x gravity x joint_radius + contact_force_max x",
            "joint_radius: joint_radius is the payload's lever and payload_mass_max the equivalent mass there",
            "whose weight gives the gravity and inertial torques; see arm.json for each part."]
    return "".join(f"# {line}\n" for line in head) + tomlkit.dumps(data)


@dataclass
class JointOutcome:
    """One joint's design in the arm: the load it was designed for, `sea design`'s result, its module."""

    joint: Joint
    load: object  # arm_chain.JointLoad
    result: synthesis.Result
    module: ModuleBody
    folder: Path
    mass: object = None  # geometry.mass.MassProperties of the designed module
    sweep: int = 1
    finish: dict = field(default_factory=dict)  # finish_module's summary (print set, tuned controller)
    levers: list[str] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        """Designed (`sea check --cad` passes), its print set's checks pass, and its controller meets every
        tuning constraint where it was tuned on the joint's own duty (the paper's pendulum is not)."""
        f, tune = self.finish, self.finish.get("tune", {})
        return self.result.found and f.get("mesh", {}).get("ok", True) and (tune.get("met", True)
                                                                         or not tune.get("decides", False))


def design_joint(arm: Arm, joint: Joint, load, folder: Path, seed: int, progress, trains_cache: dict,
                 source: str = "", final: Path | None = None) -> JointOutcome:
    """Write the joint's requirements, run `sea design` on them into ``folder``, and measure its module.

    ``final``: where ``folder`` will be once the run's output is swapped in (the path its files name)."""
    from sea_design.spec import load_spec

    data = _request_dict(arm, joint, requirements_table(arm, joint, load), tuning_range(joint, load))
    request = synthesis.request_from_dict(data, f"{Path(final or folder) / 'requirements.toml'}")
    result = synthesis.synthesise(request, seed=seed, progress=lambda s: progress(f"{joint.name}: {s}"),
                                  trains_cache=trains_cache)
    synthesis.write_outputs(result, folder)
    (folder / "requirements.toml").write_text(requirements_text(data, arm, joint, load, source), encoding="utf-8")
    if not result.found:
        return JointOutcome(joint, load, result, estimated_body(result), folder)
    from sea_design.geometry.pipeline import evaluate
    from sea_design.geometry.mass import mass_properties

    spec = load_spec(folder / "spec.toml")
    ev = evaluate(spec)
    props = mass_properties(spec, ev)
    body = ModuleBody(props.mass, props.inertia, ev.value("envelope.diameter"), ev.value("envelope.length"), True,
                      min(ev.value("motor.rated_torque_output"), ev.value("spring.torque_max_output")),
                      ev.value("motor.velocity_limit_output"))
    return JointOutcome(joint, load, result, body, folder, props)


def estimated_body(result: synthesis.Result) -> ModuleBody:
    """The closest design's figures as a module (a solid cylinder of its mass estimate), when none is feasible."""
    c = result.closest
    if c is None:
        return ModuleBody(0.0, np.zeros((3, 3)), 0.0, 0.0, False)
    m, D, L = c.figures["mass"], c.figures["diameter"], c.figures["length"]
    I = np.diag([m * (3 * (D / 2) ** 2 + L**2) / 12] * 2 + [m * (D / 2) ** 2 / 2])
    return ModuleBody(m, I, D, L, False, min(c.figures["torque_output_motor"], c.figures["torque_output_spring"]))


@dataclass
class ArmResult:
    """The arm sized: each joint's outcome (base first), the sweeps it took and whether they met the fixed point."""

    arm: Arm
    outcomes: list[JointOutcome]
    sweeps: int
    converged: bool
    history: dict[str, list[float]]  # joint -> its requirement at each sweep, N*m
    loads: list  # the chain's loads with every module in it (the final check), base first
    source: str = ""
    reason: str = ""  # why the sweeps did not converge

    @property
    def found(self) -> bool:
        return self.converged and all(o.passed for o in self.outcomes)

    @property
    def total_mass(self) -> float:
        """The arm's own mass: every module (as designed, or the closest design's estimate) and every link, kg."""
        return sum(o.module.mass for o in self.outcomes) + sum(j.link_mass for j in self.arm.joint)

    def modules(self) -> dict[str, ModuleBody]:
        return {o.joint.name: o.module for o in self.outcomes}


def _unchanged(before: float, after: float) -> bool:
    return abs(after - before) <= TOLERANCE * max(abs(before), 1e-9)


def size_arm(arm: Arm, folder: Path, seed: int = 0, progress: Callable[[str], None] = lambda s: None,
             workers: int = 1, finish: bool = True, source: str = "", final: Path | None = None) -> ArmResult:
    """Design every joint, tip first, until a sweep over the arm changes no joint's requirement by more than
    :data:`TOLERANCE`; each module's print set and tuned controller follow (:func:`finish_module`), in
    ``workers`` processes beside the search (0: in this process). ``final``: where ``folder`` will be once
    written (an atomic output's target), for the paths the joints' files name."""
    folder = Path(folder)
    done: dict[str, JointOutcome] = {}
    history: dict[str, list[float]] = {j.name: [] for j in arm.joint}
    cache: dict = {}
    jobs = _Jobs(workers if finish else -1)
    converged, sweep = False, 0
    tip = chain_loads(arm, {})[-1]
    requirements_table(arm, arm.joint[-1], tip)  # a tip that carries nothing: bad input, before any search
    try:
        while sweep < MAX_SWEEPS and not converged:
            sweep += 1
            changed = []
            for i in reversed(range(len(arm.joint))):
                joint = arm.joint[i]
                load = chain_loads(arm, {k: o.module for k, o in done.items()})[i]
                history[joint.name].append(load.torque_required)
                prev = done.get(joint.name)
                if prev is not None and _unchanged(prev.load.torque_required, load.torque_required):
                    continue
                changed.append(joint.name)
                progress(f"sweep {sweep}: {joint.name} needs {load.torque_required:.4g} N*m "
                         f"({_parts_text(load)}); designing its module")
                jobs.wait(joint.name)  # its folder is rewritten
                out = design_joint(arm, joint, load, folder / joint.name, seed, progress, cache, source,
                                   Path(final or folder) / joint.name)
                out.sweep = sweep
                done[joint.name] = out
                progress(_designed_text(out))
                if out.result.found:
                    jobs.submit(joint.name, str(folder / joint.name / "spec.toml"), str(folder / joint.name))
            converged = not changed
        for name, summary in jobs.results().items():
            done[name].finish = summary
    finally:
        jobs.close()
    outcomes = [done[j.name] for j in arm.joint]
    loads = chain_loads(arm, {o.joint.name: o.module for o in outcomes})
    res = ArmResult(arm, outcomes, sweep, converged, history, loads, source)
    if not converged:
        res.reason = _non_convergence(res)
    for i, o in enumerate(outcomes):
        if not o.result.found:
            o.levers = arm_levers(arm, i, o, res.modules())
    return res


def _parts_text(load) -> str:
    p = load.gravity_parts
    return (f"gravity: payload {p['payload']:.3g}, modules {p['modules']:.3g}, links {p['links']:.3g}; "
            f"inertia {load.inertia:.3g}; contact {load.contact:.3g}")


def _designed_text(o: JointOutcome) -> str:
    if not o.result.found:
        first = o.result.binding[0]["text"] if o.result.binding else "no feasible design"
        return f"{o.joint.name}: no feasible module: {first}; the chain carries the closest design's " \
               f"{o.module.mass * 1e3:.0f} g (estimate)"
    f = o.result.chosen.figures
    return (f"{o.joint.name}: {o.result.chosen.motor.name}, N_i^o {f['ratio']:.4f}, k_s {f['stiffness']:.2f} N*m/rad, "
            f"module {o.module.mass * 1e3:.0f} g (geometry)")


def _non_convergence(res: ArmResult) -> str:
    moving = [n for n, h in res.history.items() if len(h) > 1 and not _unchanged(h[-2], h[-1])]
    return (f"after {res.sweeps} sweeps the requirement of {', '.join(moving) or 'a joint'} still moves by more "
            f"than {TOLERANCE:.0%} (" + "; ".join(f"{n}: " + ", ".join(f"{t:.4g}" for t in res.history[n]) + " N*m"
                                                   for n in moving)
            + "): each new module after it changes its load enough to pick another design")


class _Jobs:
    """finish_module for each designed joint: in a pool of worker processes, in this process (0), or not (-1)."""

    def __init__(self, workers: int):
        self.workers, self.pool, self.futures, self.done = workers, None, {}, {}
        if workers > 0:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor

            self.pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"))

    def submit(self, name: str, spec: str, folder: str) -> None:
        if self.workers < 0:
            return
        if self.pool is None:
            self.done[name] = finish_module(spec, folder)
        else:
            self.futures[name] = self.pool.submit(finish_module, spec, folder)

    def wait(self, name: str) -> None:
        if name in self.futures:
            self.futures.pop(name).result()
        self.done.pop(name, None)

    def results(self) -> dict[str, dict]:
        for name in list(self.futures):
            self.done[name] = self.futures.pop(name).result()
        return dict(self.done)

    def close(self) -> None:
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)


def finish_module(spec_path: str, folder: str) -> dict:
    """A designed module's print set (FOLDER/cad, as `sea mesh` writes it) and its controller tuned on its duty
    (FOLDER/tune, as `sea tune` writes it); a summary of both."""
    from sea_design.geometry.pipeline import evaluate
    from sea_design.geometry.export import write_module
    from sea_design.spec import load_spec

    spec = load_spec(spec_path)
    ev = evaluate(spec)
    manifest, checks = write_module(spec, ev, Path(folder) / "cad")
    bad = [c.id for c in checks if not c.ok]
    mesh = {"ok": not bad, "failed": bad, "plates": len(manifest["print"]["plates"]), "folder": "cad"}
    return {"mesh": mesh, "tune": tune_module(spec, ev, Path(folder) / "tune")}


def tune_module(spec, ev, folder: Path) -> dict:
    """The module's DOB controller tuned as `sea tune SPEC` tunes it (on its default scenario), written as
    `sea tune` writes it. Its verdict decides the joint only where that scenario is the joint's own duty,
    not the paper's pendulum (a 3 N*m press a light joint's module is not made for)."""
    from sea_design.design.tuning import tune, tuning_levers
    from sea_design.design.tuning_report import write_report
    from sea_design.files import atomic_folder

    result = tune(spec, ev, "dob")
    scenario = getattr(result.runs.get("after"), "scenario", None) or "paper"
    text = (Path(folder).parent / "spec.toml").read_text(encoding="utf-8")
    with atomic_folder(folder) as tmp:
        write_report(result, tmp, text)
    return {"met": result.met, "controller": "dob", "scenario": scenario, "decides": scenario != "paper",
            "gains": result.after.parameters, "folder": "tune",
            "binding": [f"{c.id}: {c.value:.4g} vs bound {c.bound:.4g} {c.unit}" for c in result.binding],
            "levers": tuning_levers(result) if not result.met else []}


_TORQUE_CHECKS = ("requirements.torque_motor", "requirements.torque_spring")
_SPEED_CHECKS = ("requirements.speed_motor", "requirements.speed_limit")


def arm_levers(arm: Arm, i: int, o: JointOutcome, modules: dict) -> list[str]:
    """What in the arm file would let joint ``i`` be designed: for each binding check of its closest design, the
    arm's input that moves it and how far (from the best any design reaches for that check alone)."""
    out = []
    # The torque a module can give at best: the motor's (its rated torque through the fastest train) and the
    # spring's where the search found one better than the closest design's (a stiffer element often exists).
    reach = [b.get("best_value", b.get("value")) for b in o.result.binding if b["check"] == _TORQUE_CHECKS[0]]
    reach += [b["best_value"] for b in o.result.binding if b["check"] == _TORQUE_CHECKS[1] and "best_value" in b]
    if any(v is not None for v in reach):
        out += _torque_levers(arm, i, o.load, min(v for v in reach if v is not None), modules)
    for b in o.result.binding[:4]:
        reach = b.get("best_value", b.get("value"))
        if b["check"] in _SPEED_CHECKS and reach:
            j = arm.joint[i]
            out.append(f"raise joint {j.name!r} rotation_time to at least {j.rotation_angle / reach:.3g} s (now "
                       f"{j.rotation_time:.3g} s): the fastest design reaches {reach:.3g} rad/s")
        elif b["check"].startswith("envelope.max_") and b.get("value") is not None:
            key = "length_max" if b["check"].endswith("length") else "diameter_max"
            out.append(f"raise joint {arm.joint[i].name!r} design.{key} to at least {b['value'] * 1e3:.4g} mm")
        elif b["check"] == "design.yield_min":
            out.append(f"lower joint {arm.joint[i].name!r} design.yield_min, or give its module more room")
    return list(dict.fromkeys(out))


def _torque_levers(arm: Arm, i: int, load, reach: float, modules: dict) -> list[str]:
    """The payload mass, and the contact force, at which joint i's requirement comes down to ``reach``."""
    name, p = arm.joint[i].name, arm.payload
    empty = arm.model_copy(update={"payload": p.model_copy(update={"mass_min": 0.0, "mass_max": 0.0})})
    bare = chain_loads(empty, modules)[i].torque_required  # the requirement is affine in the payload's mass
    need = load.torque_required
    out = []
    if bare >= reach:
        parts = load.gravity_parts
        out.append(f"even with no payload joint {name!r} needs {bare:.3g} N*m, more than the {reach:.3g} N*m any "
                   f"design reaches: lighten or shorten what comes after it (its modules give {parts['modules']:.3g} "
                   f"N*m of gravity torque, its links {parts['links']:.3g} N*m)")
    elif need > bare and p.mass_max > 0:
        m = p.mass_max * (reach - bare) / (need - bare)
        out.append(f"lower payload.mass_max to at most {m:.3g} kg (now {p.mass_max:.3g} kg): joint {name!r} then "
                   f"needs the {reach:.3g} N*m the best design reaches")
    if load.contact > 0 and load.lever > 0:
        force = (reach - (need - load.contact)) / load.lever
        if 0 <= force < p.contact_force_max:
            out.append(f"or lower payload.contact_force_max to at most {force:.3g} N (now {p.contact_force_max:.3g} N)")
    return out


def _module_record(o: JointOutcome) -> dict:
    r = o.result
    rec = {"mass": o.module.mass, "designed": o.module.designed, "diameter": o.module.diameter,
           "length": o.module.length, "torque_capacity": o.module.torque, "velocity_limit": o.module.speed,
           "inertia": np.asarray(o.module.inertia).tolist()}
    c = r.chosen or r.closest
    if c is not None:
        f = c.figures
        rec.update(motor=c.motor.name, ratio=f["ratio"], k_s=f["stiffness"], power_density=f["power_density"],
                   mass_estimate=f["mass"])
    if o.mass is not None:
        rec["parts"] = o.mass.parts
        rec["com_module_frame"] = np.asarray(o.mass.com).tolist()
    ev = r.evaluation
    if ev is not None:
        margins = {c.id: c.margin for c in ev.checks if c.evaluated and math.isfinite(c.margin)}  # a zero bound gives +-inf
        worst = min(margins, key=margins.get)
        rec["margins"] = {**{k: margins[k] for k in (*_TORQUE_CHECKS, *_SPEED_CHECKS) if k in margins},
                          "smallest": {"check": worst, "margin": margins[worst]}}
        rec["yield"] = synthesis.yield_record(r)["chosen"]
    return rec


def arm_record(res: ArmResult) -> dict:
    """arm.json: the arm, every joint's requirement and its parts, its module, the sweeps; SI units throughout,
    paths relative to the folder."""
    joints = []
    for o, final in zip(res.outcomes, res.loads):
        j = o.joint
        joints.append({
            "name": j.name, "axis": j.axis, "passed": o.passed, "found": o.result.found, "sweep": o.sweep,
            "requirement": final.record(), "designed_for": o.load.torque_required,
            "requirements_file": f"{j.name}/requirements.toml",
            "spec": f"{j.name}/spec.toml" if o.result.found else None,
            "link": {"length": j.link_length, "mass": j.link_mass},
            "motion": {"angle": j.rotation_angle, "time": j.rotation_time, "profile": j.profile,
                       "angle_min": j.angle_min, "angle_max": j.angle_max},
            "module": _module_record(o), "print_set": o.finish.get("mesh"), "controller": o.finish.get("tune"),
            "binding": o.result.binding, "levers": o.levers})
    p = res.arm.payload
    return {"arm": res.arm.name, "title": res.arm.title, "file": res.source, "found": res.found,
            "converged": res.converged, "iterations": res.sweeps, "tolerance": TOLERANCE, "reason": res.reason,
            "total_mass": res.total_mass, "gravity": res.arm.gravity,
            "payload": {"mass_min": p.mass_min, "mass_max": p.mass_max, "offset": p.offset,
                        "contact_force_min": p.contact_force_min, "contact_force_max": p.contact_force_max},
            "history": res.history, "joints": joints, "urdf": "arm.urdf",
            "units": "SI: kg, m, s, rad, N, N*m, kg*m^2, W/m^3"}


def summary(res: ArmResult, folder: Path) -> dict:
    """`sea arm --json`: found, each joint's spec, requirement and its parts, module mass and verdict; paths
    under ``folder``."""
    folder = Path(folder)
    return {"found": res.found, "joints": [{
        "name": o.joint.name, "spec": str(folder / o.joint.name / "spec.toml") if o.result.found else None,
        "torque_required": L.torque_required, "torque": {"gravity": L.gravity, "inertia": L.inertia, "contact": L.contact},
        "module_mass": o.module.mass, "passed": o.passed} for o, L in zip(res.outcomes, res.loads)],
        "total_mass": res.total_mass, "iterations": res.sweeps, "urdf": str(folder / "arm.urdf")}


def write_arm(res: ArmResult, folder: Path) -> list[str]:
    """arm.json and arm.urdf into ``folder`` (inside the run's atomic output folder)."""
    import json

    from sea_design.design.arm_chain import urdf
    from sea_design.files import json_safe

    folder = Path(folder)
    (folder / "arm.urdf").write_text(urdf(res.arm, res.modules()), encoding="utf-8")
    (folder / "arm.json").write_text(json.dumps(json_safe(arm_record(res)), indent=2, allow_nan=False) + "\n",
                                     encoding="utf-8")
    return ["arm.json", "arm.urdf"]


def text_lines(res: ArmResult, folder: Path, names: list[str]) -> list[str]:
    """What `sea arm` prints: the verdict, one line per joint, what binds and the levers, the files."""
    a = res.arm
    verdict = ("every joint designed" if res.found else "the sweeps did not converge" if not res.converged
               else "not every joint can be designed")
    lines = [f"sea arm: {a.name} -> {folder}: {verdict} ({res.sweeps} sweeps, tolerance {TOLERANCE:.0%}); "
             f"modules and links {res.total_mass:.3f} kg"]
    for o, L in zip(res.outcomes, res.loads):
        head = (f"  {o.joint.name:<10s} needs {L.torque_required:.3f} N*m (gravity {L.gravity:.3f}, inertia "
                f"{L.inertia:.4f}, contact {L.contact:.3f})")
        if o.result.found:
            f = o.result.chosen.figures
            lines.append(f"{head}: {o.result.chosen.motor.name}, {o.module.mass * 1e3:.0f} g, N_i^o {f['ratio']:.4f}, "
                         f"k_s {f['stiffness']:.2f} N*m/rad{_tune_text(o.finish.get('tune'))}"
                         + ("" if o.passed else ": FAILED"))
        else:
            lines.append(f"{head}: no feasible module")
        if not o.passed or not o.finish.get("tune", {}).get("met", True):
            lines += [f"    binding: {b['text']}" for b in o.result.binding]
            lines += [f"    controller: {b}" for b in o.finish.get("tune", {}).get("binding", [])]
            lines += [f"    controller lever: {lv}" for lv in o.finish.get("tune", {}).get("levers", [])]
            lines += [f"    print set: {c} fails" for c in o.finish.get("mesh", {}).get("failed", [])]
            lines += [f"    lever: {lv}" for lv in o.levers]
    if res.reason:
        lines.append(f"  {res.reason}")
    lines.append(f"  wrote {folder}/{', '.join(names)} and one folder per joint")
    return lines


def _tune_text(tune: dict | None) -> str:
    if not tune:
        return ""
    verdict = "tuned" if tune["met"] else "NOT tuned"
    return f", controller {verdict} on {tune['scenario']!r}" + ("" if tune["decides"] else " (not its duty: reported only)")
