"""The joint's own duty as a simulation scenario: its payloads, gravity, motion and contact, from [requirements].

Control layer. :func:`duty_scenario` turns a spec's [requirements] and the calculators' figures (the
motor's limits, the spring's range, the output side's own inertia) into a :class:`Duty`: a
:class:`~sea_design.spec.scenario.Scenario` plus one batch member per payload, heaviest first.
:func:`duty_checks` says whether a run of it passes: stable, inside the spring's range and the error band,
saturated no longer than allowed, and asking no more torque than the spring and the motor hold.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sea_design.calc.inertia import OutputInertia
from sea_design.calc.results import Check
from sea_design.control.trajectory import PROFILE_PEAKS, reference_trajectory
from sea_design.spec.errors import SpecError
from sea_design.spec.scenario import MAX_PHASE_DURATION, Scenario, load_scenario

#: Batch members over requirements.payload_mass_min..max (linearly spaced, heaviest first).
PAYLOAD_POINTS = 3
#: Largest share of the motor's velocity limit (output frame) the reference may ask: the paper's swing
#: runs at pi rad/s, 60 % of the 5.2 rad/s command limit, leaving the torque loop room to correct.
VELOCITY_SHARE = 0.6
#: Length of each hold phase, [s]: the paper's phases are 0.5 s (He 2026 Sec. IV-A, Fig. 8).
HOLD = 0.5
#: The error band when the spec states none, as a share of the SEA's largest output torque: the paper's
#: +/-0.08 N*m is 2.5 % of its 3.2 N*m maximum (He 2026 Sec. IV-A).
ERROR_BAND_SHARE = 0.025
#: Radius at which the paper's scenario reconstructs its foam and rigid object (its 125 g brass at 12.7 cm,
#: He 2026 Sec. IV-A): the duty keeps that surface's linear stiffness and depth at its own joint radius.
PAPER_CONTACT_RADIUS = 0.127
#: Move profiles, smoothest first; the duty takes the first the motor can follow.
PROFILES = ("minimum-jerk", "cosine")
#: Phases the error band does not cover: the joint taking up its payload at t = 0 (the simulation starts with
#: the spring unloaded and the payload let go, a transient of the start, not of the duty).
UNBANDED = ("pick up",)
#: Angle where the motion ends, [rad]: the payload level with the axis, where gravity pulls hardest
#: (the scenario's gravity is m g r sin(theta_e), theta_e = 0 hanging straight down).
END_ANGLE = math.pi / 2


@dataclass(frozen=True)
class Duty:
    """The duty scenario and its batch: one member per payload (heaviest first), and what it asks of the joint."""

    scenario: Scenario
    payload_mass: np.ndarray  # kg, per member
    inertia: np.ndarray  # kg*m^2, payload at the joint radius plus the output side's own
    gravity_torque: np.ndarray  # N*m, m g r
    own: OutputInertia
    profile: str
    peak_velocity: float  # rad/s, of the reference
    peak_acceleration: float  # rad/s^2, of the reference
    peak_torque: float  # N*m, largest spring torque the reference asks (inertia, gravity, contact), any member
    error_band: float  # N*m
    error_band_source: str
    saturation_allowance: float  # share of the duration the velocity command may sit at its limit
    limits: dict[str, float] = field(default_factory=dict)
    checks: list[Check] = field(default_factory=list)  # before any run: the motion and the torque it asks

    def gravity_at(self, inertia) -> np.ndarray:
        """m g r of the payload that gives a load inertia (inertia = own + m r^2), [N*m]; 0 below the own, and
        at most the heaviest payload's: a declared stability range (controller.tuning_inertia_max, an arm joint's
        stretched chain) may reach past the duty's payloads, and that inertia comes without more weight than the
        joint is rated for (a payload heavier than requirements.payload_mass_max is an overload, not a load the
        controller must be stable on)."""
        r, g = self.limits["joint_radius"], self.limits["gravity"]
        m = np.maximum(np.asarray(inertia, dtype=float) - self.own.total, 0.0) / r**2
        return np.minimum(m, float(np.max(self.payload_mass))) * g * r

    def record(self) -> dict[str, Any]:
        """The scenario as run, for --json and metrics.json: inertias, gravity, motion, contact, bounds."""
        sc, req = self.scenario, self.limits
        ct = sc.contact
        return {
            "name": sc.name, "title": sc.title, "source": "the spec's [requirements] (duty scenario)",
            "members": [{"payload_mass": float(m), "inertia": float(j), "gravity_torque": float(g)}
                        for m, j, g in zip(self.payload_mass, self.inertia, self.gravity_torque)],
            "joint_radius": req["joint_radius"],
            "own_inertia": {**self.own.to_dict(), "method": OWN_INERTIA_METHOD},
            "gravity_feedforward": sc.load.gravity_feedforward,
            "motion": {"initial_angle": sc.initial_angle, "final_angle": END_ANGLE,
                       "rotation_time": req["rotation_time"], "profile": self.profile,
                       "peak_velocity": self.peak_velocity, "peak_acceleration": self.peak_acceleration,
                       "velocity_limit": req["velocity_limit"], "velocity_share": VELOCITY_SHARE},
            "contact": None if ct is None else {
                "force": [req["contact_force_min"], req["contact_force_max"]],
                "torque": [p.torque_offset for p in sc.phase if p.torque_offset],
                "surface": ct.surface, "foam_depth": ct.foam_depth, "foam_stiffness": ct.foam_stiffness,
                "stop_stiffness": ct.stop_stiffness},
            "phases": phase_records(sc),
            "peak_torque": self.peak_torque, "error_band": self.error_band,
            "error_band_source": self.error_band_source, "saturation_allowance": self.saturation_allowance,
        }

    def lines(self) -> list[str]:
        """The scenario in words, for the terminal."""
        m, j, g = self.payload_mass, self.inertia, self.gravity_torque
        sc, r = self.scenario, self.limits["joint_radius"]
        out = [f"duty: payload {m.min():g}..{m.max():g} kg at {r * 1e3:g} mm ({len(m)} runs): load inertia "
               f"{j.min():.4g}..{j.max():.4g} kg*m^2 (own {self.own.total:.3g} kg*m^2, from the calculators' masses "
               f"and radii), gravity {g.min():.4g}..{g.max():.4g} N*m (fed forward)",
               f"  motion: {math.degrees(sc.initial_angle):+.4g} -> {math.degrees(END_ANGLE):+.4g} deg in "
               f"{self.limits['rotation_time']:g} s and back, {self.profile} (peak {self.peak_velocity:.4g} rad/s, "
               f"{self.peak_acceleration:.4g} rad/s^2)"]
        if sc.contact is not None:
            presses = ", ".join(f"{p.torque_offset:.4g}" for p in sc.phase if p.torque_offset)
            out.append(f"  contact at {math.degrees(sc.contact.surface):+.4g} deg: press {presses} N*m "
                       f"({self.limits['contact_force_min']:g}..{self.limits['contact_force_max']:g} N at the joint "
                       f"radius); foam {sc.contact.foam_stiffness:.4g}, rigid {sc.contact.stop_stiffness:.4g} N*m/rad")
        out.append(f"  error band {self.error_band:.4g} N*m ({self.error_band_source}); saturation allowed "
                   f"{self.saturation_allowance:.0%} of the {sc.duration:g} s")
        return out


#: How the output side's own inertia is found (said with every duty scenario).
OWN_INERTIA_METHOD = ("the calculators' masses and radii (sea_design/calc/inertia.py, annuli of the module's "
                      "stations); the geometry's meshes of the printed parts give a figure within 5 %")


def phase_records(sc: Scenario) -> list[dict[str, Any]]:
    """Each phase as data (name, start, end, kind, target, profile, torque offset)."""
    b = sc.boundaries()
    return [{"name": p.name, "start": b[i], "end": b[i + 1], "kind": p.kind, "target": p.target,
             "profile": p.profile if p.kind == "move" else None, "torque_offset": p.torque_offset}
            for i, p in enumerate(sc.phase)]


def scenario_record(sc: Scenario, source: str) -> dict[str, Any]:
    """A scenario from a file (or the paper's) as data, the same keys as :meth:`Duty.record` where they apply."""
    ct = sc.contact
    return {"name": sc.name, "title": sc.title, "source": source,
            "members": [{"inertia": sc.load.inertia, "gravity_torque": sc.load.gravity_torque}],
            "gravity_feedforward": sc.load.gravity_feedforward, "initial_angle": sc.initial_angle,
            "contact": None if ct is None else {"surface": ct.surface, "foam_depth": ct.foam_depth,
                                                "foam_stiffness": ct.foam_stiffness,
                                                "stop_stiffness": ct.stop_stiffness},
            "phases": phase_records(sc)}


def _error_band(spec, ev) -> tuple[float, str]:
    ctl = spec.controller
    if "tuning_error_band" in ctl.model_fields_set:
        return ctl.tuning_error_band, "controller.tuning_error_band"
    tau = ev.value("spring.torque_max_output")
    return ERROR_BAND_SHARE * tau, (f"{ERROR_BAND_SHARE:.1%} of the {tau:.4g} N*m largest output torque, as the "
                                    "paper's +/-0.08 N*m of 3.2 N*m")


def _profile(angle: float, T: float, v_allowed: float, J: float, tau_hold: float, tau_limit: float) -> str:
    """The smoothest profile within the velocity allowance whose acceleration torque the joint holds."""
    fast_enough = [p for p in PROFILES if PROFILE_PEAKS[p][0] * angle / T <= v_allowed]
    for p in fast_enough:
        if J * PROFILE_PEAKS[p][1] * angle / T**2 + tau_hold <= tau_limit:
            return p
    return fast_enough[0] if fast_enough else PROFILES[-1]


def _contact(r: float) -> dict[str, str]:
    """The paper's reconstructed foam and rigid object, moved from its 12.7 cm to the joint radius r."""
    paper = load_scenario("paper").contact
    s = (r / PAPER_CONTACT_RADIUS) ** 2  # a rotary stiffness or damping is the linear one times r^2
    return {"surface": f"{END_ANGLE!r} rad", "foam_depth": "0 rad",
            "foam_stiffness": f"{paper.foam_stiffness * s!r} N*m/rad",
            "foam_damping": f"{paper.foam_damping * s!r} N*m*s/rad",
            "stop_stiffness": f"{paper.stop_stiffness * s!r} N*m/rad",
            "stop_damping": f"{paper.stop_damping * s!r} N*m*s/rad"}


def _phases(req, profile: str, theta0: float) -> list[dict]:
    T, r = req.rotation_time, req.joint_radius
    hold = f"{HOLD!r} s"
    phases = [{"name": "pick up", "kind": "hold", "duration": hold},
              {"name": "swing", "kind": "move", "duration": f"{T!r} s", "target": f"{END_ANGLE!r} rad",
               "profile": profile}]
    if req.contact_force_max > 0:
        phases.append({"name": "touch", "kind": "hold", "duration": hold})
        forces = sorted({f for f in (req.contact_force_min, req.contact_force_max) if f > 0})
        phases += [{"name": f"press {f:g} N", "kind": "hold", "duration": hold, "torque_offset": f"{f * r!r} N*m"}
                   for f in forces]
        phases.append({"name": "release", "kind": "hold", "duration": hold})
    else:
        phases.append({"name": "hold", "kind": "hold", "duration": hold})
    phases += [{"name": "swing back", "kind": "move", "duration": f"{T!r} s", "target": f"{theta0!r} rad",
                "profile": profile},
               {"name": "rest", "kind": "hold", "duration": hold}]
    return phases


def own_inertia(ev) -> OutputInertia:
    """The output side's own inertia as the evaluation derived it (``inertia.output`` and its shares,
    :func:`sea_design.calc.inertia.output_inertia` on the train and the stations the checks built)."""
    from sea_design.calc.checks import INERTIA

    return OutputInertia(**{share: ev.value(key) for key, (share, _) in INERTIA.items()})


def duty_scenario(spec, evaluation=None) -> Duty:
    """The joint's duty from the spec's [requirements]; raises SpecError if it cannot be a scenario.

    Load: payload_mass_min..max (:data:`PAYLOAD_POINTS` members) at joint_radius, plus the output side's own
    inertia (:func:`sea_design.calc.inertia.output_inertia`); gravity m g r sin(theta_e), fed forward by
    the controller. Motion: rotation_angle in rotation_time, ending level with the axis (:data:`END_ANGLE`),
    on the smoothest profile within :data:`VELOCITY_SHARE` of the motor's velocity limit, then back.
    Contact (when contact_force_max > 0): the paper's reconstructed foam and rigid object at the end angle,
    pressed at contact_force_min and _max times the joint radius.
    """
    from sea_design.calc.checks import evaluate

    ev = evaluation if evaluation is not None else evaluate(spec)
    spec = ev.spec
    req = spec.requirements
    if req.rotation_time > MAX_PHASE_DURATION:
        raise SpecError(f"{spec.name}: requirements.rotation_time: {req.rotation_time:g} s is longer than a simulated "
                        f"move may be ({MAX_PHASE_DURATION:g} s); simulate a part of it with --scenario FILE")
    own = own_inertia(ev)
    masses = np.unique(np.linspace(req.payload_mass_min, req.payload_mass_max, PAYLOAD_POINTS))[::-1]
    r = req.joint_radius
    J, tau_g = own.total + masses * r**2, masses * req.gravity * r
    v_lim = ev.value("motor.velocity_limit_output")
    tau_spring, tau_motor = ev.value("spring.torque_max_output"), ev.value("motor.rated_torque_output")
    profile = _profile(req.rotation_angle, req.rotation_time, VELOCITY_SHARE * v_lim, float(J[0]),
                       float(tau_g[0]), min(tau_spring, tau_motor))
    theta0 = END_ANGLE - req.rotation_angle
    data = {"format_version": 1, "name": "duty", "initial_angle": f"{theta0!r} rad",
            "title": f"{spec.name}'s duty: {req.payload_mass_min:g}..{req.payload_mass_max:g} kg at "
                     f"{r * 1e3:g} mm, {math.degrees(req.rotation_angle):g} deg in {req.rotation_time:g} s"
                     + (f", {req.contact_force_min:g}..{req.contact_force_max:g} N of contact"
                        if req.contact_force_max > 0 else ""),
            "load": {"inertia": f"{float(J[0])!r} kg*m^2", "gravity_torque": f"{float(tau_g[0])!r} N*m",
                     "gravity_feedforward": True},
            "drivetrain": _drivetrain(ev), "phase": _phases(req, profile, theta0)}
    if req.contact_force_max > 0:
        data["contact"] = _contact(r)
    try:
        sc = load_scenario(data)
    except SpecError as err:  # e.g. a payload so heavy at so long a radius that no scenario holds its inertia
        raise SpecError("\n".join(f"{spec.name}: the duty scenario of [requirements] cannot be simulated: "
                                   + line.replace("<scenario>: ", "") for line in str(err).splitlines())) from None
    vp, ap = PROFILE_PEAKS[profile]
    peak_v, peak_a = vp * req.rotation_angle / req.rotation_time, ap * req.rotation_angle / req.rotation_time**2
    band, band_source = _error_band(spec, ev)
    limits = {"velocity_limit": v_lim, "spring_torque": tau_spring, "motor_torque": tau_motor, "joint_radius": r,
              "gravity": req.gravity,
              "rotation_time": req.rotation_time, "contact_force_min": req.contact_force_min,
              "contact_force_max": req.contact_force_max}
    peak_tau = demand_torque(sc, J, tau_g, 1.0 / spec.controller.sample_rate)
    duty = Duty(sc, masses, J, tau_g, own, profile, peak_v, peak_a, peak_tau, band, band_source,
                1.0 - spec.controller.tuning_velocity_within_limit, limits)
    return _with_checks(duty, req)


def _drivetrain(ev) -> dict[str, str]:
    """The geometry's backlash; the friction and the MRI spring damping of the paper's scenario (reconstructed)."""
    paper = load_scenario("paper").drivetrain
    out = {"friction_peak_to_peak": f"{paper.friction_peak_to_peak!r} N*m",
           "mri_spring_damping": f"{paper.mri_spring_damping!r} N*m*s/rad"}
    if "gearbox.backlash_output" in ev.derived:
        out["backlash"] = f"{ev.value('gearbox.backlash_output')!r} rad"
    return out


def demand_torque(sc: Scenario, J, tau_g, T: float) -> float:
    """Largest spring torque the reference asks over the scenario, any member, [N*m].

    tau_s = J theta_d'' + m g r sin(theta_d) + offset: the load's equation on the reference itself, with a
    press's offset held by the surface; theta_d'' by central differences at the sample period T.
    """
    t = np.arange(int(round(sc.duration / T)) + 1) * T
    theta, offset = reference_trajectory(sc, t)
    acc = np.gradient(np.gradient(theta, t), t)
    tau = np.asarray(J)[:, None] * acc + np.asarray(tau_g)[:, None] * np.sin(theta) + offset
    return float(np.abs(tau).max())


def _with_checks(duty: Duty, req) -> Duty:
    lim = duty.limits
    allowed = VELOCITY_SHARE * lim["velocity_limit"]
    vp = PROFILE_PEAKS[duty.profile][0]
    needed_time = vp * req.rotation_angle / allowed
    checks = [
        Check("duty.velocity", duty.peak_velocity <= allowed, duty.peak_velocity, allowed, "rad/s",
              f"peak velocity of the {duty.profile} move ({math.degrees(req.rotation_angle):g} deg in "
              f"{req.rotation_time:g} s) against {VELOCITY_SHARE:.0%} of the motor's "
              f"{lim['velocity_limit']:.4g} rad/s limit at the output"
              + ("" if duty.peak_velocity <= allowed else
                 f": requirements.rotation_time must be at least {needed_time:.3g} s for this motor"), kind="<="),
        Check("duty.torque_spring", duty.peak_torque <= lim["spring_torque"], duty.peak_torque,
              lim["spring_torque"], "N*m", "largest torque the duty asks (payload inertia, gravity, contact) "
              "against the spring element's range at the output", kind="<="),
        Check("duty.torque_motor", duty.peak_torque <= lim["motor_torque"], duty.peak_torque, lim["motor_torque"],
              "N*m", "largest torque the duty asks against the motor's rated torque at the output", kind="<="),
    ]
    return Duty(**{**duty.__dict__, "checks": checks})


def duty_checks(duty: Duty, result) -> list[Check]:
    """The duty's checks: those before the run (:attr:`Duty.checks`) and those of the run itself."""
    ms = result.metrics
    n_bad = sum(not m["stable"] for m in ms)
    verdicts = ", ".join(f"{duty.payload_mass[i]:g} kg {m['verdict']}" for i, m in enumerate(ms))
    deflection = max(m["peak_deflection"] for m in ms)
    limit = min(m["deflection_limit"] for m in ms)
    errors = [banded_error(m, UNBANDED) for m in ms]
    band, worst = max(errors), int(np.argmax(errors))
    sat = max(m["time_in_saturation"] for m in ms)
    allowed = duty.saturation_allowance * duty.scenario.duration
    return duty.checks + [
        Check("duty.stable", n_bad == 0, float(n_bad), 0.0, "1", f"runs that are not stable ({verdicts})",
              kind="<="),
        Check("duty.spring_range", deflection <= limit, deflection, limit, "rad",
              "largest spring deflection of any run against the element's range (output frame)", kind="<="),
        Check("duty.error_band", band <= duty.error_band, band, duty.error_band, "N*m",
              f"largest steady torque error |tau_s - tau_s^d| at the controller's samples, each phase after its "
              f"first 0.1 s but {' and '.join(UNBANDED)} (worst: {duty.payload_mass[worst]:g} kg)", kind="<="),
        Check("duty.saturation", sat <= allowed, sat, allowed, "s",
              f"longest time a run's velocity command sits at its limit, against {duty.saturation_allowance:.0%} "
              "of the scenario (1 - controller.tuning_velocity_within_limit)", kind="<="),
    ]


def banded_error(metrics: dict, skip=()) -> float:
    """Largest steady torque error at the controller's samples over a run's phases but those named in ``skip``."""
    return max(ph["steady_state_error_max_logged"] for ph in metrics["phases"] if ph["name"] not in skip)


def run_duty(system, duty: Duty, controller: str = "dob", **options):
    """Simulate every member of the duty in one batch; options as :func:`~sea_design.control.simulate`."""
    from sea_design.control.simulation import simulate

    return simulate(system, duty.scenario, controller, inertia=duty.inertia, gravity_torque=duty.gravity_torque,
                    **options)


#: The name that asks for the duty scenario (`--scenario duty`, the default of sea simulate, tune and report).
DUTY = "duty"


@dataclass
class ScenarioRun:
    """A simulation of one scenario (the duty's batch, or a scenario's single run) and how it is judged."""

    result: Any  # SimulationResult
    record: dict[str, Any]  # the scenario as run (Duty.record or scenario_record)
    duty: Duty | None = None
    checks: list[Check] = field(default_factory=list)  # the duty's (empty for another scenario)

    @property
    def passed(self) -> bool:
        """The duty: every duty check; another scenario: its run is stable and inside the spring's range."""
        return all(c.ok for c in self.checks) if self.duty is not None else self.result.metrics[0]["passed"]

    def to_dict(self) -> dict[str, Any]:
        """`sea simulate --json`: the first run's metrics (the heaviest payload on the duty), every run with its
        load, the scenario as run and, on the duty, its checks."""
        out = self.result.to_dict()
        out["passed"] = self.passed
        out["scenario_run"] = self.record
        loads = self.record["members"]
        out["members"] = [{**load, "metrics": m} for load, m in zip(loads, self.result.metrics)]
        if self.duty is not None:
            for member in out["members"]:
                member["error_banded"] = banded_error(member["metrics"], UNBANDED)
            out["checks"] = [c.to_dict() for c in self.checks]
        return out


def resolve_scenario(spec, evaluation, name) -> tuple[Any, str]:
    """'duty' -> (the spec's Duty, its source); 'paper', a file or a Scenario -> (the Scenario, its source)."""
    if isinstance(name, Duty):
        return name, "the spec's [requirements] (duty scenario)"
    if isinstance(name, Scenario):
        return name, "a scenario given to the API"
    if str(name) == DUTY:
        return duty_scenario(spec, evaluation), "the spec's [requirements] (duty scenario)"
    source = ("built-in: He 2026 Sec. IV-A, specs/scenarios/he2026_pendulum.toml" if str(name) == "paper"
              else f"file {name}")
    return load_scenario(name), source


def simulate_scenario(system, spec, evaluation, scenario=DUTY, controller: str = "dob", **options) -> ScenarioRun:
    """Run 'duty' (the default), 'paper', a scenario file, a Scenario or a Duty; options as ``simulate``."""
    from sea_design.control.simulation import simulate

    chosen, source = resolve_scenario(spec, evaluation, scenario)
    if isinstance(chosen, Duty):
        result = run_duty(system, chosen, controller, **options)
        return ScenarioRun(result, chosen.record(), chosen, duty_checks(chosen, result))
    return ScenarioRun(simulate(system, chosen, controller, **options), scenario_record(chosen, source))
