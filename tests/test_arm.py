"""`sea arm`'s file model and chain: the loads against hand calculations, the URDF in Pinocchio, bad files.

The references are independent of the code under test: the static moments of a planar arm summed by
hand, the two-link manipulator's equations of motion (Spong, Hutchinson & Vidyasagar, Robot Modeling
and Control, 2006, Sec. 7.4.2), the closed forms of a rod's inertia, numerical derivatives of the
scenario profiles (control/trajectory.py).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pin = pytest.importorskip("pinocchio")

from sea_design.design.arm_chain import ModuleBody, chain_loads, joint_origins, joint_torques, model, urdf  # noqa: E402
from sea_design.spec import SpecError  # noqa: E402
from sea_design.spec.arm import arm_from_dict, arms_folder, load_arm  # noqa: E402

G = 9.81


def _joint(name, axis="horizontal", length="0.2 m", mass="0.1 kg", **extra):
    return {"name": name, "axis": axis, "link_length": length, "link_mass": mass, "rotation_angle": "90 deg",
            "rotation_time": "3 s", "design": {"diameter_max": "90 mm", "length_max": "80 mm"}, **extra}


def _arm(joints, payload=None, **extra):
    return {"format_version": 1, "name": "test-arm", "gravity": f"{G} m/s^2",
            "payload": payload or {"mass_min": "0.1 kg", "mass_max": "0.5 kg", "offset": "5 cm",
                                   "contact_force_min": "0 N", "contact_force_max": "2 N"},
            "joint": joints, **extra}


def _module(mass, diameter=0.08, length=0.065):
    inertia = np.diag([mass * (3 * (diameter / 2) ** 2 + length**2) / 12] * 2 + [mass * (diameter / 2) ** 2 / 2])
    return ModuleBody(mass, inertia, diameter, length)


# --- the file model -------------------------------------------------------------------------------


def test_the_examples_load():
    four = load_arm(arms_folder() / "four_joint.toml")
    coil = load_arm(arms_folder() / "coil.toml")
    assert [j.name for j in four.joint] == [j.name for j in coil.joint] == ["base", "shoulder", "elbow", "wrist"]
    assert [j.axis for j in four.joint] == ["vertical", "horizontal", "horizontal", "horizontal"]
    # the paper's coil: 1-3 kg, 5-10 N (He 2026, Sec. II; shared/reference-figures.md)
    assert (coil.payload.mass_min, coil.payload.mass_max) == (1.0, 3.0)
    assert (coil.payload.contact_force_min, coil.payload.contact_force_max) == (5.0, 10.0)


@pytest.mark.parametrize("change, joint, field", [
    (lambda a: a.update(joint=[]), None, "joint"),
    (lambda a: a["joint"][1].update(link_mass="-0.1 kg"), "elbow", "link_mass"),
    (lambda a: a["joint"][1].update(rotation_angle="0 deg"), "elbow", "rotation_angle"),
    (lambda a: a["joint"][0].update(axis="diagonal"), "shoulder", "axis"),
    (lambda a: a["joint"][1].update(rotation_time="0 s"), "elbow", "rotation_time"),
    (lambda a: a["joint"][1].update(link_length="12"), "elbow", "link_length"),
    (lambda a: a["joint"][0].update(linkmass="1 kg"), "shoulder", "linkmass"),
    (lambda a: a["joint"][1].update(requirements={"joint_radius": "1 m"}), "elbow", "requirements"),
    (lambda a: a["joint"][1].update(angle_min="10 deg", angle_max="60 deg"), "elbow", "rotation_angle"),
])
def test_a_bad_arm_file_names_the_joint_and_the_field(change, joint, field):
    data = _arm([_joint("shoulder"), _joint("elbow")])
    change(data)
    with pytest.raises(SpecError) as err:
        arm_from_dict(data, "arm.toml")
    text = str(err.value)
    assert text.startswith("arm.toml: ")
    assert field in text
    if joint is not None:
        assert f"joint {joint!r}" in text


def test_two_joints_of_one_name_are_refused():
    with pytest.raises(SpecError, match="'elbow': name: used by two joints"):
        arm_from_dict(_arm([_joint("elbow"), _joint("elbow")]))


def test_a_payload_range_out_of_order_names_both_fields():
    data = _arm([_joint("a")], {"mass_min": "2 kg", "mass_max": "1 kg", "offset": "0 m"})
    with pytest.raises(SpecError, match=r"payload.mass_min \(2 kg\) must not exceed payload.mass_max"):
        arm_from_dict(data)


def test_a_joints_design_table_is_checked_as_sea_design_checks_it(tmp_path):
    from sea_design.design.arm import read_arm

    bad = _arm([_joint("shoulder"), _joint("wrist", design={"length_max": "80 mm", "objective": "speed"},
                                            motor={"rated_torqe": "1 N*m"})])
    path = tmp_path / "arm.toml"
    import tomlkit

    path.write_text(tomlkit.dumps(bad))
    with pytest.raises(SpecError) as err:
        read_arm(path)
    lines = str(err.value).splitlines()
    assert any("joint 'wrist'" in ln and "design.diameter_max: required field is missing" in ln for ln in lines)
    assert any("joint 'wrist'" in ln and "design.objective" in ln for ln in lines)
    assert any("joint 'wrist'" in ln and "motor.rated_torqe: unknown key" in ln for ln in lines)


@settings(max_examples=40, deadline=None)
@given(st.floats(0.0, 50.0), st.floats(0.0, 3.0))
def test_link_quantities_parse_to_si(mass_g, length_m):
    arm = arm_from_dict(_arm([_joint("a", length=f"{length_m * 100!r} cm", mass=f"{mass_g!r} g")]))
    assert arm.joint[0].link_mass == pytest.approx(mass_g * 1e-3, rel=1e-12, abs=1e-15)
    assert arm.joint[0].link_length == pytest.approx(length_m, rel=1e-12, abs=1e-15)


# --- the chain against hand calculations ----------------------------------------------------------


PLANAR = _arm([_joint("shoulder", length="0.25 m", mass="0.2 kg"), _joint("elbow", length="0.2 m", mass="0.15 kg"),
               _joint("wrist", length="0.04 m", mass="0.03 kg")])


def test_static_torques_of_a_planar_arm_stretched_level_match_the_hand_sum():
    """Each joint holds the moments of everything after it: sum of m g x, x measured from its axis."""
    arm = arm_from_dict(PLANAR)
    mods = {"shoulder": _module(0.5), "elbow": _module(0.45), "wrist": _module(0.4)}
    L1, L2, L3, a = 0.25, 0.2, 0.04, 0.05
    m_p = 0.5
    # (mass, x from the shoulder's axis): links at their middles, modules on their axes, the payload
    bodies = [(0.2, L1 / 2), (0.15, L1 + L2 / 2), (0.03, L1 + L2 + L3 / 2), (0.45, L1), (0.4, L1 + L2),
              (m_p, L1 + L2 + a)]
    axes = [0.0, L1, L1 + L2]
    hand = [G * sum(m * (x - xa) for m, x in bodies if x > xa) for xa in axes]
    loads = chain_loads(arm, mods)
    assert [L.gravity for L in loads] == pytest.approx(hand, rel=1e-9)
    static = joint_torques(arm, mods, np.zeros(3), np.zeros(3), np.zeros(3))
    assert np.abs(static) == pytest.approx(hand, rel=1e-9)
    for L in loads:
        assert L.pose == pytest.approx([0.0, 0.0, 0.0], abs=1e-9)  # the worst pose is the stretched one
        assert sum(L.gravity_parts.values()) == pytest.approx(L.gravity, rel=1e-9)
    assert loads[0].gravity_parts["payload"] == pytest.approx(G * m_p * (L1 + L2 + a), rel=1e-9)
    assert loads[0].gravity_parts["modules"] == pytest.approx(G * (0.45 * L1 + 0.4 * (L1 + L2)), rel=1e-9)
    # the contact force in its worst direction, at the payload's reach
    assert [L.contact for L in loads] == pytest.approx([2.0 * (L1 + L2 + a - x) for x in axes], rel=1e-9)


def test_adding_mass_to_the_wrist_module_raises_each_joint_before_it_by_m_g_l():
    arm = load_arm(arms_folder() / "four_joint.toml")
    mods = {j.name: _module(0.45) for j in arm.joint}
    before = chain_loads(arm, mods)
    extra = 0.2
    after = chain_loads(arm, {**mods, "wrist": _module(0.45 + extra)})
    j = {x.name: x for x in arm.joint}
    rise = {L0.name: L1.gravity - L0.gravity for L0, L1 in zip(before, after)}
    assert rise["shoulder"] == pytest.approx(extra * G * (j["shoulder"].link_length + j["elbow"].link_length),
                                             rel=1e-9)
    assert rise["elbow"] == pytest.approx(extra * G * j["elbow"].link_length, rel=1e-9)
    assert rise["wrist"] == pytest.approx(0.0, abs=1e-12)  # a module on its own axis does not load it
    assert rise["base"] == pytest.approx(0.0, abs=1e-12)  # a vertical axis carries no weight


def _two_link(q, v, a, m1, l1, m2, l2, mp):
    """Spong et al. (2006) Sec. 7.4.2: planar elbow manipulator, angles from the horizontal, counter-clockwise,
    gravity down; link 2 carries a point payload at its end (lumped into link 2's mass properties)."""
    lc1, I1 = l1 / 2, m1 * l1**2 / 12
    M2 = m2 + mp
    lc2 = (m2 * l2 / 2 + mp * l2) / M2
    I2 = m2 * l2**2 / 12 + m2 * (l2 / 2 - lc2) ** 2 + mp * (l2 - lc2) ** 2
    c2 = math.cos(q[1])
    d11 = m1 * lc1**2 + M2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I1 + I2
    d12 = M2 * (lc2**2 + l1 * lc2 * c2) + I2
    d22 = M2 * lc2**2 + I2
    h = -M2 * l1 * lc2 * math.sin(q[1])
    phi1 = (m1 * lc1 + M2 * l1) * G * math.cos(q[0]) + M2 * lc2 * G * math.cos(q[0] + q[1])
    phi2 = M2 * lc2 * G * math.cos(q[0] + q[1])
    return np.array([d11 * a[0] + d12 * a[1] + 2 * h * v[0] * v[1] + h * v[1] ** 2 + phi1,
                     d12 * a[0] + d22 * a[1] - h * v[0] ** 2 + phi2])


@pytest.mark.parametrize("q, v, a", [((0.3, -0.8), (1.2, -0.5), (2.0, 3.0)), ((-1.1, 2.0), (-0.4, 2.5), (-1.5, 0.7)),
                                     ((0.0, 0.0), (0.0, 0.0), (0.0, 0.0))])
def test_inverse_dynamics_of_a_moving_two_link_arm_match_the_hand_derived_equations(q, v, a):
    m1, l1, m2, l2, mp = 0.4, 0.3, 0.25, 0.2, 0.6
    arm = arm_from_dict(_arm([_joint("shoulder", length=f"{l1} m", mass=f"{m1} kg"),
                              _joint("elbow", length=f"{l2} m", mass=f"{m2} kg")],
                             {"mass_min": "0 kg", "mass_max": f"{mp} kg", "offset": f"{l2} m"}))
    ours = joint_torques(arm, {}, q, v, a)
    # our pitch axes are +y: a positive angle turns the link down, so Spong's angles are ours negated and
    # his torques (counter-clockwise) are ours negated
    hand = -_two_link(-np.array(q), -np.array(v), -np.array(a), m1, l1, m2, l2, mp)
    assert ours == pytest.approx(hand, rel=1e-9, abs=1e-12)


def test_inertial_torque_is_the_peak_acceleration_times_the_largest_inertia():
    from sea_design.calc.motion import peak_acceleration_move

    arm = arm_from_dict(_arm([_joint("elbow", length="0.3 m", mass="0.4 kg")],
                             {"mass_min": "0.1 kg", "mass_max": "0.5 kg", "offset": "0.3 m"}))
    (load,) = chain_loads(arm, {})
    inertia = 0.4 * 0.3**2 / 3 + 0.5 * 0.3**2  # rod about its end, point payload at the end
    assert load.inertia_max == pytest.approx(inertia, rel=1e-9)
    assert load.inertia == pytest.approx(inertia * peak_acceleration_move(math.pi / 2, 3.0), rel=1e-9)
    assert load.inertia_min == pytest.approx(0.4 * 0.3**2 / 3 + 0.1 * 0.3**2, rel=1e-9)


def test_a_limited_range_moves_the_worst_pose_to_its_nearest_end():
    arm = arm_from_dict(_arm([_joint("shoulder", length="0.3 m", mass="0.2 kg", angle_min="30 deg",
                                     angle_max="150 deg")],
                             {"mass_min": "0 kg", "mass_max": "0.5 kg", "offset": "0.3 m"}))
    (load,) = chain_loads(arm, {})
    assert load.gravity == pytest.approx(G * (0.2 * 0.15 + 0.5 * 0.3) * math.cos(math.radians(30)), rel=1e-6)
    assert math.degrees(abs(load.pose[0])) == pytest.approx(30.0, abs=1e-3)


def test_a_vertical_base_carries_no_weight_and_turns_the_stretched_arm():
    arm = load_arm(arms_folder() / "four_joint.toml")
    mods = {j.name: _module(0.45) for j in arm.joint}
    base = chain_loads(arm, mods)[0]
    assert base.gravity == pytest.approx(0.0, abs=1e-12)
    pts = joint_origins(arm)
    reach = math.hypot(pts[-1][0], pts[-1][1])  # the payload's distance from the vertical axis, stretched
    assert base.lever == pytest.approx(reach, rel=1e-9)
    assert base.contact == pytest.approx(arm.payload.contact_force_max * reach, rel=1e-9)


def test_the_urdf_loads_in_pinocchio_with_every_mass():
    arm = load_arm(arms_folder() / "four_joint.toml")
    mods = {j.name: _module(0.3 + 0.05 * k) for k, j in enumerate(arm.joint)}
    mdl = pin.buildModelFromXML(urdf(arm, mods))
    assert mdl.nq == len(arm.joint)
    total = sum(m.mass for m in mods.values()) + sum(j.link_mass for j in arm.joint)
    assert sum(mdl.inertias[i].mass for i in range(mdl.njoints)) == pytest.approx(total, rel=1e-9)
    # the payload is a frame, not a mass; with it the model is the one the loads use
    assert sum(i.mass for i in model(arm, mods, 3.0).inertias) == pytest.approx(total + 3.0, rel=1e-9)
    assert mdl.existFrame("payload")
    assert list(mdl.lowerPositionLimit) == pytest.approx([j.angle_min for j in arm.joint])


# --- the motion profile ------------------------------------------------------------------------------


@pytest.mark.parametrize("profile", ["minimum-jerk", "cosine"])
def test_peak_acceleration_and_velocity_match_the_scenario_profiles_derivatives(profile):
    from sea_design.calc.motion import peak_acceleration_move, peak_velocity_move
    from sea_design.control.trajectory import reference_trajectory
    from sea_design.spec.scenario import load_scenario

    angle, T = math.radians(120), 4.0
    sc = load_scenario({"name": "move", "load": {"inertia": "1e-3 kg*m^2"},
                        "phase": [{"name": "m", "kind": "move", "duration": f"{T} s", "target": "120 deg",
                                   "profile": profile}]})
    t = np.linspace(0.0, T, 40_001)
    theta, _ = reference_trajectory(sc, t)
    v = np.gradient(theta, t)
    acc = np.gradient(v, t)
    assert np.max(np.abs(v)) == pytest.approx(peak_velocity_move(angle, T, profile), rel=1e-6)
    assert np.max(np.abs(acc[10:-10])) == pytest.approx(peak_acceleration_move(angle, T, profile), rel=1e-3)


# --- sea design's ranking shortcut ------------------------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 3000), st.integers(0, 10_000), st.integers(1, 5), st.floats(-3, 4))
def test_the_limited_ranking_is_the_full_rankings_head(n, seed, digits, exponent):
    from sea_design.design.synthesis import _rank_key

    rng = np.random.default_rng(seed)
    v = np.round(rng.uniform(0.5, 20, n) * 10**exponent, digits)
    robust = np.round(rng.uniform(0, 1, n), 2)
    fig = {"power_density": v, "mass": v, "stiffness": v}
    for objective in ("power_density", "mass", "stiffness"):
        full = np.lexsort((-robust, np.array([float(f"{x:.4g}") for x in
                                              {"power_density": -v, "mass": v, "stiffness": -v}[objective]])))
        assert np.array_equal(_rank_key(objective, fig, robust, 200), full[:200])


def test_the_arm_schema_lists_every_joint_field_and_spec_section():
    from sea_design.spec.arm import FIXABLE, Joint, arm_json_schema

    props = arm_json_schema()["$defs"]["Joint"]["properties"]
    assert set(props) == (set(Joint.model_fields) - {"fixed"}) | set(FIXABLE)
    assert "print" in props and "motor" in props and "requirements" not in props


def test_the_coil_examples_wrist_carries_the_papers_torques():
    """He 2026 Sec. II (shared/reference-figures.md): 3 kg at 5 cm, 1.47 N*m; 10 N at 5 cm, 0.50 N*m."""
    arm = load_arm(arms_folder() / "coil.toml")
    wrist = chain_loads(arm, {})[-1]
    assert wrist.gravity_parts["payload"] == pytest.approx(3 * 9.81 * 0.05, rel=1e-9)
    assert wrist.contact == pytest.approx(0.50, rel=1e-9)
    assert wrist.gravity_parts["modules"] == 0.0


def test_the_payload_lever_brings_the_requirement_down_to_what_the_best_module_gives():
    """The lever's payload, put back into the chain, makes the joint need exactly the best design's torque."""
    import re
    from pathlib import Path

    from sea_design.design.arm import JointOutcome, arm_levers
    from sea_design.design.synthesis import Result

    arm = load_arm(arms_folder() / "coil.toml")
    mods = {j.name: _module(0.45) for j in arm.joint}
    loads = chain_loads(arm, mods)
    reach = 4.3125  # the motor-limited torque of the best design (a WLG-75-R through 1/4)
    binding = [{"check": "requirements.torque_motor", "value": 2.1, "best_value": reach, "needed": 6.5},
               {"check": "requirements.torque_spring", "value": 0.5}]  # no better spring found: not a bound
    outcome = JointOutcome(arm.joint[2], loads[2], Result(None, False, None, None, {}, [], binding), mods["elbow"],
                           Path("."))
    (lever,) = arm_levers(arm, 2, outcome, mods)
    mass = float(re.search(r"payload.mass_max to at most ([0-9.]+) kg", lever).group(1))
    lighter = arm.model_copy(update={"payload": arm.payload.model_copy(update={"mass_max": mass})})
    assert chain_loads(lighter, mods)[2].torque_required == pytest.approx(reach, rel=2e-3)  # 3 digits printed


def test_a_sweep_that_does_not_settle_is_reported_with_each_moving_joints_history():
    from sea_design.design.arm import TOLERANCE, ArmResult, _non_convergence, _unchanged

    assert _unchanged(2.0, 2.0 * (1 + TOLERANCE * 0.99)) and not _unchanged(2.0, 2.0 * (1 + TOLERANCE * 1.01))
    arm = arm_from_dict(PLANAR)
    res = ArmResult(arm, [], 6, False, {"shoulder": [2.0, 2.6, 2.0], "elbow": [1.0, 1.0, 1.0], "wrist": [0.1]}, [])
    text = _non_convergence(res)
    assert "after 6 sweeps" in text and "shoulder: 2, 2.6, 2 N*m" in text
    assert "elbow" not in text and "wrist" not in text


def test_a_vertical_joint_after_a_pitch_joint_carries_weight_where_the_pitch_joint_tilts_it():
    """A wrist turning about the vertical, its payload 5 cm across its axis: level, no torque; tipped 90 deg by
    the shoulder, the payload's whole weight at 5 cm; within 5 deg of level, m g a sin(5 deg)."""
    m_p, a = 0.5, 0.05
    payload = {"mass_min": "0 kg", "mass_max": f"{m_p} kg", "offset": f"{a} m"}
    free = arm_from_dict(_arm([_joint("shoulder"), _joint("wrist", axis="vertical", length="0 m", mass="0 kg")],
                              payload))
    assert free.along_axis(0) is False and free.along_axis(1) is False
    assert joint_torques(free, {}, [0.0, 0.3], [0, 0], [0, 0])[1] == pytest.approx(0.0, abs=1e-12)
    assert chain_loads(free, {})[1].gravity == pytest.approx(m_p * G * a, rel=1e-6)
    held = arm_from_dict(_arm([_joint("shoulder", angle_min="-5 deg", angle_max="5 deg", rotation_angle="10 deg"),
                               _joint("wrist", axis="vertical", length="0 m", mass="0 kg")], payload))
    assert chain_loads(held, {})[1].gravity == pytest.approx(m_p * G * a * math.sin(math.radians(5)), rel=1e-6)


# --- a light joint's controller over the range sea arm declares ------------------------------------------------


def test_a_soft_light_joint_runs_stable_over_the_declared_range_past_its_payloads(write_spec):
    """The light joints of the four-joint example (k_s 1.1-2.1 N*m/rad, 0.05-0.2 kg at 5 cm) get the reference's
    stability range 1e-4..0.1 kg*m^2 from sea arm (tuning_range). An inertia past the heaviest payload's must not
    come with the weight of a payload 200 times heavier (0.1 kg*m^2 at 5 cm is 40 kg): the spring driven past its
    range is an overload the simulator calls 'diverged', not an instability of the gains. The reference's gains
    (He 2026 Sec. III-B, IV-A) on the reference module with the arm wrist's soft spring (0.28 N/mm) run stable at
    every inertia of the grid, and no run carries more gravity than the 0.2 kg payload's m g r."""
    import sea_design
    from sea_design.control.duty import resolve_scenario
    from sea_design.design import tuning as tu

    path = write_spec(('payload_mass_min = "1 kg"', 'payload_mass_min = "0.05 kg"'),
                      ('payload_mass_max = "3 kg"', 'payload_mass_max = "0.2 kg"'),
                      ('contact_force_min = "5 N"', 'contact_force_min = "0 N"'),
                      ('contact_force_max = "10 N"', 'contact_force_max = "1 N"'),
                      ('rate = "4.3 N/mm"', 'rate = "0.2811 N/mm"'), ('wire_diameter = "0.9 mm"', 'wire_diameter = "0.63 mm"'),
                      ('mean_diameter = "6.0 mm"', 'mean_diameter = "7.25 mm"'), ('active_coils = 6.0', 'active_coils = 12.5'),
                      ('total_coils = 8.0 ', 'total_coils = 14.5 '), ('free_length = "14.8 mm"', 'free_length = "17.6 mm"'),
                      ('[controller]', '[controller]\ntuning_inertia_min = "1e-4 kg*m^2"\ntuning_inertia_max = "0.1 kg*m^2"'))
    spec = sea_design.load_spec(path)
    ev = sea_design.evaluate(spec)
    assert 1.0 < ev.value("spring.stiffness_output") < 2.2  # as soft as the example's base and wrist
    duty, _ = resolve_scenario(spec, ev, "duty")
    rng = tu.TuningRange.from_spec(spec, duty)
    assert rng.inertia == pytest.approx((1e-4, 0.1))
    assert float(np.max(duty.gravity_at(rng.inertias()))) == pytest.approx(0.2 * 9.81 * 0.05, rel=1e-12)
    system = sea_design.SEASystem.from_spec(spec, ev)
    scen, sweep, _ = tu.simulate_candidate(system, duty.scenario, "dob", rng, duty)
    assert scen["stable"]
    assert [v for _, _, v in sweep] == ["stable"] * len(rng.inertias())
