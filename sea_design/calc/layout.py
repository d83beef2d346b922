"""The module's radial and axial stations from the spec and the gear train, and the checks that they fit.

Calculators layer (SI floats, no geometry library). Every radius, thickness and axial station the parts
use is computed here once (:func:`module_layout`); the geometry converts them to millimetres. Whatever
the stations cannot resolve is a ``layout.*`` check (:func:`layout_checks`) naming the dimensions
involved, so plain ``sea check`` says what will not fit before any solid is built.

Axial: z = 0 is the face between spring element and gearbox, +z towards the motor. Spring element
(z < 0): grounded output wall, encoder module standing on it, springs and sliders beside it,
codewheel, the gearbox housing's end wall. Gearbox: carrier plate, planets and sun, carrier cap, the
housing's motor-side wall. Bearing: the triple-ring ball rows. Then the mounting plate and the motor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sea_design.calc.planetary import GearTrain
from sea_design.calc.spring_element import segment_distance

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
    bottom_wall: float
    end_wall: float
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


def module_layout(spec, train: GearTrain) -> ModuleStations:
    """Every station of the module from the spec and its gear train, [m]."""
    gb, env, se, br, enc, mot = spec.gearbox, spec.envelope, spec.spring_element, spec.bearing, spec.encoder, spec.motor
    c, f = gb.print_clearance, max(gb.min_feature, WALL_UNIT)
    z_spring = -env.spring_element_length
    z_gearbox = env.gearbox_length
    z_bearing = z_gearbox + env.bearing_length
    z_plate = z_bearing + env.mounting_plate_thickness
    bottom_wall, end_wall, rim_t = 3 * f, 2 * f, 4 * f
    housing_r = gb.housing_outer_diameter / 2
    wheel_z1 = -end_wall
    wheel_z0 = wheel_z1 - CODEWHEEL_THICKNESS
    module_z1 = wheel_z0 - READ_GAP
    carrier_t = gb.carrier_thickness
    gear_z0 = c + carrier_t + c
    cap_z0 = gear_z0 + gb.face_width + c
    od = se.mean_diameter + se.wire_diameter
    seat_r = math.hypot(se.centerline_radius, se.slider_seat_offset)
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
        gear_z0=gear_z0, face=gb.face_width, cap_z0=cap_z0, wall_z0=cap_z0 + carrier_t + c,
        boss_r=gb.output_boss_diameter / 2, pin_r=pin_r, shaft_r=mot.shaft_diameter / 2, shaft_flat=mot.shaft_flat,
        shaft_end=z_plate - mot.shaft_length, hub_r=train.d_f["sun"] / 2 - HUB_STEP,
        plate_r=min(train.a_sp + pin_r + 6 * f, ring_ra - c - 2 * f),
        wall_in=gb.output_boss_diameter / 2 + 4 * f, wheel_hub_r=enc.codewheel_hub_diameter / 2, wheel_r=wheel_r,
        wheel_z0=wheel_z0, wheel_z1=wheel_z1, sleeve_in=sleeve_in, sleeve_out=sleeve_out,
        sleeve_z1=z_spring + br.spring_element_bearing_size[2], od=od, seat_r=seat_r, post_depth=6 * f,
        slider_r_in=max(seat_r - od / 2 - f, sleeve_out + c), slider_width=se.slider_width, slider_z0=slider_z0,
        slider_z1=slider_z1, spring_z=(slider_z0 + slider_z1) / 2, track_r=track_r,
        module_r0=max(track_r - enc.module_size[0] / 2, sleeve_out + c), module_angle=math.pi / se.sliders,
        module_z0=module_z1 - enc.module_size[2], module_z1=module_z1, ball_r=ball_r, R1=R1, R2=R2,
        ball_z=(z_gearbox + z_bearing) / 2, race_in=R1 - 0.7 * ball_r, mid_in=R1 + 0.7 * ball_r,
        mid_out=R2 - 0.7 * ball_r, race_out=R2 + 0.7 * ball_r, plate_bolt_r=env.diameter / 2 - 6 * f,
    )


def seat_posts(L: ModuleStations, ground: np.ndarray, slider: np.ndarray) -> list[np.ndarray]:
    """Corners (4, 2) of each grounded seat post: a block behind the ground seat, along the spring, [m]."""
    out = []
    for G, S in zip(ground, slider):
        u = (S - G) / np.linalg.norm(S - G)
        n = np.array([-u[1], u[0]])
        w = L.od / 2 + 0.2e-3
        back = G - L.post_depth * u
        out.append(np.array([G + w * n, G - w * n, back - w * n, back + w * n]))
    return out


def encoder_box(spec, L: ModuleStations) -> np.ndarray:
    """Corners (4, 2) of the encoder module's footprint, radial from module_r0, at module_angle, [m]."""
    mr, mt = spec.encoder.module_size[0], spec.encoder.module_size[1]
    a = L.module_angle
    e, t = np.array([math.cos(a), math.sin(a)]), np.array([-math.sin(a), math.cos(a)])
    r0, r1 = L.module_r0, L.module_r0 + mr
    return np.array([r0 * e - mt / 2 * t, r1 * e - mt / 2 * t, r1 * e + mt / 2 * t, r0 * e + mt / 2 * t])


def slider_box(L: ModuleStations, angle: float) -> np.ndarray:
    """Corners (4, 2) of a slider block at ``angle``: from slider_r_in into the rim, [m]."""
    e, t = np.array([math.cos(angle), math.sin(angle)]), np.array([-math.sin(angle), math.cos(angle)])
    r0, r1, w = L.slider_r_in, L.rim_in + L.rim_t / 4, L.slider_width / 2
    return np.array([r0 * e - w * t, r1 * e - w * t, r1 * e + w * t, r0 * e + w * t])


def polygon_distance(P: np.ndarray, Q: np.ndarray) -> float:
    """Smallest distance between two convex polygons (corners in order), 0 where they overlap, [m]."""
    def inside(p, poly):
        e, q = np.roll(poly, -1, axis=0) - poly, p - poly
        d = e[:, 0] * q[:, 1] - e[:, 1] * q[:, 0]
        return all(x >= 0 for x in d) or all(x <= 0 for x in d)

    if inside(P[0], Q) or inside(Q[0], P):
        return 0.0
    P, Q = np.asarray(P, dtype=float), np.asarray(Q, dtype=float)
    p1, p2 = P[:, None, :], np.roll(P, -1, axis=0)[:, None, :]  # every edge of P against every edge of Q
    q1, q2 = Q[None, :, :], np.roll(Q, -1, axis=0)[None, :, :]
    shape = (len(P), len(Q), 2)
    d = segment_distance(*(np.broadcast_to(a, shape) for a in (p1, p2, q1, q2)))
    return float(d.min())


def segment_polygon_distance(a: np.ndarray, b: np.ndarray, Q: np.ndarray) -> float:
    """Smallest distance of the segment a-b to a convex polygon, [m]."""
    return polygon_distance(np.array([a, b]), Q) if len(Q) else math.inf


def _mm(x: float) -> str:
    return f"{x * 1e3:.4g} mm"


def layout_checks(spec, train: GearTrain, curve, b) -> ModuleStations:
    """Add the ``layout.*`` checks (what the stations cannot resolve) to a Builder; return the stations."""
    L = module_layout(spec, train)
    _axial_checks(spec, L, b)
    _radial_checks(spec, train, L, b)
    _spring_element_checks(spec, L, curve, b)
    return L


def _axial_checks(spec, L: ModuleStations, b) -> None:
    env, mot, f = spec.envelope, spec.motor, spec.gearbox.min_feature
    need = L.wall_z0 + L.end_wall
    b.check("layout.gearbox_length", env.gearbox_length, need, "m",
            "envelope.gearbox_length vs carrier plate + planets + carrier cap + motor-side wall", ">=", "mm",
            detail=f"4 x print_clearance {_mm(L.c)} + 2 x carrier_thickness {_mm(L.carrier_t)} + face_width "
                   f"{_mm(L.face)} + wall {_mm(L.end_wall)}",
            allowance=4 * L.c)  # the separately printed parts' axial play: a build's spread may take it up
    need = L.bottom_wall + spec.encoder.module_size[2] + READ_GAP + CODEWHEEL_THICKNESS + L.end_wall
    b.check("layout.spring_element_length", env.spring_element_length, need, "m",
            "envelope.spring_element_length vs output wall + encoder module + read gap + codewheel + end wall",
            ">=", "mm", detail=f"encoder.module_size axial {_mm(spec.encoder.module_size[2])}")
    room = 2 * min(L.spring_z - (L.z_spring + L.bottom_wall), L.wheel_z0 - L.spring_z) - 2 * L.c
    b.check("layout.spring_height", room, L.od, "m",
            "axial room for the coils between the output wall and the codewheel vs the spring's outer diameter",
            ">=", "mm", detail=f"spring_element.mean_diameter + wire_diameter = {_mm(L.od)}; envelope."
                               f"spring_element_length {_mm(env.spring_element_length)}")
    b.check("layout.bearing_sleeve", L.wheel_z0 - L.c - L.sleeve_z1, 0.0, "m",
            "gap from the spring-element bearing's sleeve to the codewheel hub", ">=", "mm",
            detail=f"bearing.spring_element_bearing_size width {_mm(spec.bearing.spring_element_bearing_size[2])}")
    need = 2 * (L.ball_r + L.c / 2 + f + L.c)
    b.check("layout.bearing_length", env.bearing_length, need, "m",
            "envelope.bearing_length vs ball + race walls + clearances", ">=", "mm",
            detail=f"bearing.ball_diameter {_mm(2 * L.ball_r)}, min_feature {_mm(f)}")
    b.check("layout.motor_shaft_end", L.shaft_end, L.gear_z0, "m",
            "motor shaft's end vs the top of the carrier plate + clearance (the shaft must stop in the sun)", ">=",
            "mm", detail=f"motor.shaft_length {_mm(mot.shaft_length)} from the motor face at z = {_mm(L.z_plate)}")
    engage = L.z_gearbox - max(L.shaft_end, L.gear_z0)
    b.check("layout.motor_shaft_engagement", engage, mot.shaft_diameter, "m",
            "length of motor shaft inside the sun vs one shaft diameter", ">=", "mm",
            detail=f"motor.shaft_length {_mm(mot.shaft_length)}, envelope.gearbox_length {_mm(env.gearbox_length)}")


def _radial_checks(spec, train: GearTrain, L: ModuleStations, b) -> None:
    gb, br, f, c = spec.gearbox, spec.bearing, spec.gearbox.min_feature, L.c
    ring_ra = train.d_a["ring"] / 2
    b.check("layout.sun_bore_wall", L.hub_r - L.shaft_r, 2 * f, "m",
            "sun wall between the motor shaft and the sun's hub (root radius less 0.5 mm)", ">=", "mm",
            detail=f"motor.shaft_diameter {_mm(2 * L.shaft_r)}, sun root diameter {_mm(train.d_f['sun'])}")
    wall = train.d_f["planet"] / 2 - c / 2 - (L.pin_r + c)
    b.check("layout.planet_bore_wall", wall, 2 * f, "m", "planet wall between its pin bore and its tooth roots",
            ">=", "mm", detail=f"gearbox.planet_pin_diameter {_mm(2 * L.pin_r)}, planet root diameter "
                               f"{_mm(train.d_f['planet'])}")
    b.check("layout.carrier_plate", L.plate_r - (train.a_sp + L.pin_r), f, "m",
            "carrier plate beyond the planet pins (inside the ring's tips)", ">=", "mm",
            detail=f"ring tip diameter {_mm(2 * ring_ra)}, centre distance {_mm(train.a_sp)}")
    b.check("layout.output_boss", br.spring_element_bearing_size[0], gb.output_boss_diameter, "m",
            "spring-element bearing bore vs the carrier's output boss it carries", ">=", "mm",
            detail="bearing.spring_element_bearing_size bore vs gearbox.output_boss_diameter")
    b.check("layout.codewheel_hub", L.wheel_hub_r - L.wall_in, f, "m",
            "housing hub for the codewheel, between the boss clearance and the codewheel's hub hole", ">=", "mm",
            detail=f"encoder.codewheel_hub_diameter {_mm(2 * L.wheel_hub_r)}, gearbox.output_boss_diameter "
                   f"{_mm(2 * L.boss_r)} + 2 x {_mm(L.wall_in - L.boss_r)}")
    b.check("layout.codewheel_rim", L.rim_in - c - L.wheel_r, 0.0, "m",
            "gap from the codewheel to the housing's rim", ">=", "mm",
            detail=f"encoder.codewheel_diameter {_mm(2 * L.wheel_r)}, gearbox.housing_outer_diameter "
                   f"{_mm(2 * L.housing_r)} less a {_mm(L.rim_t)} rim")
    b.check("layout.bearing_inner_ring", L.race_in - (L.hub_r + c), 2 * f, "m",
            "carrier cap's race ring under the inner ball row, around the sun hub", ">=", "mm",
            detail=f"bearing.inner_pitch_diameter {_mm(2 * L.R1)}, ball {_mm(2 * L.ball_r)}")
    b.check("layout.bearing_inner_row", ring_ra - c - L.race_in, 0.0, "m",
            "the cap's race ring inside the ring gear's tips", ">=", "mm",
            detail=f"bearing.inner_pitch_diameter {_mm(2 * L.R1)}, ring tip diameter {_mm(2 * ring_ra)}")
    b.check("layout.bearing_middle_ring", L.housing_r - L.mid_out, 0.0, "m",
            "middle ring (gearbox housing) under the outer ball row within the housing's outer radius", ">=", "mm",
            detail=f"bearing.outer_pitch_diameter {_mm(2 * L.R2)}, gearbox.housing_outer_diameter "
                   f"{_mm(2 * L.housing_r)}")
    b.check("layout.bearing_outer_ring", L.ground_r - L.race_out, 2 * f, "m",
            "grounded ring over the outer ball row, inside the envelope", ">=", "mm",
            detail=f"bearing.outer_pitch_diameter {_mm(2 * L.R2)}, envelope.diameter {_mm(2 * L.ground_r)}")
    b.check("layout.ground_shell", L.ground_r - (L.housing_r + c), 2 * f, "m",
            "grounded shell around the gearbox housing", ">=", "mm",
            detail=f"envelope.diameter {_mm(2 * L.ground_r)}, gearbox.housing_outer_diameter {_mm(2 * L.housing_r)}")
    mot = spec.motor
    b.check("layout.motor_bolts", L.ground_r - (mot.bolt_circle / 2 + 1.7e-3), f, "m",
            "mounting plate beyond the motor's M3 clearance holes", ">=", "mm",
            detail=f"motor.bolt_circle {_mm(mot.bolt_circle)}, envelope.diameter {_mm(2 * L.ground_r)}")


def _spring_element_checks(spec, L: ModuleStations, curve, b) -> None:
    se, enc, c = spec.spring_element, spec.encoder, L.c
    lay = curve.layout
    G = lay.ground
    S = curve.slider_point  # (n, m, 2)
    posts = seat_posts(L, G, lay.slider)
    inner = float(curve.centerline.min()) - L.od / 2
    b.check("layout.spring_inner", inner - c, L.sleeve_out, "m",
            "innermost coil over the range vs the spring-element bearing's sleeve + clearance", ">=", "mm",
            detail=f"spring_element.centerline_radius {_mm(se.centerline_radius)}, coil diameter {_mm(L.od)}, "
                   f"bearing.spring_element_bearing_size outer {_mm(2 * L.sleeve_in)} + {_mm(L.sleeve_out - L.sleeve_in)}"
                   " sleeve")
    outer = max(float(np.hypot(*G.T).max()), float(np.hypot(S[..., 0], S[..., 1]).max())) + L.od / 2
    outer = max(outer, max(float(np.hypot(*p.T).max()) for p in posts))
    b.check("layout.spring_outer", L.rim_in - c, outer, "m",
            "housing rim's inner radius less clearance vs the outermost coil or seat post", ">=", "mm",
            detail=f"spring_element.centerline_radius {_mm(se.centerline_radius)}, slider_seat_offset "
                   f"{_mm(se.slider_seat_offset)}, free_length {_mm(se.free_length)}, gearbox.housing_outer_diameter "
                   f"{_mm(2 * L.housing_r)}")
    b.check("layout.slider_reach", L.seat_r - L.od / 2, L.slider_r_in, "m",
            "slider's inner end (outside the bearing sleeve) vs the inner edge of the spring seat it carries",
            ">=", "mm", detail=f"seat radius {_mm(L.seat_r)}, sleeve {_mm(L.sleeve_out)} + clearance")
    mr = enc.module_size[0]
    b.check("layout.encoder_radial", L.rim_in - c, math.hypot(L.module_r0 + mr, enc.module_size[1] / 2), "m",
            "housing rim's inner radius less clearance vs the encoder module's outer corners", ">=", "mm",
            detail=f"encoder.module_size radial {_mm(mr)} from {_mm(L.module_r0)} (codewheel track at "
                   f"{_mm(L.track_r)}, sleeve at {_mm(L.sleeve_out)})")
    b.check("layout.encoder_track", L.track_r, L.module_r0, "m",
            "codewheel track radius vs the encoder module's inner end (the module must reach the track)", ">=", "mm",
            detail=f"encoder.codewheel_diameter {_mm(2 * L.wheel_r)}; the module cannot sit inside the sleeve at "
                   f"{_mm(L.sleeve_out)}")
    box = encoder_box(spec, L)
    steps = np.unique(np.linspace(0, len(curve.theta) - 1, 41).astype(int))
    enc_gaps, post_gaps = [], []
    for i in range(lay.count):
        enc_gaps.append((polygon_distance(posts[i], box), f"seat post of {lay.name(i)}"))
        d = min(segment_polygon_distance(G[i], S[i, k], box) for k in steps) - L.od / 2
        enc_gaps.append((d, lay.name(i)))
    for j, phi in enumerate(lay.slider_angles):
        sliders = [slider_box(L, phi + curve.theta[k]) for k in steps]
        enc_gaps.append((min(polygon_distance(q, box) for q in sliders), f"slider {j + 1}"))
        for i in range(lay.count):
            if lay.slider_of[i] != j:
                post_gaps.append((min(polygon_distance(q, posts[i]) for q in sliders),
                                  f"slider {j + 1} / seat post of {lay.name(i)}"))
    d, what = min(enc_gaps, key=lambda g: g[0])
    b.check("layout.encoder_room", d, c, "m", "encoder module's gap to the springs, seat posts and sliders", ">=",
            "mm", detail=f"closest: {what}; encoder.module_size tangential {_mm(enc.module_size[1])} at "
                         f"{math.degrees(L.module_angle):g} deg between sliders")
    if post_gaps:
        d, what = min(post_gaps, key=lambda g: g[0])
        b.check("layout.slider_posts", d, c, "m", "sliders' gap to the other sliders' seat posts over the range",
                ">=", "mm", detail=what)
