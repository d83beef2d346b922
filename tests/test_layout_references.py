"""The module's stations and layout checks (calc/layout.py) against what they claim, measured from outside:
an envelope length grown by a tenth of a millimetre moves each axial check's room by exactly that (a finite
difference through `evaluate_batch`); the axial stacks a tolerance study reports add up to the checks' room;
parts that move against each other are one print clearance apart; the reference's stack adds up as the paper's
Fig. 3 and the bought parts' datasheets give it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sea_design import evaluate_batch
from sea_design.calc.layout import (
    CODEWHEEL_THICKNESS,
    READ_GAP,
    axial_needs,
    axial_stacks,
    module_layout,
    radial_box,
)
from sea_design.calc.planetary import gear_train
from sea_design.spec import load_spec, reference_spec_path

H = 1e-4  # 0.1 mm

#: Each axial check's envelope length (the one that moves its room one for one), as its text names it.
LENGTHS = {"layout.gearbox_length": "gearbox_length", "layout.spring_element_length": "spring_element_length",
           "layout.spring_height": "spring_element_length", "layout.bearing_sleeve": "spring_element_length",
           "layout.bearing_length": "bearing_length", "layout.motor_shaft_end": "gearbox_length"}


@pytest.fixture(scope="module")
def spec():
    return load_spec(reference_spec_path())


@pytest.fixture(scope="module")
def stations(spec):
    return module_layout(spec, gear_train(spec.gearbox))


def _room(res, check):
    c = res.check(check)
    return c.value - c.bound


def test_an_envelope_length_moves_its_checks_room_one_for_one(spec):
    # Every envelope length 0.1 mm longer, one at a time: the room (value - bound) of the checks it moves grows by
    # 0.1 mm (the motor shaft's end moves down with a longer gearbox: 0.1 mm more reach past the carrier plate),
    # the others' stay. This is what `sea design` sizes the lengths by (axial_needs).
    for field in ("gearbox_length", "spring_element_length", "bearing_length"):
        base = getattr(spec.envelope, field)
        res = evaluate_batch({f"envelope.{field}": [base, base + H]}, spec)
        for check, length in LENGTHS.items():
            r = _room(res, check)
            expected = H if length == field else 0.0
            if check == "layout.motor_shaft_end" and field == "bearing_length":
                expected = H  # the motor face moves away with the bearing too: the shaft's end rises with it
            assert r[1] - r[0] == pytest.approx(expected, abs=1e-12), (field, check)


def test_axial_needs_are_the_shortest_lengths_that_pass(spec):
    # Set each length to what axial_needs says it must be at least: every check it names then sits at its bound
    # (room 0 to rounding), and 0.01 mm shorter fails it.
    needs = axial_needs(spec, gear_train(spec.gearbox))
    for check, (length, need) in needs.items():
        if length is None:
            continue
        res = evaluate_batch({f"envelope.{length}": [need, need - 1e-5]}, spec)
        r = _room(res, check)
        assert r[0] == pytest.approx(0.0, abs=1e-12), check
        assert r[1] == pytest.approx(-1e-5, abs=1e-12), check


def test_axial_stacks_add_up_to_the_checks_room(spec):
    # The stack a tolerance study reports for a check (each contribution +1 adds room, -1 takes it) sums to the
    # room the check holds to 0, on the reference and on variants that move each contribution.
    res = evaluate_batch({"gearbox.face_width": [spec.gearbox.face_width, 8e-3, 12e-3],
                          "gearbox.carrier_thickness": [spec.gearbox.carrier_thickness, 2.5e-3, 4e-3],
                          "gearbox.print_clearance": [spec.gearbox.print_clearance, 0.25e-3, 0.4e-3]}, spec)
    for i in range(3):
        row = res.inputs.spec(i)
        stacks = axial_stacks(row, gear_train(row.gearbox))
        assert set(stacks) == {"layout.gearbox_length", "layout.spring_element_length"}
        for check, parts in stacks.items():
            total = sum(sign * nominal for _what, _field, nominal, sign in parts)
            assert total == pytest.approx(res.check(check).value[i] - res.check(check).bound[i], abs=1e-12), (i, check)


def test_reference_stacks_as_the_parts_give_them(spec, stations):
    # He et al. 2026, Fig. 3 / Sec. II-C: the 18 mm gearbox holds a 3 mm carrier plate, the 10 mm planets and a
    # 3 mm carrier cap; with four 0.3 mm print clearances and the 1 mm motor-side wall (2 walls of 0.5 mm):
    # 3 + 10 + 3 + 1 + 1.2 = 18.2 mm of parts, 1.2 mm of it designed play, so 18 mm passes within the play.
    gb, env = spec.gearbox, spec.envelope
    need = 2 * gb.carrier_thickness + gb.face_width + 2 * max(gb.min_feature, 0.5e-3) + 4 * gb.print_clearance
    res = evaluate_batch({"envelope.gearbox_length": [env.gearbox_length]}, spec)
    c = res.check("layout.gearbox_length")
    assert c.bound[0] == pytest.approx(need, rel=1e-12)
    # The spring element's 12 mm: the EM2 module (8.4 mm, reconstructed) on its seat, the read gap and the disk
    # (US Digital: 0.5 mm gap, 0.5 mm disk) and the gearbox housing's end wall.
    c = res.check("layout.spring_element_length")
    assert c.bound[0] == pytest.approx(stations.encoder_seat + spec.encoder.module_size[2] + READ_GAP
                                       + CODEWHEEL_THICKNESS + stations.end_wall, rel=1e-12)
    # The axial stations in order, from the output wall to the motor face, the module 66 mm long (Sec. II-C).
    L = stations
    order = [L.z_spring, L.slider_z0, L.spring_z, L.slider_z1, L.wheel_z0, L.wheel_z1, 0.0, L.carrier_z0,
             L.gear_z0, L.cap_z0, L.wall_z0, L.z_gearbox, L.ball_z, L.z_bearing, L.z_plate, L.z_motor]
    assert all(a < b for a, b in zip(order, order[1:])), order
    assert L.z_motor - L.z_spring == pytest.approx(0.066, abs=1e-9)
    assert L.wheel_z1 - L.wheel_z0 == pytest.approx(CODEWHEEL_THICKNESS)


def test_moving_parts_are_one_print_clearance_apart(stations, spec):
    # Parts printed separately that turn against each other are a print clearance c apart (MJF's process
    # minimum, the spec's gearbox.print_clearance): the carrier plate on the housing's floor, the planets
    # above it, the cap above the planets, the housing's wall above the cap.
    L, c, ct = stations, spec.gearbox.print_clearance, spec.gearbox.carrier_thickness
    assert L.carrier_z0 - 0.0 == pytest.approx(c)
    assert L.gear_z0 - (L.carrier_z0 + ct) == pytest.approx(c)
    assert L.cap_z0 - (L.gear_z0 + L.face) == pytest.approx(c)
    assert L.wall_z0 - (L.cap_z0 + ct) == pytest.approx(c)
    # The springs sit midway between the sliders' floor and top (the coils centred in their slot).
    assert L.spring_z - L.slider_z0 == pytest.approx(L.slider_z1 - L.spring_z)
    # The ball rows midway through the bearing's length, their races 0.7 ball radii either side of the pitch.
    assert L.ball_z == pytest.approx((L.z_gearbox + L.z_bearing) / 2)
    assert (L.mid_in - L.race_in, L.race_out - L.mid_out) == pytest.approx((1.4 * L.ball_r, 1.4 * L.ball_r))
    assert (L.race_in + L.mid_in) / 2 == pytest.approx(spec.bearing.inner_pitch_diameter / 2)
    assert (L.mid_out + L.race_out) / 2 == pytest.approx(spec.bearing.outer_pitch_diameter / 2)


def test_radii_from_the_bought_parts(stations, spec):
    # Radii are halves of the diameters the datasheets and the spec give (US Digital 2 in disk: 50.8 mm; the
    # bearing's 32 mm outer diameter; the module's 80 mm envelope), and the codewheel track 3 mm inside its rim.
    L = stations
    assert 2 * L.wheel_r == pytest.approx(2 * 25.4e-3, rel=1e-9)
    assert L.track_r == pytest.approx(L.wheel_r - 3e-3)
    assert 2 * L.sleeve_in == pytest.approx(spec.bearing.spring_element_bearing_size[1])
    assert 2 * L.ground_r == pytest.approx(spec.envelope.diameter)
    assert 2 * L.housing_r == pytest.approx(spec.gearbox.housing_outer_diameter)
    assert (2 * L.R1, 2 * L.R2) == pytest.approx((spec.bearing.inner_pitch_diameter, spec.bearing.outer_pitch_diameter))
    assert 2 * L.pin_r == pytest.approx(spec.gearbox.planet_pin_diameter)
    assert L.od == pytest.approx(spec.spring_element.mean_diameter + spec.spring_element.wire_diameter)
    assert L.seat_r == pytest.approx(math.hypot(spec.spring_element.centerline_radius,
                                                spec.spring_element.slider_seat_offset))
    # The encoder module sits midway between two sliders (of n, pi / n from the first).
    assert L.module_angle == pytest.approx(math.pi / spec.spring_element.sliders)


@pytest.mark.parametrize("angle", [0.0, 0.4, -2.1, math.pi / 2])
def test_radial_box_is_the_rectangle_it_names(angle):
    # A box from r0 to r1, w either side of the ray: its corners' area by the shoelace formula is (r1 - r0) 2w,
    # every corner lies at the right distance along and across the ray.
    r0, r1, w = 0.011, 0.019, 0.003
    box = radial_box(angle, r0, r1, w)
    x, y = box[:, 0], box[:, 1]
    area = 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    assert area == pytest.approx((r1 - r0) * 2 * w, rel=1e-12)
    e, t = np.array([math.cos(angle), math.sin(angle)]), np.array([-math.sin(angle), math.cos(angle)])
    along, across = box @ e, box @ t
    assert sorted(np.round(along, 12)) == pytest.approx([r0, r0, r1, r1])
    assert sorted(np.round(across, 12)) == pytest.approx([-w, -w, w, w])


def test_a_batch_of_mixed_slider_counts_gives_each_design_its_own_layout():
    # The layout's scans run per slider-count group of a batch; each design's layout checks must be the ones it
    # gets evaluated alone (a batch of one), whatever the other designs in the batch.
    import tomllib

    from sea_design import evaluate

    data = tomllib.loads(reference_spec_path().read_text(encoding="utf-8"))
    specs = []
    for ns in (3, 1, 2):
        d = {k: dict(v) if isinstance(v, dict) else v for k, v in data.items()}
        d["spring_element"].update(sliders=ns, springs=2 * ns)
        specs.append(load_spec(d))
    res = evaluate_batch(specs)
    for i, s in enumerate(specs):
        alone = {c.id: c for c in evaluate(s).checks if c.id.startswith("layout.")}
        row = {c.id: c for c in res[i].checks if c.id.startswith("layout.")}
        assert set(row) == set(alone), i
        for k, c in alone.items():
            assert (row[k].value, row[k].bound, row[k].ok) == pytest.approx((c.value, c.bound, c.ok), rel=1e-12,
                                                                           abs=1e-15), (i, k)


def test_radial_box_of_many_angles_is_each_angles_box():
    # A batch's boxes (one angle per design) are the boxes of each angle alone, corners last: (n, 4, 2).
    angles = np.array([0.0, 0.4, -2.1, math.pi / 2])
    boxes = radial_box(angles, 0.011, 0.019, 0.003)
    assert boxes.shape == (4, 4, 2)
    for k, a in enumerate(angles):
        assert boxes[k] == pytest.approx(radial_box(float(a), 0.011, 0.019, 0.003), abs=1e-15)


def test_planet_bore_wall_is_the_printed_planets_wall(spec):
    # The wall layout.planet_bore_wall holds to 2 x min_feature, measured on the printed planet's section that
    # the geometry builds (geometry/profiles.py: the generated outline offset by manifold3d by half the print
    # clearance into the material, less the pin bore with its clearance): its root's smallest radius less the
    # bore's radius, within the profile's chordal tolerance.
    import manifold3d as m3

    from sea_design.geometry.parts import _gears
    from sea_design.geometry.profiles import external_profile

    train = gear_train(spec.gearbox)
    L = module_layout(spec, train)
    tol = spec.gearbox.chordal_tolerance * 1e3
    planet = external_profile(_gears(train)[1], tol).offset(-L.c * 1e3 / 2, m3.JoinType.Round)
    r_root = min(float(np.min(np.hypot(p[:, 0], p[:, 1]))) for p in planet.to_polygons())
    wall = r_root - (L.pin_r + L.c) * 1e3
    res = evaluate_batch({"gearbox.print_clearance": [spec.gearbox.print_clearance]}, spec)
    assert res.check("layout.planet_bore_wall").value[0] * 1e3 == pytest.approx(wall, abs=2 * tol)


def test_the_inner_ball_row_must_clear_the_ring_gears_tips(spec):
    # The carrier cap's race ring (0.7 ball radii inside the inner pitch circle) turns inside the ring gear's
    # tips (the ring's tip circle, gear_train's d_a), a print clearance c away: a pitch circle that puts the race
    # 0.1 mm beyond that fails layout.bearing_inner_row by 0.1 mm, 0.1 mm inside passes by 0.1 mm.
    train = gear_train(spec.gearbox)
    c, ball_r = spec.gearbox.print_clearance, spec.bearing.ball_diameter / 2
    limit = 2 * (train.d_a["ring"] / 2 - c + 0.7 * ball_r)  # the inner pitch diameter at which the race touches
    res = evaluate_batch({"bearing.inner_pitch_diameter": [limit + 2e-4, limit - 2e-4]}, spec)
    assert res.check("layout.bearing_inner_row").value == pytest.approx([-1e-4, 1e-4], abs=1e-12)
    assert list(res.check("layout.bearing_inner_row").ok) == [False, True]


def test_the_carrier_plate_stays_inside_the_ring_gears_tips(spec):
    # The carrier plate turns inside the ring gear's tip circle (gear_train's d_a), a print clearance and two
    # wall units (f = max(min_feature, 0.5 mm)) away; layout.carrier_plate asks one minimum feature of it beyond
    # the planet pins. A pin so thick that this leaves 0.1 mm less fails by 0.1 mm; 0.1 mm thinner passes by it.
    train = gear_train(spec.gearbox)
    c, feature = spec.gearbox.print_clearance, spec.gearbox.min_feature
    f = max(feature, 0.5e-3)
    pin_r = train.d_a["ring"] / 2 - c - 2 * f - train.a_sp - feature  # the pin radius that leaves exactly that
    res = evaluate_batch({"gearbox.planet_pin_diameter": [2 * (pin_r + 1e-4), 2 * (pin_r - 1e-4)]}, spec)
    col = res.check("layout.carrier_plate")
    assert list(col.value - col.bound) == pytest.approx([-1e-4, 1e-4], abs=1e-12)
