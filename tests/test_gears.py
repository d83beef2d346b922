"""Involute geometry, planetary constraints, gear checks and the gearbox meshes (issue 4)."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from matplotlib.path import Path as MPath
from typer.testing import CliRunner

from sea_design import evaluate
from sea_design.calc import gears
from sea_design.calc.planetary import gear_train
from sea_design.cli import app
from sea_design.geometry.parts import assembly, gearbox_parts, interference
from sea_design.geometry.profiles import (
    ExternalGear,
    InternalGear,
    external_profile,
    internal_profile,
)
from sea_design.spec import SpecError, load_spec, reference_spec_path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # tests/profile_reference.py, sampler.py

A20 = math.radians(20)
TOL = 0.002  # mm, chordal tolerance used for the geometry tests


def _radii(cs):
    pts = np.vstack(cs.to_polygons())
    r = np.hypot(pts[:, 0], pts[:, 1])
    return r.min(), r.max()


def _thickness_at(cs, radius, z, samples=200_000):
    """Arc tooth thickness at a radius, measured on the polygon (fraction of the circle inside / z)."""
    t = np.linspace(0, 2 * np.pi, samples, endpoint=False)
    pts = np.column_stack([radius * np.cos(t), radius * np.sin(t)])
    inside = np.zeros(samples, bool)
    for poly in cs.to_polygons():
        inside ^= MPath(poly).contains_points(pts)
    return inside.mean() * 2 * np.pi * radius / z


@pytest.mark.parametrize("z, x", [(18, 0.0), (12, 0.3), (30, -0.2)])
def test_external_profile_against_closed_form(z, x):
    # ISO 21771: d_a = m(z + 2(1 + x)), d_f = m(z - 2(1.25 - x)), s = m(pi/2 + 2 x tan(alpha)).
    m = 1.25
    g = ExternalGear(z, m, A20, x)
    cs = external_profile(g, TOL)
    r_min, r_max = _radii(cs)
    assert r_max == pytest.approx(m * (z + 2 * (1 + x)) / 2, abs=TOL)
    assert r_min == pytest.approx(m * (z - 2 * (1.25 - x)) / 2, abs=3 * TOL)
    s_ref = m * (math.pi / 2 + 2 * x * math.tan(A20))
    assert _thickness_at(cs, m * z / 2, z) == pytest.approx(s_ref, abs=3 * TOL)
    # Away from the reference circle the generated flank follows the involute (tooth_thickness_at).
    r_test = (m * z / 2 + g.ra) / 2
    expected = gears.tooth_thickness_at(2 * r_test, s_ref, m * z, m * z * math.cos(A20), A20)
    assert _thickness_at(cs, r_test, z) == pytest.approx(expected, abs=3 * TOL)


def test_thinning_gives_backlash():
    g0, g1 = ExternalGear(18, 1.25, A20), ExternalGear(18, 1.25, A20, thinning=0.1)
    s0 = _thickness_at(external_profile(g0, TOL), g0.r, 18)
    s1 = _thickness_at(external_profile(g1, TOL), g1.r, 18)
    assert s0 - s1 == pytest.approx(0.1, abs=2 * TOL)


def test_internal_gear_tip_and_root():
    # Internal gear: tip (smallest) radius r - m(1 - x), root r + m(1.25 + x).
    spec = load_spec(reference_spec_path())
    t = gear_train(spec.gearbox)
    p = ExternalGear(t.Zp, 1.25, A20, t.xp, thinning=t.thinning * 1e3, tip_reduction=t.tip_reduction)
    ring = InternalGear(t.Zr, 1.25, A20, t.xr, thinning=t.thinning * 1e3, mate=p, center_distance=t.a_pr * 1e3)
    cs = internal_profile(ring, 34.0, TOL)
    pts = np.vstack(cs.to_polygons())
    r = np.hypot(pts[:, 0], pts[:, 1])
    inner = r[r < 33.0]
    assert inner.min() == pytest.approx(1.25 * (42 / 2 - (1 - 0.6)), abs=2 * TOL)
    # The shaper's rounded tip keeps its apex on the cutter's tip circle, so the root stays at d_f2.
    assert inner.max() == pytest.approx(1.25 * (42 / 2 + 1.25 + 0.6), abs=2 * TOL)


# Working pressure angle and centre distance with profile shift, against outside references.

def _zero_backlash_distance(m, z1, z2, x1, x2, alpha, internal=False):
    """Centre distance at which the two involutes mesh without backlash, found by root search (scipy brentq)
    on the tooth-thickness condition itself, not on the involute-function identity the calculator uses:
    external, s_w1 + s_w2 = p_w on the working pitch circles; internal (gear 2), s_w1 = e_w2 (the pinion's
    tooth fills the ring's space, whose shift widens it). Thickness at radius r: r (s/r_ref + inv a - inv a_r)
    (ISO 21771:2007, 5.3); working pitch radii r_wi = a z_i / (z2 +- z1)."""
    from scipy.optimize import brentq

    def arc(z, x, r_w):  # half-angle of an external tooth, or of an internal gear's space, at r_w
        r_ref, r_b = m * z / 2, m * z * math.cos(alpha) / 2
        a_r = math.acos(r_b / r_w)
        s = m * (math.pi / 2 + 2 * x * math.tan(alpha))
        return s / (2 * r_ref) + (math.tan(alpha) - alpha) - (math.tan(a_r) - a_r)

    def gap(a):
        if internal:
            r1, r2 = a * z1 / (z2 - z1), a * z2 / (z2 - z1)
            return arc(z1, x1, r1) * r1 - arc(z2, x2, r2) * r2  # both arcs: half the tooth and half the space
        r1, r2 = a * z1 / (z1 + z2), a * z2 / (z1 + z2)
        return (arc(z1, x1, r1) * 2 * r1 + arc(z2, x2, r2) * 2 * r2) - math.pi * 2 * r1 / z1

    a0 = m * ((z2 - z1) if internal else (z1 + z2)) / 2
    lo, hi = a0 * math.cos(alpha) * (1 + 1e-12), a0 * 1.3  # r_w >= r_b
    if gap(lo) * gap(hi) > 0:
        return None  # even at the base circles the teeth do not fill the pitch: no such distance
    return brentq(gap, lo, hi, xtol=1e-15, rtol=1e-14)


def test_working_pressure_angle_and_centre_distance_khk_worked_example():
    # KHK Gear Technical Reference, "calculation of profile shifted spur gears": m = 3 mm, 20 deg, z = 12 / 24,
    # x = +0.6 / +0.36: inv alpha_w = 0.034316, alpha_w = 26.0886 deg, a = 56.4999 mm (compared at half the
    # last digit given). The reverse calculation at a = 56.500 mm gives 0.034317 and 26.0888 deg (Bolsover,
    # "Profile shifted external spur gears", which reproduces the example).
    a = math.radians(20)
    aw = gears.working_pressure_angle(12, 24, 0.6, 0.36, a)
    assert gears.inv(aw) == pytest.approx(0.034316, abs=5e-7)
    assert math.degrees(aw) == pytest.approx(26.0886, abs=5e-5)
    assert gears.center_distance(3e-3, 12, 24, a, aw) * 1e3 == pytest.approx(56.4999, abs=5e-5)


def test_working_pressure_angle_and_centre_distance_against_root_search_on_sampled_trains():
    # Sampled pairs with x1 + x2 != 0 (external) and x2 - x1 != 0 (internal), 14.5 to 25 deg: the calculators'
    # alpha_w and a_w against the zero-backlash distance found by brentq on the tooth thicknesses
    # (_zero_backlash_distance) and alpha_w = acos(a cos(alpha) / a_w), the pitch-circle identity.
    rng = np.random.default_rng(21771)
    solved = 0
    for _ in range(80):
        internal = bool(rng.integers(2))
        z1 = int(rng.integers(10, 40))
        z2 = int(z1 + rng.integers(12, 60)) if internal else int(rng.integers(10, 80))
        x1, x2 = rng.uniform(-0.4, 0.8, 2)
        if abs((x2 - x1) if internal else (x1 + x2)) < 0.05:
            x2 += 0.3
        alpha, m = math.radians(rng.choice([14.5, 20.0, 25.0])), float(rng.choice([0.5e-3, 1.25e-3, 3e-3]))
        aw = gears.working_pressure_angle(z1, z2, x1, x2, alpha, internal=internal)
        a_w = gears.center_distance(m, z1, z2, alpha, aw, internal=internal)
        ref = _zero_backlash_distance(m, z1, z2, x1, x2, alpha, internal)
        a0 = m * ((z2 - z1) if internal else (z1 + z2)) / 2
        case = (internal, z1, z2, x1, x2, math.degrees(alpha))
        if ref is None:  # shifts so negative that no centre distance meshes: the calculator has no angle either
            assert math.isnan(aw), case
            continue
        solved += 1
        assert a_w == pytest.approx(ref, rel=1e-9), case
        assert aw == pytest.approx(math.acos(a0 * math.cos(alpha) / ref), rel=1e-8), case
    assert solved >= 70


def test_gear_train_centre_distances_are_the_zero_backlash_ones():
    # The planetary train (sun-planet external, planet-ring internal) of sampled designs: each working centre
    # distance is the zero-backlash distance of its own pair, and coaxial trains keep both alike within
    # the shift difference (x_r - x_p = x_s + x_p in the sampler and the reference).
    import sampler

    done = 0
    for data in [json.loads(json.dumps(sampler.REFERENCE))] + list(sampler.designs(30, seed=7)):
        try:
            gb = load_spec(data).gearbox
        except SpecError:
            continue
        t = gear_train(gb)
        a = gb.pressure_angle
        assert t.a_sp == pytest.approx(_zero_backlash_distance(gb.module, t.Zs, t.Zp, t.xs, t.xp, a), rel=1e-9)
        assert t.a_pr == pytest.approx(_zero_backlash_distance(gb.module, t.Zp, t.Zr, t.xp, t.xr, a, True), rel=1e-9)
        done += 1
    assert done >= 10


@pytest.mark.parametrize(
    "teeth, planets, ok",
    [((18, 12, 42), 4, True), ((18, 12, 42), 5, True), ((18, 12, 42), 6, True), ((18, 12, 42), 8, False),
     ((12, 8, 28), 4, True), ((12, 8, 28), 3, False), ((24, 16, 56), 4, True), ((24, 16, 56), 7, False)],
)
def test_assembly_condition(teeth, planets, ok):
    # (Zs + Zr)/N integer; (18, 12, 42) with four planets does assemble: 60/4 = 15.
    assert gears.assembles_evenly(teeth[0], teeth[2], planets) is ok


def _variant(**gearbox):
    import tomllib

    data = tomllib.loads(reference_spec_path().read_text())
    data["gearbox"].update(gearbox)
    return data


def test_unassemblable_planets_are_a_spec_error():
    with pytest.raises(SpecError, match="cannot be spaced evenly"):
        load_spec(_variant(planets=8))


def test_colliding_planets_fail_a_check():
    # Six planets of 12 teeth at module 1.25 leave 0.85 mm between tips; with 24-tooth planets they collide.
    ev = evaluate(_variant(sun_teeth=12, planet_teeth=24, ring_teeth=60, planets=6, profile_shift_planet=0.0,
                           profile_shift_ring=0.0, ratio_min=0.1, housing_outer_diameter="79 mm"))
    c = ev.check("gearbox.neighbour_clearance")
    assert not c.ok and c.value < 0


def test_module_too_small_to_print_fails_and_makes_no_mesh(tmp_path):
    path = tmp_path / "tiny.toml"
    text = reference_spec_path().read_text().replace('module = "1.25 mm"', 'module = "0.3 mm"')
    path.write_text(text)
    ev = evaluate(path)
    assert not ev.check("gearbox.tip_thickness_planet").ok
    r = CliRunner().invoke(app, ["mesh", str(path), "--out", str(tmp_path / "out")])
    assert r.exit_code == 1 and "no mesh was made" in r.stderr
    assert not (tmp_path / "out").exists()


def test_reference_gear_checks_pass():
    ev = evaluate(reference_spec_path())
    gb = [c for c in ev.checks if c.id.startswith("gearbox.")]
    assert gb and all(c.ok for c in gb), [c.text for c in gb if not c.ok]
    assert ev.value("gearbox.contact_ratio_sun_planet") >= 1.2
    assert ev.value("gearbox.contact_ratio_planet_ring") >= 1.2


@pytest.fixture(scope="module")
def reference_parts():
    spec = load_spec(reference_spec_path())
    return spec, gearbox_parts(spec), gear_train(spec.gearbox)


def test_parts_are_volumes(reference_parts):
    _, parts, _ = reference_parts
    for name, p in parts.items():
        tm = p.to_trimesh()
        assert tm.is_watertight and tm.is_winding_consistent and tm.is_volume, name
        assert p.volume_mm3 > 0


@pytest.mark.parametrize("phase", [0.0, 0.25, 0.5, 0.75])
def test_zero_interference_across_a_pitch(reference_parts, phase):
    spec, parts, train = reference_parts
    placed = assembly(parts, train, phase * 2 * math.pi / train.Zs)
    assert {k: v for k, v in interference(placed).items() if v > 1e-9} == {}


def test_flank_gap_at_least_the_backlash(reference_parts):
    # Each flank side keeps half the backlash plus the print clearance, less the chordal tolerance of both profiles.
    spec, parts, train = reference_parts
    placed = assembly(parts, train, 0.3)
    gb = spec.gearbox
    expected = (gb.backlash / 2 + gb.print_clearance) * 1e3 - 4 * gb.chordal_tolerance * 1e3
    exact = (gb.backlash / 2 + gb.print_clearance) * 1e3
    for a, b in (("sun", "planet_1"), ("gearbox_housing", "planet_2")):
        gap = placed[a].solid.min_gap(placed[b].solid, 2.0)
        assert gap >= expected and gap >= gb.backlash * 1e3
        # And from above: at the zero-backlash centre distance the flanks are exactly that far apart (the
        # polygons' chords only bring them closer), so a centre distance too large shows here (measured
        # 0.2991-0.2998 mm against 0.300).
        assert gap <= exact + 2 * gb.chordal_tolerance * 1e3


def test_half_tooth_misphased_planet_overlaps(reference_parts):
    # A test that can fail: one planet turned by half a tooth, the others as assembled.
    spec, parts, train = reference_parts
    placed = assembly(parts, train, 0.0, {0: math.pi / train.Zp})
    inter = interference(placed)
    assert inter["planet_1|sun"] > 1.0 and inter["gearbox_housing|planet_1"] > 1.0
    assert inter["planet_2|sun"] == 0.0


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from([(18, 12, 42, 1.25, 0.3), (12, 8, 28, 1.5, 0.4), (24, 16, 56, 1.0, 0.1)]),
       st.floats(0.15, 0.35), st.floats(0.0, 0.15))
@pytest.mark.slow
def test_parts_watertight_over_valid_specs(teeth, clearance, backlash):
    zs, zp, zr, m, xp = teeth
    spec = load_spec(_variant(sun_teeth=zs, planet_teeth=zp, ring_teeth=zr, module=f"{m} mm", profile_shift_sun=0.0,
                              profile_shift_planet=xp, profile_shift_ring=2 * xp, print_clearance=f"{clearance} mm",
                              backlash=f"{backlash} mm", chordal_tolerance="0.01 mm"))
    for name, p in gearbox_parts(spec).items():
        tm = p.to_trimesh()
        assert tm.is_watertight and tm.is_volume, name


def test_sea_mesh_writes_parts_and_manifest(reference_mesh):
    r, out = reference_mesh
    assert r.exit_code == 0, r.output
    manifest = json.loads((out / "manifest.json").read_text())
    for p in manifest["parts"]:
        assert {"name", "file", "printed", "material", "volume_mm3", "mass_g", "bbox_mm", "watertight"} <= set(p)
        assert (out / p["file"]).stat().st_size > 0 and (out / p["stl"]).stat().st_size > 0
        assert p["watertight"]
    asm = manifest["assembly"]
    assert (out / asm["file"]).exists() and set(asm) >= {"file", "bbox_mm", "interference_mm3"}
    assert all(v == 0 for v in asm["interference_mm3"].values())
    import trimesh

    scene = trimesh.load(out / asm["file"])
    assert set(scene.geometry) == set(asm["bodies"])  # one named object per body


def _profile_deviations(spec, spaces):
    """Largest distance [mm] of the sun, planet and ring outlines from their true generated curves,
    measured by tests/profile_reference.py (closed-form tools, continuous roll) on the listed spaces."""
    import profile_reference as ref

    from sea_design.geometry.parts import _gears

    sun, planet, ring = _gears(gear_train(spec.gearbox))
    tol = spec.gearbox.chordal_tolerance * 1e3
    out = {}
    for name, g in (("sun", sun), ("planet", planet)):
        out[name] = ref.external_deviation(g, external_profile(g, tol).to_polygons(), spaces=spaces(g.z))[0]
    polys = internal_profile(ring, ring.rf + 2 * ring.m, tol).to_polygons()
    # ISO 53: the rack's (and so the cutter's) tip radius rho_fP = 0.38 m, where the tip land and the
    # root clearance (cutter tip radius less the planet's) allow.
    rho_max = max(0.0, min(planet.rho * planet.m, ref.Cutter(ring).ra - planet.ra))
    out["ring"] = ref.internal_deviation(ring, polys, rho_max, spaces=spaces(ring.z))[0]
    return out, tol


def test_generated_profiles_within_the_chordal_tolerance():
    # Issue 11 measured 15-18 um root-fillet scallops against the stated 5 um chordal tolerance. The
    # independent measure (tests/profile_reference.py): each polygon point's distance from the true
    # outline, the boundary of the blank less every position of the exact tool over the continuous
    # roll. Before the rounded shaper tip and its root step it read 19.6 um on the ring.
    spec = load_spec(reference_spec_path())
    dev, tol = _profile_deviations(spec, lambda z: (0, z // 2))
    assert max(dev.values()) <= tol, dev


def test_profile_reference_sees_a_scallop():
    # The measure is not blind: a ring cut by a sharp-cornered cutter measured against the rounded
    # tool's curve, and a rack generation with 8x the step, both exceed the tolerance.
    import profile_reference as ref

    from sea_design.geometry import profiles
    from sea_design.geometry.parts import _gears

    spec = load_spec(reference_spec_path())
    sun, _, ring = _gears(gear_train(spec.gearbox))
    polys = internal_profile(ring, ring.rf + 2 * ring.m, 0.005).to_polygons()
    assert ref.internal_deviation(ring, polys, 0.0, spaces=(0,))[0] > 0.005  # sharp tool: another curve
    coarse = profiles.cutter_step
    try:
        profiles.cutter_step = lambda *a: 8 * coarse(*a)
        polys = external_profile(sun, 0.005).to_polygons()
    finally:
        profiles.cutter_step = coarse
    assert ref.external_deviation(sun, polys, spaces=(0,))[0] > 0.005



def _outline_distance(pts, outline):
    """Distance [mm] of each point from a closed polygon's edges (brute force, point to segment)."""
    a, e = outline, np.roll(outline, -1, axis=0) - outline
    t = np.clip(np.einsum("pij,ij->pi", pts[:, None, :] - a, e) / np.einsum("ij,ij->i", e, e), 0.0, 1.0)
    return np.hypot(*(pts[:, None, :] - a - t[..., None] * e).transpose(2, 0, 1)).min(axis=1)


def test_simplify_keeps_every_dropped_vertex_within_its_tolerance():
    # The trace of a pointed shaper tip (sampled train z 19/11/41, m 1.169 mm: 5.61 um against 5 um in the
    # root fillet) is a saw-tooth: points 0.57 um apart on a curve of radius ~10 mm, each followed by a notch
    # 0.087 um deep. Every vertex lies within eps = 0.125 um of the line through its neighbours, so Clipper2's
    # SimplifyPaths (CrossSection.simplify) chained its drops over a 700 um run and moved the outline 5.5 um.
    # The bound is checked from outside: the distance of every original vertex from the simplified outline.
    from types import SimpleNamespace

    import manifold3d as m3

    from sea_design.geometry.profiles import simplify

    eps, R, L = 0.000125, 10.0, 0.7
    th = np.linspace(-L / 2 / R, L / 2 / R, int(L / 0.00057) + 1)
    path = np.column_stack([R * np.sin(th), R - R * np.cos(th)])
    saw = np.empty((2 * len(th), 2))
    saw[0::2], saw[1::2] = path, path + 0.000087 * np.column_stack([-np.sin(th), np.cos(th)])
    cs = m3.CrossSection([np.vstack([saw, [[L / 2, -0.5], [-L / 2, -0.5]]])[::-1]])  # counter-clockwise
    pts = np.vstack(cs.to_polygons())  # the vertices as stored
    out = np.vstack(simplify(cs, eps).to_polygons())
    assert _outline_distance(pts, out).max() <= eps * (1 + 1e-9)
    assert len(out) < len(pts) / 50  # and it still thins: the saw-tooth's notches are below eps
    assert {tuple(v) for v in out.tolist()} <= {tuple(v) for v in pts.tolist()}  # a subset of the vertices
    # A simplify whose vertices are not the input's (another manifold3d): every contour is thinned by itself.
    moved = SimpleNamespace(to_polygons=lambda: [pts + 1e-9])
    out = np.vstack(simplify(SimpleNamespace(to_polygons=lambda: [pts], simplify=lambda e: moved), eps).to_polygons())
    assert _outline_distance(pts, out).max() <= eps * (1 + 1e-9) and len(out) < len(pts) / 50

@pytest.mark.slow
def test_generated_profiles_within_the_chordal_tolerance_sampled_trains():
    # Every tooth space of the reference, and one space each of sampled gear trains that load.
    import sampler

    dev, tol = _profile_deviations(load_spec(reference_spec_path()), lambda z: None)
    assert max(dev.values()) <= tol, dev
    done = 0
    for data in sampler.designs(40, seed=5):
        try:
            spec = load_spec(data)
        except SpecError:
            continue
        dev, tol = _profile_deviations(spec, lambda z: (1,))
        assert max(dev.values()) <= tol, (dev, data["gearbox"])
        done += 1
        if done == 6:
            break
    assert done == 6


def test_shifts_too_negative_for_any_working_angle_fail_the_gear_checks():
    # inv(alpha_w) = 2 tan(alpha) (x_s + x_p) / (z_s + z_p) + inv(alpha) < 0 has no solution (inv >= 0): at
    # 14.5 deg with x = -1 the Newton iteration used to diverge to alpha_w = -1067 rad, a centre distance of
    # -18.8 mm and a contact ratio of 14 that passed. Now the sun-planet pair has no geometry: its checks fail.
    ev = evaluate(_variant(profile_shift_sun=-1.0, profile_shift_planet=-1.0, profile_shift_ring=-1.0,
                           pressure_angle="14.5 deg"))
    assert math.isnan(ev.value("gearbox.center_distance"))
    for cid in ("gearbox.concentricity", "gearbox.contact_ratio_sun_planet"):
        assert not ev.check(cid).ok
    assert not ev.passed


def test_tip_diameters_of_a_spread_pair_khk_worked_example():
    # KHK's profile-shifted pair (m 3 mm, z 12 / 24, x 0.6 / 0.36; Bolsover's reproduction): y = 0.83333, the
    # tips shortened by (x1 + x2 - y) m so the tip clearance stays 0.25 m: outside diameters 44.840 and 79.400 mm.
    from types import SimpleNamespace

    gb = SimpleNamespace(sun_teeth=12, planet_teeth=24, ring_teeth=60, planets=3, module=3e-3, pressure_angle=A20,
                         profile_shift_sun=0.6, profile_shift_planet=0.36, profile_shift_ring=1.32,
                         addendum_coefficient=1.0, dedendum_coefficient=1.25, tip_radius_coefficient=0.38, backlash=0.0)
    t = gear_train(gb)
    assert t.d_a["sun"] * 1e3 == pytest.approx(44.840, abs=5e-4)
    assert t.d_a["planet"] * 1e3 == pytest.approx(79.400, abs=5e-4)


def test_mesh_force_from_the_torque_balance():
    # Ring fixed: the sun carries N_i^o = 3/10 of the output torque (He 2026 Sec. II-A), shared by 4 planets at
    # the sun's reference radius 1.25 x 18 / 2 = 11.25 mm: 3.2 N*m gives 3.2 x 0.3 / (4 x 11.25 mm) = 21.33 N.
    from sea_design.calc.planetary import mesh_force

    t = gear_train(load_spec(reference_spec_path()).gearbox)
    assert mesh_force(3.2, t, 1.0) == pytest.approx(3.2 * 0.3 / (4 * 11.25e-3), rel=1e-12)
    assert mesh_force(3.2, t, 1.3) == pytest.approx(1.3 * 3.2 * 0.3 / (4 * 11.25e-3), rel=1e-12)
