"""The small calculators (kinematics, actuator, MRI inventory, the yield interval) against references worked
outside them: the planetary train's rolling constraints solved as a linear system, the Wilson interval as the
roots of its score test, vectors and volumes integrated by another method.

Cheap (no spec is loaded): these are the tests `mutation/run.py` runs the mutants of those modules against.
"""

from __future__ import annotations

import math
from statistics import NormalDist

import numpy as np
import pytest
from scipy.optimize import brentq

from sea_design.calc import actuator, kinematics, mri
from sea_design.calc.statistics import CONFIDENCE, wilson_interval

# ----------------------------------------------------------------------------- planetary kinematics

#: Sampled coaxial trains (Zr = Zs + 2 Zp): the reference's 18/12/42 and others, small and large.
TRAINS = [(18, 12, 42), (12, 18, 48), (20, 20, 60), (31, 17, 65), (9, 40, 89), (60, 13, 86)]


def _speeds(Zs, Zp, Zr, held: str, driven: str):
    """Angular speeds (sun, carrier, ring, planet about its own axis in the ground frame) of a planetary train
    with one member held and another turned at 1 rad/s: the two pitch-point rolling constraints (no slip,
    Müller, Die Umlaufgetriebe, Sec. 2) and the two given speeds, solved as a linear system.

    Sun-planet pitch point (radius r_s): w_s r_s = w_c (r_s + r_p) - w_p r_p.
    Planet-ring pitch point (radius r_r): w_r r_r = w_c (r_s + r_p) + w_p r_p.
    """
    m = 1.0  # any module: the ratios do not depend on it
    rs, rp, rr = m * Zs / 2, m * Zp / 2, m * Zr / 2
    a = rs + rp
    idx = {"sun": 0, "carrier": 1, "ring": 2}
    rows = [[rs, -a, 0.0, rp], [0.0, -a, rr, -rp]]
    rhs = [0.0, 0.0]
    for name, value in ((held, 0.0), (driven, 1.0)):
        row = [0.0] * 4
        row[idx[name]] = 1.0
        rows.append(row)
        rhs.append(value)
    return np.linalg.solve(np.array(rows), np.array(rhs))


@pytest.mark.parametrize("Zs, Zp, Zr", TRAINS)
def test_speed_ratios_from_the_rolling_constraints(Zs, Zp, Zr):
    # Housing (ring) held, sun driven: the carrier's speed is N_i^o, the same sense.
    w = _speeds(Zs, Zp, Zr, held="ring", driven="sun")
    assert kinematics.ratio_input_output(Zs, Zr) == pytest.approx(w[1], rel=1e-12)
    # Output (carrier) held, sun driven: the ring turns the other way at N_i^h.
    w = _speeds(Zs, Zp, Zr, held="carrier", driven="sun")
    assert w[2] < 0
    assert kinematics.ratio_input_housing(Zs, Zr) == pytest.approx(-w[2], rel=1e-12)
    # Input (sun) held, ring driven: output angle per housing angle is N_o^h; the planet spins per carrier turn.
    w = _speeds(Zs, Zp, Zr, held="sun", driven="ring")
    assert kinematics.ratio_output_housing(Zs, Zr) == pytest.approx(w[1], rel=1e-12)
    assert kinematics.planet_spin_per_output(Zs, Zp) == pytest.approx(w[3] / w[1], rel=1e-12)


@pytest.mark.parametrize("Zs, Zp, Zr", TRAINS)
def test_output_stiffness_from_the_spring_energy(Zs, Zp, Zr):
    # Input held, output turned by theta_o: the housing turns theta_o / N_o^h (the rolling constraints) and the
    # element stores k_h theta_h^2 / 2; the output stiffness is d^2 U / d theta_o^2 (Castigliano), here by a
    # central difference of the energy.
    k_h = 7.3
    w = _speeds(Zs, Zp, Zr, held="sun", driven="ring")
    housing_per_output = w[2] / w[1]

    def energy(theta_o):
        return 0.5 * k_h * (housing_per_output * theta_o) ** 2

    h = 1e-3
    k_s = (energy(h) - 2 * energy(0.0) + energy(-h)) / h**2
    N_oh = kinematics.ratio_output_housing(Zs, Zr)
    assert kinematics.stiffness_output_from_housing(k_h, N_oh) == pytest.approx(k_s, rel=1e-9)


# ----------------------------------------------------------------------------- the yield interval


def _wilson_by_roots(k: int, n: int, confidence: float):
    """The Wilson interval as Wilson (1927) defines it: the proportions p the score test does not reject,
    (p_hat - p)^2 <= z^2 p (1 - p) / n, found as the two roots of that boundary by bracketing; z from the
    standard library's normal quantile."""
    z = NormalDist().inv_cdf(0.5 + confidence / 2)
    p_hat = k / n

    def f(p):
        return (p_hat - p) ** 2 - z * z * p * (1 - p) / n

    inner = min(max(p_hat, 1e-12), 1 - 1e-12)  # inside the interval: f < 0 there (f(p_hat) = 0 at 0 and 1)
    lo = 0.0 if f(0.0) <= 0 else brentq(f, 0.0, inner, xtol=1e-15)
    hi = 1.0 if f(1.0) <= 0 else brentq(f, inner, 1.0, xtol=1e-15)
    return lo, hi


@pytest.mark.parametrize("k, n", [(0, 1), (1, 1), (0, 20), (1, 29), (15, 148), (81, 263), (7, 7), (299, 300),
                                  (500, 1000), (3, 10_000)])
@pytest.mark.parametrize("confidence", [CONFIDENCE, 0.90, 0.99])
def test_wilson_interval_is_the_score_test_inversion(k, n, confidence):
    lo, hi = wilson_interval(k, n, confidence)
    ref_lo, ref_hi = _wilson_by_roots(k, n, confidence)
    assert lo == pytest.approx(ref_lo, abs=1e-12)
    assert hi == pytest.approx(ref_hi, abs=1e-12)
    assert 0.0 <= lo <= k / n + 1e-12 and k / n - 1e-12 <= hi <= 1.0  # 1e-12: rounding at k = n


def test_wilson_interval_newcombe_table_i():
    # Newcombe (1998), Stat. Med. 17, 857-872, Table I, method 3 (Wilson score, no continuity correction):
    # 15/148 -> 0.0624 to 0.1605; 0/20 -> 0 to 0.1611; 1/29 -> 0.0061 to 0.1718.
    for (k, n), expected in {(15, 148): (0.0624, 0.1605), (0, 20): (0.0, 0.1611), (1, 29): (0.0061, 0.1718)}.items():
        assert tuple(round(x, 4) for x in wilson_interval(k, n)) == expected


def test_wilson_interval_mirrors_failures_and_passes():
    # Counting failures instead of passes mirrors the interval about 1/2 (the score test is symmetric in p, 1 - p).
    for k, n in [(0, 5), (3, 17), (40, 41), (12, 300)]:
        lo, hi = wilson_interval(k, n)
        mlo, mhi = wilson_interval(n - k, n)
        assert (lo, hi) == pytest.approx((1 - mhi, 1 - mlo), abs=1e-12)


def test_wilson_interval_of_no_sample_is_everything():
    # No sample says nothing about the yield: every proportion stays possible.
    assert wilson_interval(0, 0) == (0.0, 1.0)


# ----------------------------------------------------------------------------- actuator


def test_joint_torque_is_the_moment_of_the_forces():
    # r x F with the arm horizontal along x, gravity along -z and the contact force tangential (along -z too,
    # the worst case): the moment about the joint axis (y) by numpy's cross product.
    m, r, F, g = 2.7, 0.061, 13.0, 9.80665
    arm = np.array([r, 0.0, 0.0])
    moment = np.cross(arm, np.array([0.0, 0.0, -m * g])) + np.cross(arm, np.array([0.0, 0.0, -F]))
    assert actuator.gravity_torque(m, r, g) == pytest.approx(abs(np.cross(arm, [0, 0, -m * g])[1]), rel=1e-12)
    assert actuator.contact_torque(F, r) == pytest.approx(F * abs(arm[0]), rel=1e-12)
    assert actuator.torque_requirement_joint(m, r, F, g) == pytest.approx(abs(moment[1]), rel=1e-12)
    # The default g is standard gravity to three figures (9.81 m/s^2).
    assert actuator.gravity_torque(1.0, 1.0) == pytest.approx(9.80665, abs=0.005)


def test_speed_requirement_and_power_by_integration():
    # A rotation made at constant speed: integrating omega over the time gives the angle back; power times time
    # is the work tau * angle.
    angle, time, tau = 2.1, 7.0, 1.3
    w = actuator.speed_requirement_joint(angle, time)
    t = np.linspace(0.0, time, 1001)
    assert np.trapezoid(np.full_like(t, w), t) == pytest.approx(angle, rel=1e-12)
    assert actuator.power_output(tau, w) * time == pytest.approx(tau * angle, rel=1e-12)


def test_rating_frames_keep_the_power():
    # A lossless gearbox of ratio N_i^o: output speed = motor speed * N_i^o, and the power is the same in both
    # frames, so the output torque is the motor torque / N_i^o. A rating given at the output stays as it is.
    N, tau_m, w_m = 0.27, 0.41, 31.0
    w_o = actuator.refer_speed_to_output(w_m, "motor", N)
    tau_o = actuator.refer_torque_to_output(tau_m, "motor", N)
    assert w_o == pytest.approx(w_m * N, rel=1e-12)
    assert tau_o * w_o == pytest.approx(tau_m * w_m, rel=1e-12)
    assert actuator.refer_speed_to_output(w_m, "output", N) == w_m
    assert actuator.refer_torque_to_output(tau_m, "output", N) == tau_m
    # Arrays over designs, frames mixed.
    frames = np.array(["motor", "output", "motor"])
    assert np.allclose(actuator.refer_speed_to_output(np.array([1.0, 2.0, 3.0]), frames, N), [N, 2.0, 3 * N])


def test_envelope_volumes_by_sampling():
    # The cylinder's and the box's volumes against a midpoint-rule integration of the cross-section
    # (an 800 x 800 grid over the D x D square, times L); the box is the square's area times L.
    D, L = 0.071, 0.058
    n = 800
    x = (np.arange(n) + 0.5) / n * D - D / 2
    X, Y = np.meshgrid(x, x)
    inside = np.count_nonzero(X**2 + Y**2 <= (D / 2) ** 2) * (D / n) ** 2
    assert actuator.volume_cylinder(D, L) == pytest.approx(inside * L, rel=1e-3)
    assert actuator.volume_box(D, L) == pytest.approx(D * D * L, rel=1e-12)
    assert actuator.volume_box(D, L) / actuator.volume_cylinder(D, L) == pytest.approx(4 / math.pi, rel=1e-12)
    assert actuator.power_density(12.0, actuator.volume_box(D, L)) * D * D * L == pytest.approx(12.0, rel=1e-12)


def test_module_length_adds_every_station():
    # Each station adds its own length once: raising any one by 1 mm raises the total by 1 mm.
    parts = [0.012, 0.018, 0.0095, 0.022, 0.0045]
    base = actuator.module_length(*parts)
    assert base == pytest.approx(sum(parts), rel=1e-12)
    for i in range(5):
        grown = list(parts)
        grown[i] += 1e-3
        assert actuator.module_length(*grown) - base == pytest.approx(1e-3, rel=1e-9)


def test_encoder_resolution_counts_the_turn():
    # CPR lines read x decoding edges: that many steps make one turn.
    for cpr, x in [(10000, 4), (500, 1), (2048, 2)]:
        step = actuator.encoder_angle_resolution(cpr, x)
        assert step * cpr * x == pytest.approx(2 * math.pi, rel=1e-12)


@pytest.mark.parametrize("Zs, Zp, Zr", TRAINS[:3])
def test_torque_resolution_is_the_output_torque_of_one_count(Zs, Zp, Zr):
    # One count on the housing angle, input held: the element's torque k_h dtheta acts on the housing; the
    # output carries it through the train's torque ratio, the inverse of its speed ratio (virtual work,
    # rolling constraints above): tau_o = tau_h * (housing turns per output turn).
    k_h, dth = 9.1, 2 * math.pi / 40000
    w = _speeds(Zs, Zp, Zr, held="sun", driven="ring")
    tau_o = k_h * dth * (w[2] / w[1])
    N_oh = kinematics.ratio_output_housing(Zs, Zr)
    assert actuator.torque_resolution_output(dth, k_h, N_oh) == pytest.approx(tau_o, rel=1e-12)


# ----------------------------------------------------------------------------- MRI inventory


def test_wire_volume_is_the_helix_swept_by_the_wire_section():
    # The wire's centreline is a helix of radius D/2; its length by summing 20,000 chords over n_t turns at
    # pitch p, less than 1 % above pi D n_t for a close pitch (the docstring's note), times the section.
    d, D, n_t, p = 0.9e-3, 6.0e-3, 8.0, 1.1e-3
    s = np.linspace(0.0, 2 * math.pi * n_t, 20001)
    pts = np.stack([D / 2 * np.cos(s), D / 2 * np.sin(s), p * s / (2 * math.pi)], axis=1)
    length = np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1))
    V = mri.wire_volume_helical(d, D, n_t)
    assert V == pytest.approx(math.pi * d**2 / 4 * length, rel=0.01)
    assert V < math.pi * d**2 / 4 * length  # the flat-turn length leaves the pitch out
    assert mri.disc_area(d) * 4 / d**2 == pytest.approx(math.pi, rel=1e-12)


def test_fastener_volume_shank_plus_head():
    # ISO 4762: a socket head about 1.5 d across and d high on a shank of length L. Two screws differing only in
    # length differ by the shank's cylinder; the head alone (L = 0) is a disc of (1.5 d) diameter, d high.
    d = 4e-3
    head = math.pi * (1.5 * d) ** 2 / 4 * d
    assert mri.fastener_volume(d, 0.0) == pytest.approx(head, rel=1e-12)
    assert mri.fastener_volume(d, 0.012) - mri.fastener_volume(d, 0.002) == pytest.approx(
        math.pi * d**2 / 4 * 0.010, rel=1e-12)
    # Dimensional scaling: every length x2 gives x8 volume.
    assert mri.fastener_volume(2 * d, 0.024) == pytest.approx(8 * mri.fastener_volume(d, 0.012), rel=1e-12)
