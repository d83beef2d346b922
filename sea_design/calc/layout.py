"""The module's radial and axial stations from the spec and the gear train, and the checks that they fit.

Calculators layer (SI floats, no geometry library). Every radius, thickness and axial station the parts
use is computed here once (:func:`module_layout`); the geometry converts them to millimetres. Whatever
the stations cannot resolve is a ``layout.*`` check (:func:`layout_checks`) naming the dimensions
involved, so plain ``sea check`` says what will not fit before any solid is built.

Axial: z = 0 is the face between spring element and gearbox, +z towards the motor. Spring element
(z < 0): grounded output wall, encoder module standing on it, springs and sliders beside it,
codewheel, the gearbox housing's end wall. Gearbox: carrier plate, planets and sun, carrier cap, the
housing's motor-side wall. Bearing: the triple-ring ball rows. Then the mounting plate and the motor.

Array-first: the stations of one spec are floats, those of a batch arrays over its designs (the same code);
the polygon clearances over the spring element's range are exact (calc/scans.py).

References
----------
1. He, Z. et al., "A Compact MRI-Compatible Series Elastic Actuator ...", IEEE/ASME Trans. Mechatronics, 2026
   (Sec. II-C, Fig. 3: the module's axial stack and its parts).
2. US Digital, EM2 transmissive optical encoder module and disk, datasheets (read gap, track inset).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sea_design.calc import scans
from sea_design.calc.planetary import GearTrain
from sea_design.calc.results import _at

#: Codewheel disk thickness (US Digital 2 in disk), [m].
CODEWHEEL_THICKNESS = 0.5e-3
#: Read gap between the codewheel and the encoder module (US Digital EM2 mounting), and between the wheel
#: and the sliders, [m].
READ_GAP = 0.5e-3
#: The encoder reads the codewheel this far inside its rim, [m].
TRACK_INSET = 3.0e-3
#: Radial gap between the sun hub and its tooth root, [m].
HUB_STEP = 0.5e-3
#: Unit of the structural walls (end walls, rim, sleeve, seat posts), [m]: the walls are multiples of
#: the larger of this and the print's minimum feature, so a finer process does not thin the housings.
WALL_UNIT = 0.5e-3


@dataclass(frozen=True)
class ModuleStations:
    """Stations of the assembled module, [m] (angles [rad])."""

    c: float
    z_spring: float
    z_gearbox: float
    z_bearing: float
    z_plate: float
    z_motor: float
    bottom_wall: float  # the ground housing's output wall, under the springs and sliders
    end_wall: float  # the gearbox housing's end wall on the spring element's side (the codewheel's)
    rim_t: float
    rim_in: float
    housing_r: float
    ground_r: float
    carrier_z0: float
    carrier_t: float
    gear_z0: float
    face: float
    cap_z0: float
    wall_z0: float
    boss_r: float
    pin_r: float
    shaft_r: float
    shaft_flat: float
    shaft_end: float
    hub_r: float
    plate_r: float
    wall_in: float
    wheel_hub_r: float
    wheel_r: float
    wheel_z0: float
    wheel_z1: float
    sleeve_in: float
    sleeve_out: float
    sleeve_z1: float
    od: float
    seat_r: float
    post_depth: float
    slider_r_in: float
    slider_width: float
    slider_z0: float
    slider_z1: float
    spring_z: float
    track_r: float
    module_r0: float
    module_angle: float
    module_z0: float
    module_z1: float
    ball_r: float
    R1: float
    R2: float
    ball_z: float
    race_in: float  # carrier cap's surface under the inner row
    mid_in: float  # middle ring, inner and outer surfaces
    mid_out: float
    race_out: float  # ground ring's surface over the outer row
    plate_bolt_r: float
    encoder_seat: float = 0.0  # height of the encoder module's seat above the output face
    motor_wall: float = 0.0  # the gearbox housing's motor-side wall
    race_wall: float = 0.0  # each race wall beside the ball rows (one minimum feature)


def wall_unit(min_feature):
    """The walls' unit f = max(min_feature, WALL_UNIT): a finer process does not thin the housings, [m]."""
    return np.maximum(min_feature, WALL_UNIT)


def module_layout(spec, train: GearTrain) -> ModuleStations:
    """Every station of the module from the spec (or a batch's ArraySpec) and its gear train, [m]."""
    gb, env, se, br, enc, mot = spec.gearbox, spec.envelope, spec.spring_element, spec.bearing, spec.encoder, spec.motor
    c, f = gb.print_clearance, wall_unit(gb.min_feature)
    z_spring = -env.spring_element_length
    z_gearbox = env.gearbox_length
    z_bearing = z_gearbox + env.bearing_length
    z_plate = z_bearing + env.mounting_plate_thickness
    dev = _deviations(spec)
    bottom_wall, end_wall, rim_t = 3 * f + dev("output_wall"), 2 * f + dev("end_wall"), 4 * f
    housing_r = gb.housing_outer_diameter / 2
    wheel_z1 = -end_wall
    wheel_z0 = wheel_z1 - CODEWHEEL_THICKNESS
    module_z1 = wheel_z0 - READ_GAP
    carrier_t = gb.carrier_thickness
    gear_z0 = c + carrier_t + dev("carrier_plate") + c
    cap_z0 = gear_z0 + gb.face_width + c
    od = se.mean_diameter + se.wire_diameter
    seat_r = np.hypot(se.centerline_radius, se.slider_seat_offset)
    sleeve_in = br.spring_element_bearing_size[1] / 2
    sleeve_out = sleeve_in + 4 * f
    wheel_r = enc.codewheel_diameter / 2
    track_r = wheel_r - TRACK_INSET
    pin_r = gb.planet_pin_diameter / 2
    ring_ra = train.d_a["ring"] / 2
    ball_r = br.ball_diameter / 2
    R1, R2 = br.inner_pitch_diameter / 2, br.outer_pitch_diameter / 2
    slider_z0 = z_spring + bottom_wall + 2 * f
    slider_z1 = module_z1
    return ModuleStations(
        c=c, z_spring=z_spring, z_gearbox=z_gearbox, z_bearing=z_bearing, z_plate=z_plate,
        z_motor=z_plate + mot.thickness, bottom_wall=bottom_wall, end_wall=end_wall, rim_t=rim_t,
        rim_in=housing_r - rim_t, housing_r=housing_r, ground_r=env.diameter / 2, carrier_z0=c, carrier_t=carrier_t,
        gear_z0=gear_z0, face=gb.face_width, cap_z0=cap_z0, wall_z0=cap_z0 + carrier_t + dev("carrier_cap") + c,
        boss_r=gb.output_boss_diameter / 2, pin_r=pin_r, shaft_r=mot.shaft_diameter / 2, shaft_flat=mot.shaft_flat,
        shaft_end=z_plate - mot.shaft_length, hub_r=train.d_f["sun"] / 2 - HUB_STEP,
        plate_r=np.minimum(train.a_sp + pin_r + 6 * f, ring_ra - c - 2 * f),
        wall_in=gb.output_boss_diameter / 2 + 4 * f, wheel_hub_r=enc.codewheel_hub_diameter / 2, wheel_r=wheel_r,
        wheel_z0=wheel_z0, wheel_z1=wheel_z1, sleeve_in=sleeve_in, sleeve_out=sleeve_out,
        sleeve_z1=z_spring + br.spring_element_bearing_size[2], od=od, seat_r=seat_r, post_depth=6 * f,
        slider_r_in=np.maximum(seat_r - od / 2 - f, sleeve_out + c), slider_width=se.slider_width, slider_z0=slider_z0,
        slider_z1=slider_z1, spring_z=(slider_z0 + slider_z1) / 2, track_r=track_r,
        module_r0=np.maximum(track_r - enc.module_size[0] / 2, sleeve_out + c), module_angle=np.pi / se.sliders,
        module_z0=module_z1 - enc.module_size[2], module_z1=module_z1, ball_r=ball_r, R1=R1, R2=R2,
        ball_z=(z_gearbox + z_bearing) / 2, race_in=R1 - 0.7 * ball_r, mid_in=R1 + 0.7 * ball_r,
        mid_out=R2 - 0.7 * ball_r, race_out=R2 + 0.7 * ball_r, plate_bolt_r=env.diameter / 2 - 6 * f,
        encoder_seat=3 * f + dev("encoder_seat"), motor_wall=2 * f + dev("motor_wall"), race_wall=gb.min_feature + dev("race_wall"),
    )


def _deviations(spec):
    """The build deviation of a printed feature (spec/printed.py) of a batch, [m]: 0 for a spec and unless a
    tolerance study samples it."""
    build = getattr(spec, "build", None)
    return (lambda name: getattr(build, name)) if build is not None else (lambda name: 0.0)


def seat_posts(L: ModuleStations, ground: np.ndarray, slider: np.ndarray) -> np.ndarray:
    """Corners (..., n, 4, 2) of each grounded seat post: a block behind the ground seat, along the spring, [m]."""
    return post_corners(ground, slider, L.od, L.post_depth)


def post_corners(ground, slider, od, depth) -> np.ndarray:
    """Corners (..., n, 4, 2) of the seat posts of springs of outer diameter od, each a block ``depth`` deep
    behind its ground seat along the spring and 0.2 mm wider than the coil either side, [m]."""
    u = slider - ground
    u = u / np.hypot(u[..., 0], u[..., 1])[..., None]
    nrm = np.stack([-u[..., 1], u[..., 0]], axis=-1)
    w = (np.asarray(od) / 2 + 0.2e-3)[..., None, None]
    back = ground - np.asarray(depth)[..., None, None] * u
    return np.stack([ground + w * nrm, ground - w * nrm, back - w * nrm, back + w * nrm], axis=-2)


def radial_box(angle, r0, r1, half_width) -> np.ndarray:
    """Corners (..., 4, 2) of a box from radius r0 to r1, half_width either side of the ray at ``angle``, [m]."""
    e = np.stack([np.cos(angle), np.sin(angle)], axis=-1)
    t = np.stack([-np.sin(angle), np.cos(angle)], axis=-1)
    r0, r1, w = (np.asarray(x)[..., None] for x in (r0, r1, half_width))
    return np.stack([r0 * e - w * t, r1 * e - w * t, r1 * e + w * t, r0 * e + w * t], axis=-2)


def encoder_box(spec, L: ModuleStations) -> np.ndarray:
    """Corners (..., 4, 2) of the encoder module's footprint, radial from module_r0, at module_angle, [m]."""
    mr, mt = spec.encoder.module_size[0], spec.encoder.module_size[1]
    return radial_box(L.module_angle, L.module_r0, L.module_r0 + mr, mt / 2)


def slider_box(L: ModuleStations, angle) -> np.ndarray:
    """Corners (..., 4, 2) of a slider block at ``angle``: from slider_r_in into the rim, [m]."""
    return radial_box(angle, L.slider_r_in, L.rim_in + L.rim_t / 4, L.slider_width / 2)


def _mm(x, i: int) -> str:
    """Design i's value of x (one value or one per design), in mm to 4 digits."""
    return f"{_at(x, i) * 1e3:.4g} mm"




def layout_checks(spec, train: GearTrain, E: dict, b, applies=True, one=None) -> ModuleStations:
    """Add the ``layout.*`` checks (what the stations cannot resolve) to a Checks builder, for the designs
    ``applies`` marks (those whose gears have geometry); return the stations. ``E``: the spring element's
    figures (calc/element.py); ``one``: the spec of a batch of one, whose stations are built from its scalars."""
    L = module_layout(one if one is not None else spec, train)
    _axial_checks(spec, L, b, applies)
    _radial_checks(spec, train, L, b, applies)
    _spring_element_checks(spec, L, E, b, applies)
    return L


def _axial_terms(spec, L: ModuleStations) -> list[dict]:
    """The axial checks' terms: id, value, bound, text, and ``length``, the envelope length whose growth raises
    value - bound one for one (None where no envelope length moves it)."""
    env, mot, enc, br, f = spec.envelope, spec.motor, spec.encoder, spec.bearing, spec.gearbox.min_feature
    room = 2 * np.minimum(L.spring_z - (L.z_spring + L.bottom_wall), L.wheel_z0 - L.spring_z) - 2 * L.c
    return [
        dict(id="layout.gearbox_length", value=env.gearbox_length, bound=L.wall_z0 + L.motor_wall,
             length="gearbox_length", allowance=4 * L.c,  # the separately printed parts' axial play
             what="envelope.gearbox_length vs carrier plate + planets + carrier cap + motor-side wall",
             detail=lambda i: f"4 x print_clearance {_mm(L.c, i)} + 2 x carrier_thickness {_mm(L.carrier_t, i)} + "
                              f"face_width {_mm(L.face, i)} + wall {_mm(L.motor_wall, i)}",
             stack=[("gearbox housing depth", "envelope.gearbox_length", env.gearbox_length, 1),
                    ("carrier plate", "build.carrier_plate", L.carrier_t, -1),
                    ("planets' face width", "gearbox.face_width", L.face, -1),
                    ("carrier cap", "build.carrier_cap", L.carrier_t, -1),
                    ("motor-side wall", "build.motor_wall", L.motor_wall, -1),
                    ("4 print clearances (the designed play)", None, 4 * L.c, -1)]),
        dict(id="layout.spring_element_length", value=env.spring_element_length, length="spring_element_length",
             bound=L.encoder_seat + enc.module_size[2] + READ_GAP + CODEWHEEL_THICKNESS + L.end_wall,
             stack=[("ground housing depth", "envelope.spring_element_length", env.spring_element_length, 1),
                    ("encoder module's seat", "build.encoder_seat", L.encoder_seat, -1),
                    ("encoder module (bought)", None, enc.module_size[2], -1),
                    ("read gap (designed)", None, READ_GAP, -1), ("codewheel (bought)", None, CODEWHEEL_THICKNESS, -1),
                    ("end wall", "build.end_wall", L.end_wall, -1)],
             what="envelope.spring_element_length vs encoder seat + encoder module + read gap + codewheel + end wall",
             detail=lambda i: f"encoder.module_size axial {_mm(enc.module_size[2], i)}"),
        dict(id="layout.spring_height", value=room, bound=L.od, length="spring_element_length",
             what="axial room for the coils between the output wall and the codewheel vs the spring's outer diameter",
             detail=lambda i: f"spring_element.mean_diameter + wire_diameter = {_mm(L.od, i)}; envelope."
                              f"spring_element_length {_mm(env.spring_element_length, i)}"),
        dict(id="layout.bearing_sleeve", value=L.wheel_z0 - L.c - L.sleeve_z1, bound=0.0, length="spring_element_length",
             what="gap from the spring-element bearing's sleeve to the codewheel hub",
             detail=lambda i: f"bearing.spring_element_bearing_size width {_mm(br.spring_element_bearing_size[2], i)}"),
        dict(id="layout.bearing_length", value=env.bearing_length, bound=2 * (L.ball_r + L.c / 2 + L.race_wall + L.c),
             length="bearing_length", what="envelope.bearing_length vs ball + race walls + clearances",
             detail=lambda i: f"bearing.ball_diameter {_mm(2 * L.ball_r, i)}, min_feature {_mm(f, i)}"),
        dict(id="layout.motor_shaft_end", value=L.shaft_end, bound=L.gear_z0, length="gearbox_length",
             what="motor shaft's end vs the top of the carrier plate + clearance (the shaft must stop in the sun)",
             detail=lambda i: f"motor.shaft_length {_mm(mot.shaft_length, i)} from the motor face at z = "
                              f"{_mm(L.z_plate, i)}"),
        # with the shaft's end above the carrier plate (the check above), no envelope length changes this one
        dict(id="layout.motor_shaft_engagement", value=L.z_gearbox - np.maximum(L.shaft_end, L.gear_z0),
             bound=mot.shaft_diameter, length=None, what="length of motor shaft inside the sun vs one shaft diameter",
             detail=lambda i: f"motor.shaft_length {_mm(mot.shaft_length, i)}, envelope.gearbox_length "
                              f"{_mm(env.gearbox_length, i)}"),
    ]


def _axial_checks(spec, L: ModuleStations, b, applies) -> None:
    for t in _axial_terms(spec, L):
        b.check(t["id"], t["value"], t["bound"], "m", t["what"], ">=", "mm", detail=t["detail"],
                allowance=t.get("allowance", 0.0), applies=applies)


def axial_stacks(spec, train: GearTrain) -> dict[str, list[tuple]]:
    """The axial stacks of the layout's sum checks: for each check, its contributions (what, the spec field or
    ``build.NAME`` feature that sets it or None where it is bought or designed, nominal [m], +1 adds to the
    room, -1 takes from it). A tolerance study reports which it varied and how much each spreads."""
    return {t["id"]: t["stack"] for t in _axial_terms(spec, module_layout(spec, train)) if "stack" in t}


def axial_needs(spec, train: GearTrain) -> dict[str, tuple[str | None, object]]:
    """Each axial check's envelope length and the shortest that length may be for the check to pass, [m]:
    the length less the check's value - bound (they move one for one). (None, value - bound) for a check no
    envelope length moves. Of a spec or, with arrays, of a batch: what `sea design` sizes the lengths by."""
    L = module_layout(spec, train)
    out = {}
    for t in _axial_terms(spec, L):
        gap = t["value"] - t["bound"]
        out[t["id"]] = (None, gap) if t["length"] is None else \
            (t["length"], getattr(spec.envelope, t["length"]) - gap)
    return out


def _radial_checks(spec, train: GearTrain, L: ModuleStations, b, applies) -> None:
    gb, br, mot, f, c = spec.gearbox, spec.bearing, spec.motor, spec.gearbox.min_feature, L.c
    ring_ra = train.d_a["ring"] / 2
    rows = (
        ("layout.sun_bore_wall", L.hub_r - L.shaft_r, 2 * f,
         "sun wall between the motor shaft and the sun's hub (root radius less 0.5 mm)",
         lambda i: f"motor.shaft_diameter {_mm(2 * L.shaft_r, i)}, sun root diameter {_mm(train.d_f['sun'], i)}"),
        ("layout.planet_bore_wall", train.d_f["planet"] / 2 - c / 2 - (L.pin_r + c), 2 * f,
         "planet wall between its pin bore and its tooth roots",
         lambda i: f"gearbox.planet_pin_diameter {_mm(2 * L.pin_r, i)}, planet root diameter "
                   f"{_mm(train.d_f['planet'], i)}"),
        ("layout.carrier_plate", L.plate_r - (train.a_sp + L.pin_r), f,
         "carrier plate beyond the planet pins (inside the ring's tips)",
         lambda i: f"ring tip diameter {_mm(2 * ring_ra, i)}, centre distance {_mm(train.a_sp, i)}"),
        ("layout.output_boss", br.spring_element_bearing_size[0], gb.output_boss_diameter,
         "spring-element bearing bore vs the carrier's output boss it carries",
         "bearing.spring_element_bearing_size bore vs gearbox.output_boss_diameter"),
        ("layout.codewheel_hub", L.wheel_hub_r - L.wall_in, f,
         "housing hub for the codewheel, between the boss clearance and the codewheel's hub hole",
         lambda i: f"encoder.codewheel_hub_diameter {_mm(2 * L.wheel_hub_r, i)}, gearbox.output_boss_diameter "
                   f"{_mm(2 * L.boss_r, i)} + 2 x {_mm(L.wall_in - L.boss_r, i)}"),
        ("layout.codewheel_rim", L.rim_in - c - L.wheel_r, 0.0, "gap from the codewheel to the housing's rim",
         lambda i: f"encoder.codewheel_diameter {_mm(2 * L.wheel_r, i)}, gearbox.housing_outer_diameter "
                   f"{_mm(2 * L.housing_r, i)} less a {_mm(L.rim_t, i)} rim"),
        ("layout.bearing_inner_ring", L.race_in - (L.hub_r + c), 2 * f,
         "carrier cap's race ring under the inner ball row, around the sun hub",
         lambda i: f"bearing.inner_pitch_diameter {_mm(2 * L.R1, i)}, ball {_mm(2 * L.ball_r, i)}"),
        ("layout.bearing_inner_row", ring_ra - c - L.race_in, 0.0, "the cap's race ring inside the ring gear's tips",
         lambda i: f"bearing.inner_pitch_diameter {_mm(2 * L.R1, i)}, ring tip diameter {_mm(2 * ring_ra, i)}"),
        ("layout.bearing_middle_ring", L.housing_r - L.mid_out, 0.0,
         "middle ring (gearbox housing) under the outer ball row within the housing's outer radius",
         lambda i: f"bearing.outer_pitch_diameter {_mm(2 * L.R2, i)}, gearbox.housing_outer_diameter "
                   f"{_mm(2 * L.housing_r, i)}"),
        ("layout.bearing_outer_ring", L.ground_r - L.race_out, 2 * f,
         "grounded ring over the outer ball row, inside the envelope",
         lambda i: f"bearing.outer_pitch_diameter {_mm(2 * L.R2, i)}, envelope.diameter {_mm(2 * L.ground_r, i)}"),
        ("layout.ground_shell", L.ground_r - (L.housing_r + c), 2 * f, "grounded shell around the gearbox housing",
         lambda i: f"envelope.diameter {_mm(2 * L.ground_r, i)}, gearbox.housing_outer_diameter "
                   f"{_mm(2 * L.housing_r, i)}"),
        ("layout.motor_bolts", L.ground_r - (mot.bolt_circle / 2 + 1.7e-3), f,
         "mounting plate beyond the motor's M3 clearance holes",
         lambda i: f"motor.bolt_circle {_mm(mot.bolt_circle, i)}, envelope.diameter {_mm(2 * L.ground_r, i)}"),
    )
    for key, value, bound, what, detail in rows:
        b.check(key, value, bound, "m", what, ">=", "mm", detail=detail, applies=applies)


def _spring_element_checks(spec, L: ModuleStations, E: dict, b, applies) -> None:
    se, enc, c = spec.spring_element, spec.encoder, L.c
    inner = E["centerline_min"] - L.od / 2
    b.check("layout.spring_inner", inner - c, L.sleeve_out, "m",
            "innermost coil over the range vs the spring-element bearing's sleeve + clearance", ">=", "mm",
            applies=applies,
            detail=lambda i: f"spring_element.centerline_radius {_mm(se.centerline_radius, i)}, coil diameter "
                             f"{_mm(L.od, i)}, bearing.spring_element_bearing_size outer {_mm(2 * L.sleeve_in, i)} + "
                             f"{_mm(L.sleeve_out - L.sleeve_in, i)} sleeve")
    outer = _outer_radius(L, E, spec.n)
    room = _room(spec, L, E)
    b.check("layout.spring_outer", L.rim_in - c, outer, "m",
            "housing rim's inner radius less clearance vs the outermost coil or seat post", ">=", "mm", applies=applies,
            detail=lambda i: f"spring_element.centerline_radius {_mm(se.centerline_radius, i)}, slider_seat_offset "
                             f"{_mm(se.slider_seat_offset, i)}, free_length {_mm(se.free_length, i)}, "
                             f"gearbox.housing_outer_diameter {_mm(2 * L.housing_r, i)}")
    b.check("layout.slider_reach", L.seat_r - L.od / 2, L.slider_r_in, "m",
            "slider's inner end (outside the bearing sleeve) vs the inner edge of the spring seat it carries",
            ">=", "mm", applies=applies,
            detail=lambda i: f"seat radius {_mm(L.seat_r, i)}, sleeve {_mm(L.sleeve_out, i)} + clearance")
    mr = enc.module_size[0]
    b.check("layout.encoder_radial", L.rim_in - c, np.hypot(L.module_r0 + mr, enc.module_size[1] / 2), "m",
            "housing rim's inner radius less clearance vs the encoder module's outer corners", ">=", "mm",
            applies=applies,
            detail=lambda i: f"encoder.module_size radial {_mm(mr, i)} from {_mm(L.module_r0, i)} (codewheel track at "
                             f"{_mm(L.track_r, i)}, sleeve at {_mm(L.sleeve_out, i)})")
    b.check("layout.encoder_track", L.track_r, L.module_r0, "m",
            "codewheel track radius vs the encoder module's inner end (the module must reach the track)", ">=", "mm",
            applies=applies,
            detail=lambda i: f"encoder.codewheel_diameter {_mm(2 * L.wheel_r, i)}; the module cannot sit inside the "
                             f"sleeve at {_mm(L.sleeve_out, i)}")
    b.check("layout.encoder_room", lambda: room()[0], c, "m", "encoder module's gap to the springs, seat posts and sliders", ">=",
            "mm", applies=applies,
            detail=lambda i: f"closest: {_encoder_what(_at(room()[1], i))}; encoder.module_size tangential "
                             f"{_mm(enc.module_size[1], i)} at {math.degrees(_at(L.module_angle, i)):g} deg between sliders")
    b.check("layout.slider_posts", lambda: room()[2], c, "m", "sliders' gap to the other sliders' seat posts over the range",
            ">=", "mm", applies=applies & (np.asarray(se.sliders) >= 2), detail=lambda i: _post_what(_at(room()[3], i)))


def _encoder_what(code: float) -> str:
    from sea_design.calc.element import spring_name

    k = int(code)
    if k >= 3000:
        return f"slider {k - 3000 + 1}"
    return f"seat post of {spring_name(k - 1000)}" if k < 2000 else spring_name(k - 2000)


def _post_what(code: float) -> str:
    from sea_design.calc.element import spring_name

    j, i = divmod(int(code), 100)
    return f"slider {j + 1} / seat post of {spring_name(i)}"


def _pick(x, idx):
    a = np.asarray(x)
    return a if idx is None or a.ndim == 0 or a.shape[0] == 1 else a[idx]


def _by_group(E: dict, n: int, fn, width: int):
    """fn(idx, ns, layout, pick) of each slider-count group of the spring element, gathered into ``width``
    arrays over the designs (one group: as fn returns them)."""
    out = [np.full(n, np.nan) for _ in range(width)]
    for idx, ns, lay, _ in E["groups"]:
        values = fn(idx, ns, lay, lambda x: _pick(x, idx))
        if idx is None:
            return values
        for k, v in enumerate(values):
            out[k][idx] = np.broadcast_to(v, (len(idx),))
    return tuple(out)


def _outer_radius(L: ModuleStations, E: dict, n: int):
    """The outermost coil or seat-post corner of each design (layout.spring_outer): the slider seats keep their
    radius as they turn, so max(|G|, |S0|) + OD/2, and the posts' corners."""
    def radius(idx, ns, lay, pk):
        posts = post_corners(lay.ground, lay.slider, pk(L.od), pk(L.post_depth))
        r = np.maximum(np.hypot(lay.ground[..., 0], lay.ground[..., 1]).max(-1),
                       np.hypot(lay.slider[..., 0], lay.slider[..., 1]).max(-1)) + pk(L.od) / 2
        return (np.maximum(r, np.hypot(posts[..., 0], posts[..., 1]).max(axis=(-1, -2))),)
    return _by_group(E, n, radius, 1)[0]


def _room(spec, L: ModuleStations, E: dict):
    """A function giving, on first use, the encoder module's and the sliders' exact gaps over the range
    (layout.encoder_room, layout.slider_posts; calc/scans.py's room kernel) with what is closest: four arrays."""
    cache = []

    def rows(idx, ns, lay, pk):
        posts = post_corners(lay.ground, lay.slider, pk(L.od), pk(L.post_depth))
        mr, mt = spec.encoder.module_size[0], spec.encoder.module_size[1]
        box = radial_box(pk(L.module_angle), pk(L.module_r0), pk(L.module_r0 + mr), pk(mt) / 2)
        head = [lay.count, ns, pk(spec.spring_element.range), pk(L.slider_r_in), pk(L.rim_in + L.rim_t / 4),
                pk(L.slider_width) / 2, pk(L.od) / 2]
        shape = np.broadcast_shapes(lay.ground.shape[:-2], posts.shape[:-3], box.shape[:-2], *(np.shape(h) for h in head))
        cols = [np.broadcast_to(np.asarray(h, dtype=float), shape)[..., None] for h in head]
        n = lay.count
        cols += [np.broadcast_to(a, shape + a.shape[-2:]).reshape(shape + (2 * n,)) for a in (lay.ground, lay.slider)]
        cols += [np.broadcast_to(np.asarray(v, dtype=float), shape + v.shape) for v in (lay.slider_of, lay.slider_angles)]
        cols += [np.broadcast_to(posts, shape + posts.shape[-3:]).reshape(shape + (8 * n,)),
                 np.broadcast_to(box, shape + box.shape[-2:]).reshape(shape + (8,))]
        res = scans.run("room", np.concatenate(cols, axis=-1), width=4)
        return tuple(res[..., k] for k in range(4))

    def get():
        if not cache:
            cache.append(_by_group(E, spec.n, rows, 4))
        return cache[0]
    return get


# ------------------------------------------------------------------------------- sizing rules (designed modules)
#
# `sea design` sizes the radial stations of a module it designs from its gears, springs and envelope with the rules
# below; a spec (the reference's included) keeps the dimensions it states. Each rule is the smallest dimension the
# layout checks above accept, so a designed module is as small as its parts allow and no larger.

#: Wall the ground housing needs outside the gearbox housing: the plate bolts' M2.5 taps sit 3 mm inside the
#: envelope radius, so the shell is the tap's 2.5 mm plus 2 x 1.125 mm of wall around it, [m] (the reference:
#: (80 - 68) / 2 - 0.25 mm clearance - 1 mm of margin to the 80 mm envelope = 4.75 mm).
GROUND_WALL = 4.75e-3
#: The outer ball row's pitch radius lies this far inside the gearbox housing's outer radius (the reference's
#: Ø56 mm row in its Ø68 mm housing), so the ground ring keeps the reference's section over the row, [m].
OUTER_ROW_INSET = 6.0e-3
#: Ball spacing on a pitch circle in ball diameters: the reference has 18 balls of 4 mm on Ø32 mm (1.40 d) and
#: 30 on Ø56 mm (1.47 d); a designed bearing fills its circles at 1.40 d, the closer of the two.
BALL_SPACING = 1.40
#: Step of the designed pitch diameters, [m] (a bearing ring is turned or printed to 0.1 mm).
PITCH_STEP = 0.1e-3


def mm_up(x):
    """x rounded up to the whole millimetre, [m] (1e-9 m of float noise tolerated)."""
    return np.ceil(np.asarray(x) * 1e3 - 1e-6) * 1e-3


def _mm_down(x):
    """x rounded down to the whole millimetre, [m]."""
    return np.floor(np.asarray(x) * 1e3 + 1e-6) * 1e-3


def envelope_diameter_sized(housing_outer_diameter, motor_diameter, print_clearance):
    """The module's diameter: the larger of the motor's and the gearbox housing's plus the clearance and the ground
    housing's wall (layout.ground_shell with GROUND_WALL), whole mm, [m].

    >>> round(float(envelope_diameter_sized(68e-3, 75e-3, 0.25e-3)) * 1e3, 3)   # the reference's Ø80 holds Ø78
    78.0
    """
    return mm_up(np.maximum(motor_diameter, np.asarray(housing_outer_diameter) + 2 * (print_clearance + GROUND_WALL)))


def housing_room(envelope_diameter, print_clearance):
    """The largest gearbox housing outer diameter an envelope diameter holds (envelope_diameter_sized inverted),
    whole mm, [m].

    >>> round(float(housing_room(110e-3, 0.25e-3)) * 1e3, 3)
    100.0
    """
    return _mm_down(np.asarray(envelope_diameter) - 2 * (print_clearance + GROUND_WALL))


def housing_for_rim(radius, print_clearance, min_feature):
    """The smallest housing outer diameter whose rim (4 wall units thick) leaves ``radius`` plus the print
    clearance inside it (layout.spring_outer, layout.codewheel_rim, layout.encoder_radial), [m] (not rounded:
    the search rounds the largest need of a design up to the whole mm, with the build spread's allowance)."""
    return 2 * (np.asarray(radius) + print_clearance + 4 * wall_unit(min_feature))


def housing_for_parts(spec, train: GearTrain):
    """The smallest housing outer diameter the bought parts inside the rim ask, whatever the gears and springs:
    the codewheel (layout.codewheel_rim) and the encoder module's outer corners (layout.encoder_radial), [m].
    ``train``: any gear train (these stations do not depend on it)."""
    L = module_layout(spec, train)
    mr, mt = spec.encoder.module_size[0], spec.encoder.module_size[1]
    reach = np.maximum(L.wheel_r, np.hypot(L.module_r0 + mr, mt / 2))
    return housing_for_rim(reach, spec.gearbox.print_clearance, spec.gearbox.min_feature)


def outer_row_pitch_diameter(housing_outer_diameter):
    """The outer ball row's pitch diameter: OUTER_ROW_INSET inside the housing's outer radius, [m]."""
    return np.asarray(housing_outer_diameter) - 2 * OUTER_ROW_INSET


def ball_count(pitch_diameter, ball_diameter):
    """Balls on a pitch circle at BALL_SPACING ball diameters apart (the spec's own limit is n d < pi D).

    >>> int(ball_count(56e-3, 4e-3))   # the reference's outer row has 30 at 1.47 d
    31
    """
    return np.floor(np.pi * np.asarray(pitch_diameter) / (BALL_SPACING * ball_diameter) + 1e-9)


def inner_row_sizing(train: GearTrain, spec):
    """The inner ball row of a designed module's bearing from its gear train, and the housing it needs, [m].

    The row's race on the carrier cap (pitch radius less 0.7 ball radii) lies between the sun hub plus clearance
    and two walls (layout.bearing_inner_ring) and the ring gear's tips less clearance (layout.bearing_inner_row);
    the pitch radius is put in the middle of that room, but no further out than leaves the middle ring four wall
    units between its two races under the outer row (whose radius follows the housing: outer_row_pitch_diameter).
    Returns (the inner pitch diameter in PITCH_STEP steps, the smallest housing outer diameter for it and for the
    ring gear's wall (gearbox.ring_wall: 4 min_feature outside the ring's root circle), not rounded), [m].
    """
    gb, br = spec.gearbox, spec.bearing
    c, f, b_r = gb.print_clearance, wall_unit(gb.min_feature), br.ball_diameter / 2
    hub_r = train.d_f["sun"] / 2 - HUB_STEP
    lo = hub_r + c + 2 * f + 0.7 * b_r                   # pitch radius at the hub's limit
    hi = train.d_a["ring"] / 2 - c + 0.7 * b_r           # pitch radius at the ring tips' limit
    gap = 1.4 * b_r + 4 * f                              # pitch radii of the two rows apart, at least
    lo_step = np.ceil(lo / PITCH_STEP - 1e-6) * PITCH_STEP
    housing = np.maximum(train.d_f["ring"] + 8 * gb.min_feature, 2 * (lo_step + gap + OUTER_ROW_INSET))
    r1 = np.minimum((lo + hi) / 2, outer_row_pitch_diameter(housing) / 2 - gap)
    r1 = np.maximum(np.floor(r1 / PITCH_STEP + 1e-6) * PITCH_STEP, lo_step)
    return 2 * r1, housing
