"""The duty scenario (control/duty.py): the joint's own load, gravity, motion and contact from [requirements],
the output side's inertia (calc/inertia.py), and `sea simulate`'s default run of it.

Figures: the wrist's requirements (He et al. 2026, Sec. II): 1-3 kg at 5 cm, 180 deg in 10 s, 5-10 N of
contact, which issue 23 states as up to 7.5e-3 kg*m^2 and 1.47 N*m of gravity, 0.25-0.5 N*m of contact.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

import sea_design
from sea_design.calc.inertia import output_inertia
from sea_design.calc.layout import module_layout
from sea_design.calc.planetary import gear_train
from sea_design.cli import app
from sea_design.control import reference_trajectory, simulate
from sea_design.control.duty import VELOCITY_SHARE, duty_checks, duty_scenario, run_duty
from sea_design.control.trajectory import PROFILE_PEAKS
from sea_design.spec.scenario import load_scenario
from tests.conftest import REFERENCE

runner = CliRunner()


@pytest.fixture(scope="module")
def wrist():
    spec = sea_design.load_spec(REFERENCE)
    ev = sea_design.evaluate(spec)
    return spec, ev, sea_design.SEASystem.from_spec(spec, ev), duty_scenario(spec, ev)


@pytest.fixture(scope="module")
def wrist_run(wrist):
    spec, ev, system, duty = wrist
    return run_duty(system, duty, "dob")


def test_the_wrist_duty_is_its_requirements(wrist):
    _, ev, _, duty = wrist
    own = duty.own.total
    # 3, 2, 1 kg at 0.05 m (heaviest first): m r^2 on top of the output side, m g r of gravity (issue 23).
    np.testing.assert_allclose(duty.payload_mass, [3.0, 2.0, 1.0])
    np.testing.assert_allclose(duty.inertia - own, [7.5e-3, 5.0e-3, 2.5e-3], rtol=1e-12)
    np.testing.assert_allclose(duty.gravity_torque, [1.4715, 0.981, 0.4905], rtol=1e-12)
    sc = duty.scenario
    assert sc.load.gravity_feedforward and sc.load.gravity_torque == pytest.approx(1.4715)
    presses = [p.torque_offset for p in sc.phase if p.torque_offset]
    assert presses == pytest.approx([0.25, 0.5])  # 5 N and 10 N at 5 cm
    swing = next(p for p in sc.phase if p.name == "swing")
    assert swing.duration == pytest.approx(10.0) and swing.target - sc.initial_angle == pytest.approx(math.pi)
    # The largest torque the duty asks is the one the requirements size the joint for: m g r + F r at the end.
    assert duty.peak_torque == pytest.approx(ev.value("requirements.torque"), rel=1e-9)
    assert ev.value("requirements.torque") == pytest.approx(3 * 9.81 * 0.05 + 10 * 0.05)


def test_the_gravity_of_an_inertia_is_its_payloads_up_to_the_heaviest(wrist):
    _, _, _, duty = wrist
    own, r = duty.own.total, 0.05
    # Inside the payload range: the payload m = (I - own)/r^2 hangs at r, m g r (He 2026 Sec. II: 1-3 kg at 5 cm).
    inside = own + np.array([2.5e-3, 6.0e-3, 7.5e-3])
    np.testing.assert_allclose(duty.gravity_at(inside), np.array([1.0, 2.4, 3.0]) * 9.81 * r, rtol=1e-12)
    # Below the output side alone: nothing; past the heaviest payload (a declared stability range reaching to
    # 0.1 kg*m^2): the inertia comes with no more weight than the 3 kg the joint is rated for.
    np.testing.assert_allclose(duty.gravity_at(np.array([0.5 * own, 0.01, 0.1])), [0.0, 1.4715, 1.4715],
                               rtol=1e-12)


def test_profile_peaks_are_the_profiles_own(wrist):
    """PROFILE_PEAKS against finite differences of the sampled profiles themselves."""
    t = np.linspace(0.0, 1.0, 200_001)
    for name in ("minimum-jerk", "cosine"):
        sc = load_scenario({"name": "p", "load": {"inertia": "1e-3 kg*m^2"},
                            "phase": [{"name": "m", "kind": "move", "duration": "1 s", "target": "1 rad",
                                       "profile": name}]})
        theta, _ = reference_trajectory(sc, t)
        v = np.gradient(theta, t)
        a = np.gradient(v, t)
        assert v.max() == pytest.approx(PROFILE_PEAKS[name][0], rel=1e-6), name
        assert np.abs(a[100:-100]).max() == pytest.approx(PROFILE_PEAKS[name][1], rel=1e-3), name


def test_the_motion_is_one_the_motor_follows(wrist):
    spec, ev, _, duty = wrist
    T = 1.0 / spec.controller.sample_rate
    t = np.arange(int(round(duty.scenario.duration / T))) * T
    theta, _ = reference_trajectory(duty.scenario, t)
    v = np.abs(np.gradient(theta, t)).max()
    assert duty.profile == "minimum-jerk"
    assert v == pytest.approx(15 / 8 * math.pi / 10.0, rel=1e-4)  # 1.875 theta / T
    assert v <= VELOCITY_SHARE * ev.value("motor.velocity_limit_output")


def test_output_inertia_against_the_geometry(wrist):
    """The calculators' annuli against the meshes of the same printed parts (trimesh mass properties)."""
    from sea_design.calc.kinematics import planet_spin_per_output, ratio_output_housing
    from sea_design.geometry.parts import module_assembly, module_parts

    spec = wrist[0]
    train = gear_train(spec.gearbox)
    est = output_inertia(spec, train, module_layout(spec, train))
    module = sea_design.evaluate(spec).module
    placed = module_assembly(module_parts(module), module)

    def about_axis(part):  # (own J_zz about the part's centre, m (x^2 + y^2)) in kg*m^2 (mesh in mm)
        mp = part.to_trimesh().mass_properties
        scale = part.density * 1e-15
        cx, cy = mp["center_mass"][:2]
        return scale * mp["inertia"][2, 2], scale * mp["volume"] * (cx * cx + cy * cy)

    carrier = sum(sum(about_axis(placed[n])) for n in ("carrier", "carrier_cap"))
    spin = planet_spin_per_output(train.Zs, train.Zp)
    planets = sum(own * spin**2 + orbit for own, orbit in
                  (about_axis(placed[f"planet_{i + 1}"]) for i in range(train.N)))
    housing = sum(about_axis(placed["gearbox_housing"])) / ratio_output_housing(train.Zs, train.Zr) ** 2
    meshes = carrier + planets + housing
    # Within 5 % on the printed parts (the springs are drawn as solid rods there, not as coils).
    assert est.carrier + est.planets + est.housing == pytest.approx(meshes, rel=0.05)
    assert est.carrier == pytest.approx(carrier, rel=0.05) and est.planets == pytest.approx(planets, rel=0.1)


def test_the_wrist_passes_its_duty(wrist, wrist_run):
    duty = wrist[3]
    checks = {c.id: c for c in duty_checks(duty, wrist_run)}
    assert all(c.ok for c in checks.values()), [(c.id, c.value, c.bound) for c in checks.values() if not c.ok]
    assert set(checks) == {"duty.velocity", "duty.torque_spring", "duty.torque_motor", "duty.stable",
                           "duty.spring_range", "duty.error_band", "duty.saturation"}
    # The band is 2.5 % of the largest output torque (the paper's 0.08 of 3.2 N*m, He 2026 Sec. IV-A).
    assert duty.error_band == pytest.approx(0.025 * wrist[1].value("spring.torque_max_output"))
    assert checks["duty.error_band"].bound == pytest.approx(0.0796, abs=1e-4)


def test_the_press_reaches_the_surface_with_the_required_force(wrist, wrist_run):
    """At the end of each press the surface pushes back with F r: the requirement's 5 and 10 N at 5 cm."""
    duty = wrist[3]
    t, contact = wrist_run.t, wrist_run.signals["tau_contact"]
    bounds = duty.scenario.boundaries()
    for p, t1 in zip(duty.scenario.phase, bounds[1:]):
        if p.torque_offset:
            i = int(np.searchsorted(t, t1)) - 1
            np.testing.assert_allclose(np.abs(contact[:, i]), p.torque_offset, rtol=0.03)


def test_gravity_feedforward_holds_the_target_and_without_it_the_joint_sags_by_mgr_over_kv(wrist):
    spec, ev, system, duty = wrist
    data = duty.scenario.model_dump(mode="json")
    data["contact"], data["phase"] = None, data["phase"][:3]  # pick up, swing, a hold at +90 deg
    for feedforward in (True, False):
        data["load"]["gravity_feedforward"] = feedforward
        run = simulate(system, load_scenario(data), "dob", inertia=duty.inertia, gravity_torque=duty.gravity_torque)
        sag = np.array([m["phases"][-1]["angle_error_end"] for m in run.metrics])
        if feedforward:
            assert np.abs(sag).max() < math.radians(0.05)
        else:  # the impedance loop alone holds m g r with k_v: a steady error of m g r / k_v
            np.testing.assert_allclose(-sag, duty.gravity_torque / ev.value("controller.k_v"), rtol=0.02)


def test_cli_simulate_runs_the_duty_and_writes_it(tmp_path):
    out = tmp_path / "sim"
    res = runner.invoke(app, ["simulate", str(REFERENCE), "--json", "--out", str(out)])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["scenario"] == "duty" and data["passed"] is True
    run = data["scenario_run"]
    assert [m["payload_mass"] for m in run["members"]] == [3.0, 2.0, 1.0]
    assert run["members"][0]["gravity_torque"] == pytest.approx(1.4715)
    assert run["members"][0]["inertia"] == pytest.approx(7.5e-3 + run["own_inertia"]["total"])
    assert run["contact"]["force"] == [5.0, 10.0] and run["motion"]["rotation_time"] == 10.0
    assert len(data["members"]) == 3 and all(m["metrics"]["stable"] for m in data["members"])
    assert {c["id"] for c in data["checks"]} >= {"duty.error_band", "duty.spring_range", "duty.stable"}
    assert json.loads((out / "metrics.json").read_text())["scenario_run"] == run
    text = runner.invoke(app, ["simulate", str(REFERENCE)]).stdout
    assert "payload 1..3 kg at 50 mm" in text and "gravity 0.4905..1.472 N*m" in text
    assert "-90 -> +90 deg in 10 s" in text and "press 0.25, 0.5 N*m" in text


def test_gravity_beyond_the_spring_fails_with_numbers(write_spec):
    """8 kg at 5 cm: 3.92 N*m of gravity + 0.5 N*m of contact, more than the 3.19 N*m spring range."""
    spec = write_spec(('payload_mass_max = "3 kg"', 'payload_mass_max = "8 kg"'))
    res = runner.invoke(app, ["simulate", str(spec)])
    assert res.exit_code == 1, res.output
    assert "Traceback" not in res.output
    assert "FAIL duty.torque_spring: 4.424 > 3.1853 N*m" in res.stdout
    assert "FAIL duty.torque_motor: 4.424 > 2.5 N*m" in res.stdout


def test_a_rotation_too_fast_for_the_motor_names_the_time_it_needs(write_spec):
    spec = write_spec(('rotation_time = "10 s"', 'rotation_time = "0.3 s"'))
    res = runner.invoke(app, ["simulate", str(spec), "--json"])
    assert res.exit_code == 1 and "Traceback" not in res.output
    check = next(c for c in json.loads(res.stdout)["checks"] if c["id"] == "duty.velocity")
    # The cosine (the faster of the two smooth profiles) peaks at pi/2 x pi / 0.3 s; 60 % of 5.2 rad/s allowed.
    assert not check["ok"] and check["value"] == pytest.approx(math.pi / 2 * math.pi / 0.3)
    need = math.pi / 2 * math.pi / (0.6 * 5.2)
    assert f"requirements.rotation_time must be at least {need:.3g} s" in check["text"]


def test_paper_scenario_is_still_the_default_of_nothing_but_available(wrist):
    """`--scenario paper` runs He 2026 Sec. IV-A as before (tests/test_simulation.py holds its figures)."""
    res = runner.invoke(app, ["simulate", str(REFERENCE), "--scenario", "paper", "--json"])
    data = json.loads(res.stdout)
    assert data["scenario"] == "paper" and data["scenario_run"]["members"] == [
        {"inertia": 2.0e-3, "gravity_torque": 0.0}]
    assert "checks" not in data


# --------------------------------------------------------------------------- sea tune over the joint's range


@pytest.fixture(scope="module")
def tuned_on_duty(wrist):
    from sea_design.design import tuning as tu

    spec, ev, _, _ = wrist
    return tu.tune(spec, ev, "dob", maxiter=6)  # the default scenario: the joint's duty


def test_tuning_takes_the_joints_range_from_its_requirements(wrist, tuned_on_duty):
    _, _, _, duty = wrist
    r = tuned_on_duty
    assert r.met, [(c.id, c.value, c.bound) for c in r.binding]
    # margin over the payloads (1-3 kg x (5 cm)^2 plus the output side), stability also with no payload
    assert r.range.margin_inertia == pytest.approx((2.5e-3 + duty.own.total, 7.5e-3 + duty.own.total))
    assert r.range.inertia == pytest.approx((duty.own.total, 7.5e-3 + duty.own.total))
    assert r.range.contact_stiffness == pytest.approx((duty.scenario.contact.stop_stiffness,) * 2)
    assert r.range.error_band == pytest.approx(duty.error_band)
    assert r.to_dict()["range"]["sources"]["margin"].startswith("the joint's duty")


@pytest.mark.slow
def test_tuned_gains_rechecked_on_the_joints_range(wrist, tuned_on_duty):
    """The guarantees, re-checked by other means: the continuous-time linear model (control/linear.py) over the
    margin range, and the duty's own checks in the simulator."""
    from sea_design.control import linear

    spec, ev, system, duty = wrist
    g = tuned_on_duty.after.gains
    tuned = system.with_(k=g.k, alpha=g.alpha, zeta=g.zeta)
    rng = tuned_on_duty.range
    for m_e in np.geomspace(*rng.margin_inertia, 4):
        for k_env in (0.0, rng.contact_stiffness[1]):
            rep = linear.loop_report("dob", tuned, float(m_e), k_env * rng.contact_damping_fraction, k_env)
            assert rep.stable, (m_e, k_env)
            if rep.phase_margin is None:  # (nearly) undamped poles on the imaginary axis: no margin defined
                assert "undamped" in rep.margin_note, (m_e, k_env, rep.margin_note)
            else:
                assert rep.phase_margin >= rng.phase_margin, (m_e, k_env, rep.phase_margin)
    checks = duty_checks(duty, run_duty(tuned, duty, "dob"))
    assert all(c.ok for c in checks), [(c.id, c.value, c.bound) for c in checks if not c.ok]


def test_the_reference_tuned_on_its_duty_still_meets_the_papers_experiment(wrist, tuned_on_duty):
    # He 2026 Sec. IV-A: stable, and within +/-0.08 N*m outside the press at the 1 kHz samples (as
    # tests/test_simulation.py holds the paper's own gains to).
    _, _, system, _ = wrist
    g = tuned_on_duty.after.gains
    m = simulate(system.with_(k=g.k, alpha=g.alpha, zeta=g.zeta), load_scenario("paper"), "dob").metrics[0]
    assert m["verdict"] == "stable"
    for ph in m["phases"]:
        if ph["name"] != "press":
            assert ph["steady_state_error_max_logged"] <= 0.08, ph


# --------------------------------------------------------------------------- joints other than the wrist

REQ = REFERENCE.parent / "requirements"


@pytest.mark.slow
@pytest.mark.parametrize("joint", ["shoulder", "finger"])
def test_a_designed_joint_carries_its_own_duty_and_meets_it(tmp_path, joint):
    """`sea design` then `sea simulate` as a user would: the scenario run is the joint's own (its payloads at its
    radius, its gravity), and the designed module meets it or fails with the binding figure."""
    import tomllib

    out = tmp_path / joint
    res = runner.invoke(app, ["design", str(REQ / f"{joint}.toml"), "--out", str(out)])
    assert res.exit_code == 0, res.output
    req = sea_design.load_spec(out / "spec.toml").requirements
    res = runner.invoke(app, ["simulate", str(out / "spec.toml"), "--json"])
    data = json.loads(res.stdout)
    run = data["scenario_run"]
    given = tomllib.loads((REQ / f"{joint}.toml").read_text())["requirements"]
    assert given["joint_radius"]  # the file's own figures, not the wrist's
    heaviest = run["members"][0]
    assert heaviest["payload_mass"] == pytest.approx(req.payload_mass_max)
    assert heaviest["inertia"] == pytest.approx(req.payload_mass_max * req.joint_radius**2
                                                + run["own_inertia"]["total"], rel=1e-12)
    assert heaviest["gravity_torque"] == pytest.approx(req.payload_mass_max * req.gravity * req.joint_radius)
    failed = [c for c in data["checks"] if not c["ok"]]
    assert res.exit_code == (1 if failed else 0)
    assert not failed, failed  # these modules are designed for their requirements: the duty holds


def test_the_documented_scenario_file_is_the_one_that_runs():
    """docs/how-to/scenarios.md shows specs/scenarios/reach.toml whole, and it runs on the reference (exit 0)."""
    root = REFERENCE.parent.parent
    path = root / "specs" / "scenarios" / "reach.toml"
    assert f"```toml\n{path.read_text()}```" in (root / "docs" / "how-to" / "scenarios.md").read_text()
    res = runner.invoke(app, ["simulate", str(REFERENCE), "--scenario", str(path), "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    # 0.5 kg at 0.1 m: 5e-3 kg*m^2 and 0.4905 N*m, as the file's comments say
    assert data["scenario_run"]["members"] == [{"inertia": 5e-3, "gravity_torque": 0.4905}]
    assert data["scenario_run"]["gravity_feedforward"] is True


def test_a_rotation_too_long_to_simulate_exits_2_naming_the_field(write_spec):
    spec = write_spec(('rotation_time = "10 s"', 'rotation_time = "3000 s"'))
    res = runner.invoke(app, ["simulate", str(spec)])
    assert res.exit_code == 2 and res.stdout == "" and "Traceback" not in res.output
    assert "requirements.rotation_time: 3000 s is longer than a simulated move may be (600 s)" in res.stderr
