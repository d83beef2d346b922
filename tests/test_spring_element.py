"""The planar spring-element model: limits, symmetry, energy, robustness, bad layouts."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from sea_design import evaluate
from sea_design.spec import reference_spec_path
from sea_design.calc.spring_element import (
    element_curve,
    layout_clearances,
    layout_symmetric,
    rate_small_angle,
)

K = 4300.0  # He 2026 Sec. II-B: 4.3 N/mm each


def test_small_angle_limit_tangent_springs():
    # Zero preload, springs tangent at r (slider seat at the tangent point): rate(0) = 4 k r^2
    # (reference-figures.md: 10.75 N*m/rad), and the secant rate tends to it as theta -> 0.
    lay = layout_symmetric(0.025, 0.0, 0.0148, 2, 0.0, K, 0.0148, captured=True)
    c = element_curve(lay, [-1e-6, 0.0, 1e-6])
    assert c.rate[1] == pytest.approx(rate_small_angle(4, K, 0.025), rel=1e-12)
    assert c.torque[2] / 1e-6 == pytest.approx(10.75, rel=1e-6)


def test_preload_raises_rate_and_keeps_contact():
    # A seated spring needs preload >= its stroke (~5.2 mm, reference-figures.md) to keep contact;
    # with pinned seats the preload adds F * d(arm)/d(theta) to the tangent rate.
    th = np.radians(np.linspace(-12, 12, 241))
    loose = element_curve(layout_symmetric(0.025, 0.00504, 0.0148, 2, 0.008, K, 0.0148), th)
    captured = element_curve(layout_symmetric(0.025, 0.00504, 0.0148, 2, 0.008, K, 0.0148, captured=True), th)
    pre = element_curve(layout_symmetric(0.025, 0.00504, 0.0148, 2, 0.008, K, 0.0148 + 0.0056), th)
    assert loose.contact_lost.any() and not pre.contact_lost.any()
    assert (pre.rate > captured.rate).all()


def odd_layouts():
    return st.builds(
        lambda r, s, L, n, w, pre, cap: dict(r=r, s=s, L=L, n=n, w=w, pre=pre, cap=cap),
        st.floats(0.01, 0.05), st.floats(-0.01, 0.015), st.floats(0.006, 0.03), st.integers(1, 4),
        st.floats(0.0, 0.01), st.floats(0.0, 0.008), st.booleans(),
    )


def _curve(p, th):
    lay = layout_symmetric(p["r"], p["s"], p["L"], p["n"], p["w"], K, p["L"] + p["pre"], captured=p["cap"])
    return element_curve(lay, th)


@settings(max_examples=60, deadline=None)
@given(odd_layouts())
def test_odd_symmetry(p):
    # A mirror-symmetric layout: tau(-theta) = -tau(theta), rate even.
    th = np.radians(np.linspace(0, 12, 25))
    a, b = _curve(p, th), _curve(p, -th)
    assert np.allclose(a.torque, -b.torque, atol=1e-12, rtol=1e-9)
    assert np.allclose(a.rate, b.rate, atol=1e-9, rtol=1e-9)


@settings(max_examples=60, deadline=None)
@given(odd_layouts())
def test_energy_consistency(p):
    # Integral of tau d(theta) equals the change in stored energy, to quadrature precision
    # (adaptive Gauss-Kronrod; the kinks where seated springs lose contact are passed as break points).
    from scipy.integrate import quad
    from scipy.optimize import brentq

    lay = layout_symmetric(p["r"], p["s"], p["L"], p["n"], p["w"], K, p["L"] + p["pre"], captured=p["cap"])
    ends = np.radians([-12.0, -5.0, 3.0, 12.0])
    c = element_curve(lay, ends)
    grid = np.radians(np.linspace(-12, 12, 2001))
    g = element_curve(lay, grid)
    # A spring squeezed towards zero length (far past solid, which the checks flag) has a singular
    # moment arm; the identity is tested where every spring keeps a fifth of its installed length.
    assume(g.length.min() > 0.2 * p["L"])
    kinks = []
    for i, j in zip(*np.nonzero(np.diff(g.contact_lost.astype(int), axis=1))):
        f = lambda x, i=i: float(element_curve(lay, [x]).compression[i, 0])  # noqa: E731
        kinks.append(brentq(f, grid[j], grid[j + 1], xtol=1e-15))
    torque = lambda x: float(element_curve(lay, [x]).torque[0])  # noqa: E731
    scale = max(1e-12, float(np.abs(g.energy).max()))
    for k in range(1, len(ends)):
        pts = [x for x in kinks if ends[0] < x < ends[k]] or None
        work, _ = quad(torque, ends[0], ends[k], points=pts, limit=200, epsabs=1e-13 * scale, epsrel=1e-11)
        assert work == pytest.approx(c.energy[k] - c.energy[0], abs=1e-9 * scale)


@settings(max_examples=60, deadline=None)
@given(odd_layouts())
def test_rate_is_derivative_of_torque(p):
    # The analytic tangent rate against the five-point central difference (h = 1e-6 rad, truncation error
    # O(h^4)) away from contact changes: where a spring passes close to the axis the rate swings by hundreds of
    # N*m/rad within a degree, and the three-point difference's O(h^2) error reached 1e-3 N*m/rad there.
    th = np.radians(np.linspace(-12, 12, 97))
    h = 1e-6
    c = _curve(p, th)
    near = {k: _curve(p, th + k * h) for k in (-2, -1, 1, 2)}
    ok = np.all([np.all(n.contact_lost == c.contact_lost, axis=0) for n in near.values()], axis=0)
    num = (near[-2].torque - 8 * near[-1].torque + 8 * near[1].torque - near[2].torque) / (12 * h)
    assert np.allclose(num[ok], c.rate[ok], rtol=1e-6, atol=1e-6)


@settings(max_examples=80, deadline=None)
@given(odd_layouts())
def test_no_nan_and_forces_nonnegative_or_flagged(p):
    th = np.radians(np.linspace(-12, 12, 101))
    c = _curve(p, th)
    for arr in (c.torque, c.rate, c.energy, c.force, c.centerline):
        assert np.isfinite(arr).all()
    negative = c.force < 0
    assert not (negative & ~c.tension).any()  # a pull is only allowed where flagged as a captured spring's tension
    assert not (c.contact_lost & (c.force != 0)).any()


def test_paper_comparison_in_check_json(reference_path):
    # Issue 3's comparison rows in `sea check --json`: He 2026 Sec. II-B's figures as printed (24.14 / 25.48 mm,
    # 10.48 / 10.65 N*m/rad, 2.2 / 3.2 N*m), in SI, each compared at half a unit of its last digit unless the spec
    # states why the model differs (the rates: the pinned-seat model, README "Spring element").
    from typer.testing import CliRunner

    from sea_design.cli import app

    data = json.loads(CliRunner().invoke(app, ["check", str(reference_path), "--json"]).stdout)
    rows = {c["id"]: c for c in data["comparison"]}
    paper = {"spring.centerline_min": (24.14e-3, 0.005 / 24.14), "spring.centerline_max": (25.48e-3, 0.005 / 25.48),
             "spring.rate_min": (10.48, None), "spring.rate_max": (10.65, None),
             "spring.torque_max_housing": (2.2, 0.05 / 2.2), "spring.torque_max_output": (3.2, 0.05 / 3.2)}
    for key, (published, rounding) in paper.items():
        row = rows[key]
        assert row["published"] == pytest.approx(published, rel=1e-12), key
        if rounding is None:
            assert "pinned-seat" in row["reason"], key
        else:
            assert row["tolerance"] == pytest.approx(rounding, rel=1e-12) and "reason" not in row, key
        assert row["agrees"], row


def test_overlapping_springs_fail_with_name_and_angle(write_spec):
    # Three sliders with 30 mm long springs crowd each other on a 25 mm radius.
    path = write_spec(("springs = 4", "springs = 6"), ("sliders = 2", "sliders = 3"),
                      ('free_length = "14.8 mm"', 'free_length = "40 mm"'))
    ev = evaluate(path)
    c = ev.check("spring.clearance")
    assert not c.ok
    assert "spring" in c.text and "deg" in c.text
    # The angle the text names is where the gap is that small: the element's own clearances (layout_clearances,
    # checked against brute force below) at that angle give the check's value, and no angle of a fine grid
    # over the +/-12 deg range gives less.
    # Here and on the reference.
    for ev, c in ((ev, c), (evaluate(reference_spec_path()), None)):
        c = c or ev.check("spring.clearance")
        theta = math.radians(float(re.search(r"at ([+-]\d+\.\d+) deg\)", c.text).group(1)))
        lay = ev.curve.layout
        assert min(g.gap for g in layout_clearances(element_curve(lay, [theta]))) == pytest.approx(c.value, abs=1e-5)
        grid = np.linspace(-math.radians(12), math.radians(12), 97)
        assert min(g.gap for g in layout_clearances(element_curve(lay, grid))) >= c.value - 1e-5


def test_range_that_drives_a_spring_solid(write_spec):
    # +/-25 deg on the reference layout compresses a spring by ~11 mm, past L_c + S_a = 8.75 mm.
    ev = evaluate(write_spec(('range = "12 deg"', 'range = "25 deg"')))
    c = ev.check("spring.solid_margin")
    assert not c.ok
    assert re.search(r"spring \d \(slider \d, clockwise side\) at -25.00 deg", c.text), c.text


def test_seated_without_preload_loses_contact(write_spec):
    ev = evaluate(write_spec(('end_fixing = "captured"', 'end_fixing = "seated"')))
    c = ev.check("spring.contact")
    assert not c.ok and "loses contact" in c.text


def test_seated_with_preload_keeps_contact(write_spec):
    # Free length 20.4 mm, 5.6 mm preload: installed 14.8 mm, stroke 5.3 mm stays within the preload.
    ev = evaluate(write_spec(('end_fixing = "captured"', 'end_fixing = "seated"'),
                             ('free_length = "14.8 mm"', 'free_length = "20.4 mm"'),
                             ('preload = "0 mm"', 'preload = "5.6 mm"')))
    assert ev.check("spring.contact").ok
    assert ev.value("spring.rate_max") > 10.9  # preload stiffens a pinned-seat element (docs/explanation/gear-train-and-springs.md)


def test_curve_at_many_angles_is_vectorised():
    lay = layout_symmetric(0.025, 0.00504, 0.0148, 2, 0.008, K, 0.0148, captured=True)
    angles = np.linspace(-0.2, 0.2, 10_000)
    c = element_curve(lay, angles)
    assert c.force.shape == (4, 10_000) and c.slider_point.shape == (4, 10_000, 2)
    # Array-first: the 10,000-angle call gives each angle's figures as a call at that angle alone would.
    for i in (0, 1234, 5000, 9999):
        one = element_curve(lay, angles[i:i + 1])
        np.testing.assert_allclose(c.force[:, i], one.force[:, 0], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(c.slider_point[:, i], one.slider_point[:, 0], rtol=1e-12, atol=1e-15)
    assert len(layout_clearances(element_curve(lay, [0.0]))) == 8


def _reference_curve():
    return evaluate(reference_spec_path()).curve


def test_a_captured_spring_pulls_exactly_where_it_is_stretched():
    # Captured ends (He 2026's reference layout): a spring pulls when its seat-to-seat length, |S - G| from the
    # pivots, exceeds its free length, and pushes where shorter; over +/-12 deg both happen.
    c = _reference_curve()
    lay = c.layout
    length = np.linalg.norm(c.slider_point - lay.ground[:, None, :], axis=-1)
    stretched = length > lay.free_length + 1e-12
    assert stretched.any() and (~stretched).any()
    np.testing.assert_array_equal(c.tension[stretched], True)
    np.testing.assert_array_equal(c.tension[length < lay.free_length - 1e-12], False)
    assert c.layout.name(0).startswith("spring 1 (slider 1, ")  # one-based, as the report and the checks say
    with pytest.raises(AttributeError):  # computed once and carried on: never changed in place (frozen)
        c.tension = None


def test_spring_to_slider_clearance_by_brute_force():
    # The gap between each spring (a cylinder of the outer diameter round G-S) and the other slider (a bar of
    # the slider width along its radial line) at the angle layout_clearances reports: the two segments sampled
    # at 2000 points each, the least distance less OD/2 and w/2 (sampling: within 1 um).
    c = _reference_curve()
    lay = c.layout
    gaps = [g for g in layout_clearances(c) if "/ slider" in g.what]
    assert gaps
    half_span = lay.outer_diameter / 2 + 0.5e-3
    t = np.linspace(0.0, 1.0, 2000)[:, None]
    for g in gaps:
        i = int(g.what.split()[1]) - 1
        j = int(g.what.rsplit(maxsplit=1)[1]) - 1
        k = int(np.argmin(np.abs(c.theta - g.theta)))
        G, S = lay.ground[i], c.slider_point[i, k]
        e = np.array([np.cos(lay.slider_angles[j] + c.theta[k]), np.sin(lay.slider_angles[j] + c.theta[k])])
        spring = G + t * (S - G)
        bar = (lay.centerline_radius - half_span) * e + t * (2 * half_span) * e
        dist = np.min(np.linalg.norm(spring[:, None, :] - bar[None, :, :], axis=-1))
        assert g.gap == pytest.approx(dist - lay.outer_diameter / 2 - lay.slider_width / 2, abs=1e-6), g.what
