"""The design checks (calc/checks.py) against references worked outside them: EN 13906-1's solid length and
coil gaps by hand, virtual work through the gearbox, the mean tangent rate integrated over the element's
curve, the ring's wall measured on the printed section the geometry builds, the first-order torque loop's
pole, the sampling theorem, the MRI inventory summed by hand from ISO 4762 screw proportions.

Cheap (one reference evaluation, a few small batches): `mutation/run.py` runs calc/checks.py's mutants on it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sea_design import evaluate, evaluate_batch
from sea_design.spec import load_spec, reference_spec_path


@pytest.fixture(scope="module")
def spec():
    return load_spec(reference_spec_path())


@pytest.fixture(scope="module")
def ref(spec):
    return evaluate(spec)


def test_solid_margin_bound_is_en13906_by_hand(spec, ref):
    # EN 13906-1 (2013), Eq. (41) and (43): ground ends, L_c = n_t d; the sum of the minimum coil gaps
    # S_a = (0.0015 D^2 / d + 0.1 d) n (D, d in mm). Reference spring: 8 x 0.9 = 7.2 mm;
    # (0.0015 x 36 / 0.9 + 0.09) x 6 = 0.9 mm: 8.1 mm.
    se = spec.spring_element
    D, d = se.mean_diameter * 1e3, se.wire_diameter * 1e3
    bound = (se.total_coils * d + (0.0015 * D**2 / d + 0.1 * d) * se.active_coils) * 1e-3
    assert bound == pytest.approx(8.1e-3, abs=1e-9)
    assert ref.check("spring.solid_margin").bound == pytest.approx(bound, rel=1e-12)
    assert ref.check("spring.solid_margin").value == pytest.approx(ref.value("spring.length_min"), rel=1e-12)


def test_buckling_bound_is_en13906_pivoted_ends(spec):
    # EN 13906-1 Eq. (53): s_K = L0 / (2 (1 - G/E)) * [1 - sqrt(1 - (1 - G/E) / (1/2 + G/E) * (pi D / (nu L0))^2)],
    # both ends pivoted: nu = 1. The reference spring (L0/D = 2.47) cannot buckle; a 30 mm one can.
    se = spec.spring_element
    L0, D, G, E = 0.030, se.mean_diameter, se.shear_modulus, se.elastic_modulus
    r = G / E
    s_K = L0 / (2 * (1 - r)) * (1 - math.sqrt(1 - (1 - r) / (0.5 + r) * (math.pi * D / (1.0 * L0)) ** 2))
    res = evaluate_batch({"spring_element.free_length": [se.free_length, L0]}, spec)
    bound = res.check("spring.buckling").bound
    assert math.isinf(bound[0])
    assert bound[1] == pytest.approx(s_K, rel=1e-12)


def test_output_figures_by_virtual_work(ref, spec):
    # Input held, the gearbox is a lever between housing and output: the work at full deflection is the same
    # in both frames (torque x angle), and the output angle is N_o^h times the housing's.
    tau_h, tau_o = ref.value("spring.torque_max_housing"), ref.value("spring.torque_max_output")
    th_h, th_o = spec.spring_element.range, ref.value("spring.deflection_max_output")
    N_oh = spec.gearbox.ring_teeth / (spec.gearbox.sun_teeth + spec.gearbox.ring_teeth)  # Willis, sun held
    assert tau_o * th_o == pytest.approx(tau_h * th_h, rel=1e-12)
    assert th_o == pytest.approx(N_oh * th_h, rel=1e-12)
    # The housing torque at full deflection is the smaller of the two ends' (the element's curve, both ways).
    c = ref.curve
    ends = [abs(float(np.interp(s * th_h, c.theta, c.torque))) for s in (-1, 1)]
    assert tau_h == pytest.approx(min(ends), rel=1e-6)


def test_housing_rate_is_the_mean_tangent_rate(ref, spec):
    # The housing rate over the range is the torque span over the angle span: the tangent rate of the element's
    # curve integrated over +-range (trapezoid on its 2,001 angles) over 2 x range.
    c = ref.curve
    mean = np.trapezoid(c.rate, c.theta) / (c.theta[-1] - c.theta[0])
    assert c.theta[-1] == pytest.approx(spec.spring_element.range) and c.theta[0] == pytest.approx(-c.theta[-1])
    assert ref.value("spring.stiffness_housing") == pytest.approx(mean, rel=1e-4)
    assert ref.value("spring.rate_min") == pytest.approx(float(np.min(c.rate)), rel=1e-4)
    assert ref.value("spring.rate_max") == pytest.approx(float(np.max(c.rate)), rel=1e-4)


def test_rate_agreement_is_the_relative_difference(spec):
    # EN 13906-1 Eq. (9), k = G d^4 / (8 D^3 n): 68e9 x 0.9^4 / (8 x 6^3 x 6) = 4.305 N/mm against the catalogue's
    # 4.3 N/mm; a catalogue rate 10 % off fails the 5 % agreement.
    se = spec.spring_element
    k = se.shear_modulus * se.wire_diameter**4 / (8 * se.mean_diameter**3 * se.active_coils)
    res = evaluate_batch({"spring_element.rate": [se.rate, 1.1 * se.rate, 0.9 * se.rate]}, spec)
    c = res.check("spring.rate_agreement")
    expected = [abs(k - r) / r for r in (se.rate, 1.1 * se.rate, 0.9 * se.rate)]
    assert list(c.value) == pytest.approx(expected, rel=1e-9)
    assert list(c.ok) == [True, False, False]


def test_captured_springs_pull_by_rate_times_stretch(ref, spec):
    # A captured spring stretched past its free length pulls with rate x stretch (Hooke); the end coils,
    # (n_t - n) / 2 per end, screwed on their plugs, hold it with the safety factor.
    se = spec.spring_element
    stretch = ref.value("spring.extension_max")
    assert stretch == pytest.approx(max(0.0, float(np.max(ref.curve.length)) - se.free_length), rel=1e-9)
    assert ref.value("spring.tension_max") == pytest.approx(se.rate * stretch, rel=1e-12)
    c = ref.check("spring.end_coil_hold")
    assert c.bound == pytest.approx(se.rate * stretch, rel=1e-12)
    assert c.value * spec.gearbox.safety_factor == pytest.approx(ref.value("spring.end_coil_hold"), rel=1e-12)
    assert "1 coil(s) per end" in c.text  # (8 - 6) / 2


def test_ring_wall_is_measured_on_the_printed_ring(spec, ref):
    # layout's ring wall (housing radius less the ring's root radius) against the printed ring section the
    # geometry builds (the shaper-cut internal profile inside the housing's outer radius, offset by manifold3d
    # by half the print clearance into the material): its outer radius less the tooth spaces' largest radius.
    import manifold3d as m3

    from sea_design.calc.layout import module_layout
    from sea_design.calc.planetary import gear_train
    from sea_design.geometry.parts import _gears
    from sea_design.geometry.profiles import internal_profile

    train = gear_train(spec.gearbox)
    L = module_layout(spec, train)
    tol = 0.05  # mm: a coarse section (the wall's mutants move it by millimetres), a fraction of a second to cut
    ring = internal_profile(_gears(train)[2], L.housing_r * 1e3, tol).offset(-L.c * 1e3 / 2, m3.JoinType.Round)
    radii = [np.hypot(p[:, 0], p[:, 1]) for p in ring.to_polygons()]
    inner = min(radii, key=lambda r: r.mean())  # the toothed contour
    outer = max(radii, key=lambda r: r.mean())
    printed_wall = float(outer.max() - inner.max())  # both contours offset by c/2 into the material
    c_mm = L.c * 1e3
    assert ref.check("gearbox.ring_wall").value * 1e3 == pytest.approx(printed_wall + c_mm, abs=2 * tol)


def test_torque_loop_gain_places_its_pole_at_the_bandwidth(ref, spec):
    # The torque loop under the motor's velocity loop: tau = k_s theta, theta' = k (tau_d - tau), so
    # tau / tau_d = k k_s / (s + k k_s): one pole at -k k_s, which the designed bandwidth sets; the time constant
    # is its inverse. Virtual stiffness and damping are the spec's fractions of k_s.
    ctl, k_s = spec.controller, ref.value("spring.stiffness_output")
    k = ref.value("controller.k")
    pole = np.roots([1.0, k * k_s])[0]
    assert -pole == pytest.approx(ctl.torque_bandwidth, rel=1e-12)
    assert ref.value("controller.time_constant") == pytest.approx(1 / -pole, rel=1e-12)
    assert ref.value("controller.k_v") / k_s == pytest.approx(ctl.impedance_stiffness_fraction, rel=1e-12)
    assert ref.value("controller.b_v") / k_s == pytest.approx(ctl.impedance_damping_fraction, rel=1e-12)


def test_nyquist_bound_is_half_the_sample_rate(ref, spec):
    # Shannon: a loop sampled at f_s resolves up to f_s / 2 Hz, i.e. 2 pi f_s / 2 rad/s.
    c = ref.check("controller.nyquist")
    assert c.bound == pytest.approx(2 * math.pi * spec.controller.sample_rate / 2, rel=1e-12)
    assert c.value == spec.motor.velocity_bandwidth and c.kind == "<="


def test_encoder_resolution_in_output_terms(ref, spec):
    # One of cpr x decoding counts per turn on the housing; the output turns N_o^h of it (sun held), and one
    # count is k_h x step of housing torque, 1 / N_o^h of it at the output.
    enc, gb = spec.encoder, spec.gearbox
    step = 2 * math.pi / (enc.cpr * enc.decoding)
    N_oh = gb.ring_teeth / (gb.sun_teeth + gb.ring_teeth)
    assert ref.value("encoder.counts_per_rev") == enc.cpr * enc.decoding == 40000  # Sec. II-C
    assert ref.value("encoder.angle_resolution_output") == pytest.approx(step * N_oh, rel=1e-12)
    assert ref.value("encoder.torque_resolution_output") == pytest.approx(
        ref.value("spring.stiffness_housing") * step / N_oh, rel=1e-12)


def test_metal_inventory_by_hand(ref, spec):
    # He et al. 2026, Sec. II-D: the springs and the screws are the only metal. 4 springs of 0.9 mm SS 316 wire,
    # 8 turns on 6 mm: 4 x pi 0.9^2/4 x pi 6 x 8 = 383.7 mm^3. Twelve M3 screws (ISO 4762: head 1.5 d across,
    # d high), 8 of 8 mm and 4 of 12 mm: shank pi 1.5^2 L plus a pi 2.25^2 x 3 mm^3 head each. Density 8.0 g/cm^3.
    springs = 4 * math.pi * 0.9**2 / 4 * math.pi * 6.0 * 8
    head = math.pi * 2.25**2 * 3.0
    screws = 8 * (math.pi * 1.5**2 * 8 + head) + 4 * (math.pi * 1.5**2 * 12 + head)
    assert ref.value("mri.metal_volume_springs") * 1e9 == pytest.approx(springs, rel=1e-9)
    assert ref.value("mri.metal_volume_fasteners") * 1e9 == pytest.approx(screws, rel=1e-9)
    assert ref.value("mri.metal_volume") * 1e9 == pytest.approx(springs + screws, rel=1e-9)
    assert ref.value("mri.metal_mass") * 1e3 == pytest.approx((springs + screws) * 1e-3 * 8.0, rel=1e-9)


def test_base_and_tip_diameters_of_every_gear(ref, spec):
    # Base circle d_b = m z cos(alpha) (ISO 21771) for sun, planet and ring; the tips outside the roots on the
    # external gears and inside them on the ring.
    gb = spec.gearbox
    for name, z in (("sun", gb.sun_teeth), ("planet", gb.planet_teeth), ("ring", gb.ring_teeth)):
        assert ref.value(f"gearbox.base_diameter_{name}") == pytest.approx(gb.module * z * math.cos(gb.pressure_angle),
                                                                            rel=1e-12)
        tip, root = ref.value(f"gearbox.tip_diameter_{name}"), ref.value(f"gearbox.root_diameter_{name}")
        assert (tip > root) if name != "ring" else (tip < root), name


def test_spring_texts_state_their_figures(ref, spec):
    # The texts name figures a reader checks by hand: L0/D = 14.8 / 6.0 = 2.47; the plug the end coils screw on
    # is the coil's inner diameter D - d = 6.0 - 0.9 = 5.10 mm.
    assert "L0/D = 2.47" in ref.check("spring.buckling").text
    assert "L_c = 7.20 mm" in ref.check("spring.solid_margin").text  # 8 x 0.9 mm
    assert "on a 5.10 mm plug" in ref.check("spring.end_coil_hold").text


def test_a_seated_spring_that_loses_contact_says_so(spec):
    # Seated (not captured) springs must stay compressed: over +-12 deg a slider moves about +-5.2 mm
    # (25 mm x 12 deg), so 1 mm of preload loses contact and 6 mm does not; the text says which.
    import tomllib

    data = tomllib.loads(reference_spec_path().read_text(encoding="utf-8"))
    rows = []
    for preload in ("1 mm", "6 mm"):
        d = {k: dict(v) if isinstance(v, dict) else v for k, v in data.items()}
        d["spring_element"].update(end_fixing="seated", preload=preload)
        rows.append(load_spec(d))
    res = evaluate_batch(rows)
    short, long = (res[i].check("spring.contact") for i in (0, 1))
    assert not short.ok and "loses contact" in short.text
    assert long.ok and "closest to losing contact" in long.text


def test_both_external_gears_get_the_vdi2736_root_stress_check(ref):
    # VDI 2736 Part 2 rates the root stress of each printed external gear of a mesh (docs/reference/checks.md):
    # the sun and the planet, each with its nominal figure beside it.
    ids = {c.id for c in ref.checks}
    for name in ("sun", "planet"):
        assert f"gearbox.root_stress_vdi2736_{name}" in ids
        assert ref.value(f"gearbox.root_stress_vdi2736_{name}") > ref.value(f"gearbox.root_stress_vdi2736_{name}_nominal")
