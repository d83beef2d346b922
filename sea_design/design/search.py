"""The design space of `sea design` and its exhaustive vectorised search.

Design layer. Enumerates planetary trains (teeth, planets, ISO 54 modules, profile shifts), spring
elements (wire sizes, coil diameter, coils, free length, seat layout) and catalogue motors; runs the
batched calculators (calc/batch.py) on each factor once and combines them by broadcasting: a design
is (train, face width, spring element, motor), its axial stack follows the geometry's own rules.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sea_design.calc import batch, gears
from sea_design.calc.checks import MIN_CONTACT_RATIO
from sea_design.calc.layout import CODEWHEEL_THICKNESS, READ_GAP, WALL_UNIT


@dataclass
class Spread:
    """The build spread the search keeps clear of: each toleranced input's standard deviation and the z kept.

    ``sigma(path, nominal)`` is the input's standard deviation, [SI] (0 for an input without a tolerance);
    every rule below adds ``z`` times the spread of what it compares, so a check sits z standard
    deviations inside its bound, not on it. ``Spread()`` (z = 0) is the bare search.
    """

    z: float = 0.0
    widths: dict = field(default_factory=dict)  # path -> callable(nominal) -> sigma [SI]
    exclude: tuple = ()  # checks the yield leaves out (the tolerance file's [study] exclude)

    def sigma(self, path: str, nominal=0.0):
        fn = self.widths.get(path)
        return np.zeros_like(np.asarray(nominal, dtype=float)) if fn is None else fn(np.asarray(nominal, dtype=float))

    def allowance(self, *terms) -> float:
        """z x the root sum of squares of (path, nominal) spreads (independent inputs), [SI]."""
        if self.z == 0:
            return 0.0
        return self.z * np.sqrt(sum(np.asarray(self.sigma(p, v)) ** 2 for p, v in terms))

    @property
    def paths(self) -> list[str]:
        return sorted(self.widths)


NO_SPREAD = Spread()

#: ISO 54 series I modules, [m] (the preferred series; module 0.7 / 0.9 / 1.125 ... of series II are left out).
ISO54_MODULES = (0.5e-3, 0.6e-3, 0.8e-3, 1.0e-3, 1.25e-3, 1.5e-3, 2.0e-3)
#: Stock spring-wire diameters drawn to EN 10270-3 (1.4401), [m].
WIRE_DIAMETERS = (0.5e-3, 0.56e-3, 0.6e-3, 0.63e-3, 0.7e-3, 0.75e-3, 0.8e-3, 0.85e-3, 0.9e-3, 0.95e-3, 1.0e-3,
                  1.1e-3, 1.2e-3, 1.25e-3, 1.4e-3, 1.5e-3, 1.6e-3)
#: Planet counts tried.
PLANETS = (3, 4, 5)
#: Added profile shift steps above the no-undercut limit (sun and planet).
SHIFT_STEPS = (0.0, 0.1, 0.2)


def ceil_to(x, step):
    return np.ceil(np.asarray(x) / step - 1e-9) * step


#: Added to a need before it is rounded up, so float noise between this rule and calc/layout.py's check of
#: the same station cannot leave the length a hair short, [m].
_ROUND_GUARD = 1e-12


def _wall(base):
    """calc/layout.py's wall unit f = max(min_feature, WALL_UNIT), [m]."""
    return max(base["gearbox.min_feature"], WALL_UNIT)


def gearbox_length_rule(face_width, base, spread: Spread = NO_SPREAD):
    """Axial room the gearbox needs (calc/layout.py, layout.gearbox_length): clearance, carrier, clearance,
    teeth, clearance, cap, clearance, then the motor-side wall 2 f; plus the spread allowance of the printed
    face width and gearbox length; rounded up to 0.5 mm, [m]."""
    c, t = base["gearbox.print_clearance"], base["gearbox.carrier_thickness"]
    need = 4 * c + 2 * t + np.asarray(face_width) + 2 * _wall(base)
    need = need + spread.allowance(("gearbox.face_width", face_width), ("envelope.gearbox_length", need))
    return ceil_to(need + _ROUND_GUARD, 0.5e-3)


def shaft_rule(motor, base, spread: Spread = NO_SPREAD):
    """Gearbox length that ends the motor shaft at or above the carrier plate's clearance (calc/layout.py,
    layout.motor_shaft_end: z_plate - shaft_length >= 2 c + t), with the spread of the three printed
    lengths that place the plate; 0.5 mm steps, [m]."""
    c, t = base["gearbox.print_clearance"], base["gearbox.carrier_thickness"]
    need = motor.shaft_length + 2 * c + t - base["envelope.bearing_length"] - base["envelope.mounting_plate_thickness"]
    need = need + spread.allowance(*((k, base[k]) for k in ("envelope.bearing_length", "envelope.mounting_plate_thickness")),
                                   ("envelope.gearbox_length", need))
    return ceil_to(need + _ROUND_GUARD, 0.5e-3)


def spring_element_length_rule(outer_diameter, encoder_axial, base, spread: Spread = NO_SPREAD, wire=None):
    """Axial room of the spring element (calc/layout.py): layout.spring_element_length (3 f output wall, encoder
    module, read gap, codewheel, 2 f end wall), layout.spring_height (coils of outer diameter OD centred between
    the output wall and the codewheel) and layout.bearing_sleeve, each with the spread of the printed length (and
    of the coil diameter, wire ``wire`` [m]); 0.5 mm steps, [m]."""
    f, c = _wall(base), base["gearbox.print_clearance"]
    stack = 3 * f + encoder_axial + READ_GAP + CODEWHEEL_THICKNESS + 2 * f
    # room = (B - A) + 2 min(2f, READ_GAP) - 2c with B - A = L - 7f - CODEWHEEL - READ_GAP (layout._axial_checks)
    springs = np.asarray(outer_diameter) + 2 * c + 7 * f + CODEWHEEL_THICKNESS + READ_GAP - 2 * min(2 * f, READ_GAP)
    sleeve = base.get("bearing.spring_element_bearing_width", 0.0) + c + 2 * f + CODEWHEEL_THICKNESS
    if spread.z:
        od = np.asarray(outer_diameter)
        d = od * 0 if wire is None else np.asarray(wire)
        length = ("envelope.spring_element_length", np.maximum(springs, stack))
        springs = springs + spread.allowance(length, ("spring_element.mean_diameter", od - d),
                                             ("spring_element.wire_diameter", d))
        stack, sleeve = stack + spread.allowance(length), sleeve + spread.allowance(length)
    return ceil_to(np.maximum(np.maximum(springs, stack), sleeve) + _ROUND_GUARD, 0.5e-3)


@dataclass
class Trains:
    """Feasible planetary trains: variables and the figures the combination needs (arrays, one per train)."""

    var: dict[str, np.ndarray]
    N_io: np.ndarray
    N_oh: np.ndarray
    stress_per_torque: np.ndarray  # largest root stress x face width / output torque, [Pa*m/(N*m)]
    tried: int = 0
    margin: np.ndarray = field(default=None)


def enumerate_trains(base: dict, fixed: dict, zs_range=(12, 40), zp_range=(12, 30),
                     spread: Spread = NO_SPREAD) -> Trains:
    """Every (Zs, Zp, N, m, xs, xp) with coaxial, assembly and neighbour conditions, checked by the batch.

    ``base`` holds the batch FIELDS of the template (one value each); ``fixed`` the user's fixed gearbox
    fields (SI), which pin a variable to one value.
    """
    rows = []
    for m in _choices(fixed, "gearbox.module", ISO54_MODULES):
        for zs in _choices(fixed, "gearbox.sun_teeth", range(zs_range[0], zs_range[1] + 1)):
            for zp in _choices(fixed, "gearbox.planet_teeth", range(zp_range[0], zp_range[1] + 1)):
                zr = zs + 2 * zp
                for n in _choices(fixed, "gearbox.planets", PLANETS):
                    if (zs + zr) % n:
                        continue
                    rows.append((zs, zp, zr, n, m))
    rows = np.array(rows, dtype=float).reshape(-1, 5)
    a, ha = base["gearbox.pressure_angle"], base["gearbox.addendum_coefficient"]
    out = []
    for ds in SHIFT_STEPS:
        for dp in SHIFT_STEPS:
            xs = np.maximum(0.0, np.ceil((ha - rows[:, 0] / 2 * math.sin(a) ** 2) * 20 - 1e-9) / 20) + ds
            xp = np.maximum(0.0, np.ceil((ha - rows[:, 1] / 2 * math.sin(a) ** 2) * 20 - 1e-9) / 20) + dp
            out.append(np.column_stack([rows, xs, xp, xs + 2 * xp]))
    cand = np.vstack(out)
    # The ring's root circle must leave the wall inside the housing (a cheap screen before the batch).
    d_f_ring = cand[:, 4] * (cand[:, 2] + 2 * (base["gearbox.dedendum_coefficient"] + cand[:, 7]))
    cand = cand[d_f_ring <= base["gearbox.housing_outer_diameter"] - 8 * base["gearbox.min_feature"]]
    for key, col in (("gearbox.profile_shift_sun", 5), ("gearbox.profile_shift_planet", 6),
                     ("gearbox.profile_shift_ring", 7)):
        if key in fixed:
            cand = cand[np.isclose(cand[:, col], fixed[key])]
    return _check_trains(base, cand, spread)


def _choices(fixed, key, default):
    return [fixed[key]] if key in fixed else list(default)


def _check_trains(base, cand, spread: Spread = NO_SPREAD) -> Trains:
    n = len(cand)
    D = {k: np.full(n, v) for k, v in base.items() if k.startswith("gearbox.") or k == "envelope.diameter"}
    names = ("sun_teeth", "planet_teeth", "ring_teeth", "planets", "module", "profile_shift_sun",
             "profile_shift_planet", "profile_shift_ring")
    for i, name in enumerate(names):
        D[f"gearbox.{name}"] = cand[:, i]
    D["gearbox.face_width"] = 1.0 * np.ones(n)  # unit face width: stress per (N*m / m), face check skipped
    b = batch._B(n)
    t = batch.train_batch(D)
    batch.gear_geometry_checks(D, b, t, trochoid=False)
    for name, s_tip in (("sun", batch._tip_thickness(t, "sun")), ("planet", batch._tip_thickness(t, "planet")),
                        ("ring", batch._ring_tip_thickness(t))):
        b.check(f"gearbox.tip_thickness_{name}", s_tip, D["gearbox.min_feature"])
    hod = D["gearbox.housing_outer_diameter"]  # printed: its radius strays by half the diameter's spread
    b.check("gearbox.ring_wall", (hod - t["d_f"]["ring"]) / 2,
            4 * D["gearbox.min_feature"] + spread.allowance(("gearbox.housing_outer_diameter", hod)) / 2)
    ok = np.ones(n, bool)
    for c in b.checks.values():
        ok &= c.ok
    gap = np.full(n, -np.inf)  # the trochoid scan (the costly check) only for trains that pass the rest
    sub = {k: (v[ok] if not isinstance(v, dict) and k != "reach" else v) for k, v in t.items()}
    sub["d_a"], sub["d_b"] = ({kk: vv[ok] for kk, vv in t[key].items()} for key in ("d_a", "d_b"))
    gap[ok] = batch.trochoid_clearance(sub)
    b.check("gearbox.trochoid_interference", gap, 0.0)
    ok &= b.checks["gearbox.trochoid_interference"].ok
    stress, printed = np.full(n, np.nan), np.zeros((n, 5))
    radial = {k: np.full(n, np.nan) for k in ("d_f_sun", "d_f_planet", "d_a_ring", "a_sp")}
    for i in np.nonzero(ok)[0]:  # the printed tooth (as evaluate checks it), once per surviving train
        stress[i], printed[i], p = _printed_stress(D, i)
        for k in radial:
            radial[k][i] = p[k]
    _radial_train_checks(base, D, b, radial, ok)
    for key in TRAIN_RADIAL:
        ok &= b.checks[key].ok
    for j, (key, bound) in enumerate((("gearbox.contact_ratio_sun_planet", MIN_CONTACT_RATIO),
                                      ("gearbox.contact_ratio_planet_ring", MIN_CONTACT_RATIO),
                                      ("gearbox.tip_thickness_sun", D["gearbox.min_feature"]),
                                      ("gearbox.tip_thickness_planet", D["gearbox.min_feature"]),
                                      ("gearbox.tip_thickness_ring", D["gearbox.min_feature"]))):
        b.check(key, np.where(ok, printed[:, j], -np.inf), bound)
        ok &= b.checks[key].ok
    margin = np.min(np.vstack([c.margin for c in b.checks.values()]), axis=0)
    keep = ok & np.isfinite(stress)
    var = {f"gearbox.{name}": cand[keep, i] for i, name in enumerate(names)}
    Zs, Zr = var["gearbox.sun_teeth"], var["gearbox.ring_teeth"]
    return Trains(var, Zs / (Zs + Zr), Zr / (Zs + Zr), stress[keep], tried=n, margin=margin[keep])


def _printed_stress(D, i):
    """Largest root stress per output torque at unit face width on the printed tooth (VDI 2736 sun and planet,
    Lewis planet from 10 teeth; F_t at the reference circle), [Pa*m/(N*m)], and the printed contact ratios and
    tip lands of train i (batch.printed_train)."""
    p = batch.printed_train(D, i)
    lewis = gears.lewis_form_factor(int(round(D["gearbox.planet_teeth"][i])))
    sig = [p["vdi_sun"], p["vdi_planet"]] + ([] if math.isnan(lewis) else [1.0 / (D["gearbox.module"][i] * lewis)])
    # A tooth the ISO 6336-3 construction cannot rate is left out (evaluate would not evaluate its stress).
    stress = math.nan if any(math.isnan(x) for x in sig) else p["F_per_torque"] * max(sig)
    return stress, (p["eps_sp"], p["eps_pr"], p["tip_sun"], p["tip_planet"], p["tip_ring"]), p


#: calc/layout.py's radial checks that read only the gear train and the template's bought parts (not the motor):
#: a train that fails one fails in every design.
TRAIN_RADIAL = ("layout.planet_bore_wall", "layout.carrier_plate", "layout.bearing_inner_ring",
                "layout.bearing_inner_row")


def _radial_train_checks(base, D, b, radial, ok) -> None:
    """batch.layout_radial_batch's TRAIN_RADIAL checks on the trains that pass the rest, into the builder."""
    n = len(ok)
    full = {**{k: np.full(n, v) for k, v in base.items()}, **D}
    sub = batch._B(n)
    batch.layout_radial_batch(full, sub, {k: np.where(ok, v, 0.0) for k, v in radial.items()})
    for key in TRAIN_RADIAL:
        c = sub.checks[key]
        b.check(key, np.where(ok, c.value, -np.inf), c.bound, c.kind)


#: Mean-diameter grid, [m], and the spring index range accepted (EN 13906-1: about 4 to 20).
MEAN_DIAMETERS = tuple(np.round(np.arange(3.0, 8.01, 0.25), 3) * 1e-3)
INDEX_RANGE = (4.0, 16.0)
ACTIVE_COILS = tuple(np.arange(3.0, 14.01, 0.5))
CENTERLINE_RADII = tuple(np.arange(19.0, 29.01, 1.0) * 1e-3)
#: Slider-seat offset as a fraction of the free length (the reference: 5.04 / 14.8 = 0.34).
OFFSET_FRACTIONS = (0.3, 0.34, 0.4)
#: Extra free length over the shortest the solid margin allows, [m].
FREE_LENGTH_EXTRA = (0.5e-3, 1.5e-3, 3.0e-3)
#: Largest spring-element candidates checked exactly (kept by the coarse screen, best torque first).
MAX_SPRINGS = 6000


@dataclass
class Springs:
    var: dict[str, np.ndarray]
    k_h: np.ndarray
    tau_h: np.ndarray
    metal_mass: np.ndarray
    margin: np.ndarray
    tried: int = 0
    screened: int = 0
    #: Fewest standard deviations of the build spread between any spring check and its bound (inf: no spread).
    z: np.ndarray = field(default=None)
    #: Relative standard deviation of the spring-limited torque tau_h over the build spread.
    sigma_tau: np.ndarray = field(default=None)
    #: The spring check with the fewest standard deviations to spare, per spring.
    z_check: np.ndarray = field(default=None)
    #: Springs the spread filter left out (their z below the search's).
    thin: int = 0


def tensile_strength(d):
    """Minimum tensile strength of 1.4401 spring wire at diameter d, [Pa]: 1600 MPa to 1.0 mm (the reference's
    figure near 0.9 mm), 1450 MPa above. Reconstructed and conservative-leaning; replace with EN 10270-3's table."""
    return np.where(d <= 1.0e-3 + 1e-12, 1600e6, 1450e6)


def enumerate_springs(base: dict, fixed: dict, tau_needed_h: float, od_max: float,
                      k_h_bounds=(0.0, math.inf), spread: Spread = NO_SPREAD) -> Springs:
    """Spring elements from stock wire: a coarse analytic screen, then the exact batched checks.

    ``tau_needed_h`` is the housing torque the element must reach at full range (the requirement times the
    largest N_o^h among the trains); ``k_h_bounds`` the housing-frame rate window (from the stiffness bounds).
    """
    G, rng = base["spring_element.shear_modulus"], base["spring_element.range"]
    grid = np.array(np.meshgrid(
        _choices(fixed, "spring_element.wire_diameter", WIRE_DIAMETERS),
        _choices(fixed, "spring_element.mean_diameter", MEAN_DIAMETERS),
        _choices(fixed, "spring_element.active_coils", ACTIVE_COILS),
        _choices(fixed, "spring_element.centerline_radius", CENTERLINE_RADII),
        FREE_LENGTH_EXTRA, OFFSET_FRACTIONS, indexing="ij")).reshape(6, -1)
    d, Dm, n, r, extra, frac = grid
    tried = d.size
    C = Dm / d
    k = G * d**4 / (8 * Dm**3 * n)
    stroke = r * rng * 1.1
    solid = (n + 2) * d + (0.0015 * (Dm * 1e3) ** 2 / (d * 1e3) + 0.1 * d * 1e3) * n * 1e-3
    L0 = ceil_to(solid + stroke + extra, 0.1e-3)
    if "spring_element.free_length" in fixed:
        L0 = np.full_like(L0, fixed["spring_element.free_length"])
    k_est = 4 * k * r**2
    F_est = k * stroke
    tau_est = (C + 0.5) / (C - 0.75) * 8 * Dm * F_est / (np.pi * d**3)
    ok = ((C >= INDEX_RANGE[0]) & (C <= INDEX_RANGE[1]) & (Dm + d <= od_max) & (L0 / Dm < 5.0)
          & (k_est * rng >= tau_needed_h) & (tau_est <= 0.5 * tensile_strength(d) * 1.05)
          & (k_est >= 0.9 * k_h_bounds[0]) & (k_est <= 1.1 * k_h_bounds[1]))
    ok &= fits_housing(base, d, Dm, r, L0, frac * L0)
    idx = np.nonzero(ok)[0]
    # Keep the best-screened: stress headroom first (ties in the product favour robust springs).
    head = 0.5 * tensile_strength(d[idx]) / tau_est[idx]
    idx = idx[np.argsort(-head, kind="stable")][:MAX_SPRINGS]
    s = frac[idx] * L0[idx]
    if "spring_element.slider_seat_offset" in fixed:
        s = np.full_like(s, fixed["spring_element.slider_seat_offset"])
    var = {"spring_element.wire_diameter": d[idx], "spring_element.mean_diameter": Dm[idx],
           "spring_element.active_coils": n[idx], "spring_element.total_coils": n[idx] + 2,
           "spring_element.free_length": L0[idx], "spring_element.centerline_radius": r[idx],
           "spring_element.slider_seat_offset": np.round(s, 6), "spring_element.rate": np.round(k[idx], 1),
           "spring_element.tensile_strength": tensile_strength(d[idx])}
    return _check_springs(base, var, tried, len(np.nonzero(ok)[0]), spread)


#: Depth of the ground housing's spring-seat posts behind each ground pivot (geometry/parts.py), [m].
POST_DEPTH = 3.0e-3
#: Room kept around the springs and posts, on top of the print clearance, [m].
ROOM = 0.5e-3


def fits_housing(base, d, Dm, r, L, s):
    """Springs and their seat posts inside the annulus the geometry gives them, and clear of the encoder module.

    Geometry rules (geometry/parts.py): the springs sit between the extra bearing's sleeve (its outer
    diameter / 2 + 2 mm) and the gearbox housing's rim (housing radius - 2 mm); each ground pivot carries a
    post POST_DEPTH deep and OD + 0.4 mm wide; the encoder module sits at 90 deg from the first slider,
    its tangential width about that line. Two sliders (the template's) are assumed.
    """
    c = base["gearbox.print_clearance"]
    od = Dm + d
    w = base["spring_element.slider_width"]
    R_s = np.hypot(r, s)
    psi = -np.arcsin(np.minimum(w / 2 / R_s, 1.0)) - np.arctan2(s, r)
    e = np.stack([np.cos(psi), np.sin(psi)])
    t = np.stack([-np.sin(psi), np.cos(psi)])
    G = r * e + (s - L) * t
    u = t  # from the ground pivot towards the slider pivot
    nrm = np.stack([-u[1], u[0]])
    half = (od + 0.4e-3) / 2
    corners = [G - POST_DEPTH * u + sgn * half * nrm for sgn in (-1, 1)] + [G + sgn * half * nrm for sgn in (-1, 1)]
    r_out = np.max([np.hypot(*p) for p in corners], axis=0)
    rim = base["gearbox.housing_outer_diameter"] / 2 - 4 * _wall(base)  # calc/layout.py rim_in
    sleeve = base["bearing.spring_element_bearing_od"] / 2 + 2.0e-3
    ok = (r_out <= rim - c - ROOM) & (r - od / 2 >= sleeve + c + ROOM)
    # The encoder module (tangential width module_size[1]) on the line at -90 deg from this (clockwise) spring.
    half_mod = base["encoder.module_tangential"] / 2 + c + ROOM
    dist = [p[0] * 0 + (-p[1]) for p in corners]  # distance below the slider's line towards -90 deg: -y
    reach_y = np.max(dist, axis=0)
    x_at = np.min([np.abs(p[0]) for p in corners], axis=0)  # the corner nearest the -90 deg line
    return ok & ((x_at >= half_mod) | (reach_y < sleeve))


def _check_springs(base, var, tried, screened, spread: Spread = NO_SPREAD) -> Springs:
    n = len(var["spring_element.wire_diameter"])
    D = {k: np.full(n, v) for k, v in base.items() if k.startswith("spring_element.")}
    D.update(var)
    D["spring_element.preload"] = np.zeros(n)
    b = batch._B(n)
    k_h, tau_h = batch.spring_element_batch(D, b, extrema=False)
    ok = np.ones(n, bool)
    for c in b.checks.values():
        ok &= c.ok
    margin = np.min(np.vstack([c.margin for c in b.checks.values()]), axis=0)
    d, Dm, nt = D["spring_element.wire_diameter"], D["spring_element.mean_diameter"], D["spring_element.total_coils"]
    mass = 2 * D["spring_element.sliders"] * np.pi * d**2 / 4 * np.pi * Dm * nt * D["spring_element.density"]
    keep = ok & _spring_inner_ok(base, {k: v for k, v in D.items()}, ok)
    idx = np.nonzero(keep)[0]
    D["gearbox.safety_factor"] = np.full(n, base["gearbox.safety_factor"])
    inner = base["gearbox.print_clearance"] + base["bearing.spring_element_bearing_od"] / 2 + 4 * _wall(base)
    z, sig_tau, worst = spring_spread({k: v[idx] for k, v in D.items()}, spread, inner)
    thin = 0
    if spread.z and np.any(z >= spread.z):  # keep the springs the spread leaves inside every bound
        thin = int(np.sum(z < spread.z))
        idx, z, sig_tau, worst = idx[z >= spread.z], z[z >= spread.z], sig_tau[z >= spread.z], worst[z >= spread.z]
    return Springs({k: v[idx] for k, v in var.items()}, k_h[idx], tau_h[idx], mass[idx], margin[idx],
                   tried, screened, z, sig_tau, worst, thin)


def spring_spread(D: dict, spread: Spread, inner: float | None = None):
    """Each spring element's distance from its checks' bounds in standard deviations of the build spread.

    Central differences of the batched spring checks (spring_element_batch, spring_tension_batch) at +/- one
    standard deviation of each toleranced spring input, combined as independent: for each check,
    sigma_gap^2 = sum_i ((gap(x_i + s_i) - gap(x_i - s_i)) / 2)^2 and z = gap / sigma_gap. Returns
    (z of the nearest check, the relative standard deviation of the housing torque tau_h, that check's id),
    one per spring; z = inf and sigma 0 without a spread. ``inner``: layout.spring_inner's bound (clearance +
    bearing sleeve, [m]) to take that check too (the innermost coil over the range).
    """
    n = len(D["spring_element.wire_diameter"])
    paths = [p for p in spread.paths if p in D and p.startswith("spring_element.")]
    if not spread.z or not paths or n == 0:
        return np.full(n, np.inf), np.zeros(n), np.full(n, "", dtype=object)
    rows = 1 + 2 * len(paths)
    big = {k: np.tile(v, rows) for k, v in D.items()}
    for i, p in enumerate(paths):
        s = spread.sigma(p, D[p])
        big[p][(1 + 2 * i) * n:(2 + 2 * i) * n] += s
        big[p][(2 + 2 * i) * n:(3 + 2 * i) * n] -= s
    b = batch._B(n * rows)
    _, tau_h = batch.spring_element_batch(big, b, extrema=inner is not None)
    batch.spring_tension_batch(big, b)
    if inner is not None:
        od = big["spring_element.mean_diameter"] + big["spring_element.wire_diameter"]
        b.check("layout.spring_inner", b.derived["spring.centerline_min"] - od / 2, inner)
    z, worst = np.full(n, np.inf), np.full(n, "", dtype=object)
    for key, c in b.checks.items():
        if key in spread.exclude:
            continue
        gap = (c.value - c.bound if c.kind == ">=" else c.bound - c.value).reshape(rows, n)
        applies = ~(c.ok[:n] & (gap[0] < 0))  # a check passed for a design it does not apply to
        with np.errstate(invalid="ignore", divide="ignore"):
            diff = np.nan_to_num((gap[1::2] - gap[2::2]) / 2, nan=0.0, posinf=0.0, neginf=0.0)
            zk = np.where(np.isfinite(gap[0]), gap[0] / np.sqrt(np.sum(diff**2, axis=0)), np.inf)
        zk = np.where(applies, np.nan_to_num(zk, nan=np.inf), np.inf)
        worst = np.where(zk < z, key, worst)
        z = np.minimum(z, zk)
    t = tau_h.reshape(rows, n)
    sig = np.sqrt(np.sum(((t[1::2] - t[2::2]) / 2) ** 2, axis=0)) / np.abs(t[0])
    return z, sig, worst


def _spring_inner_ok(base, D, ok):
    """calc/layout.py's layout.spring_inner for the springs that pass the rest: the innermost coil over the range
    (batch.spring_element_batch's centerline extrema), less clearance, outside the bearing sleeve (its outer
    diameter / 2 + 4 f)."""
    out = np.zeros(len(ok), bool)
    idx = np.nonzero(ok)[0]
    if idx.size == 0:
        return out
    sub = {k: v[idx] for k, v in D.items()}
    b = batch._B(idx.size)
    batch.spring_element_batch(sub, b, extrema=True)
    c_min = b.derived["spring.centerline_min"]
    od = sub["spring_element.mean_diameter"] + sub["spring_element.wire_diameter"]
    sleeve_out = base["bearing.spring_element_bearing_od"] / 2 + 4 * _wall(base)
    out[idx] = c_min - od / 2 - base["gearbox.print_clearance"] >= sleeve_out
    return out


#: Fill fraction of the printed parts in the module's cylinder (for the mass estimate; reconstructed from the
#: reference's CAD: about 0.30 of the Ø80 x 66 mm cylinder is printed PA12).
PRINTED_FILL = 0.30
#: Density of a motor body whose mass the catalogue does not give (geometry/parts.py's motor body), [kg/m^3].
MOTOR_DENSITY = 3000.0
#: Wall the ground housing needs outside the gearbox housing (plate bolt taps at r - 3 mm, M2.5), [m].
GROUND_WALL = 4.75e-3

#: Coupled checks the combination evaluates (the same ids as evaluate's), for the shortfall report.
COUPLED = ("requirements.torque_motor", "requirements.speed_motor", "requirements.speed_limit",
           "requirements.torque_spring", "envelope.max_length", "envelope.max_diameter", "design.stiffness_min",
           "design.stiffness_max", "gearbox.ratio_min", "gearbox.ratio_max")


@dataclass
class Combination:
    """Designs (motor, train, spring) as flat index arrays with their figures."""

    motor: np.ndarray
    train: np.ndarray
    spring: np.ndarray
    figures: dict[str, np.ndarray]
    margins: dict[str, np.ndarray]

    @property
    def feasible(self) -> np.ndarray:
        ok = np.ones(len(self.motor), bool)
        for m in self.margins.values():
            ok &= m >= 0
        return ok


def combine_motor(i_motor: int, motor, tr: Trains, sp: Springs, base: dict, goal: dict, t_idx=None,
                  spread: Spread = NO_SPREAD) -> Combination:
    """Every (train in t_idx, spring) with motor i_motor: coupled checks as margins (>= 0 passes), objectives.

    With a spread, the spring-limited torque counts z of its standard deviations low against the requirement
    and high against the root stress (the face width), and the lengths keep z of theirs (the rules above).
    """
    t_idx = np.arange(len(tr.N_io)) if t_idx is None else t_idx
    ti, si = (a.reshape(-1) for a in np.meshgrid(t_idx, np.arange(len(sp.k_h)), indexing="ij"))
    N_io, N_oh = tr.N_io[ti], tr.N_oh[ti]
    mframe = motor.rating_frame == "motor"
    tau_m = motor.rated_torque / N_io if mframe else np.full(ti.size, motor.rated_torque)
    w_m = motor.rated_speed * N_io if mframe else np.full(ti.size, motor.rated_speed)
    w_lim = motor.velocity_limit * N_io if motor.velocity_limit_frame == "motor" else np.full(ti.size,
                                                                                              motor.velocity_limit)
    tau_req, w_req = goal["torque"], goal["speed"]
    tau_out = sp.tau_h[si] / N_oh
    z_tau = spread.z * (sp.sigma_tau[si] if sp.sigma_tau is not None else 0.0)  # relative torque allowance
    k_s = sp.k_h[si] / N_oh**2
    allow = base["gearbox.root_stress_limit"] / base["gearbox.safety_factor"]
    m = tr.var["gearbox.module"][ti]
    need = tr.stress_per_torque[ti] * tau_out / allow  # face width at the stress limit, [m]
    if spread.z:  # stress ~ torque / b: both stray; sigma_b taken at the bare need (b only grows from it)
        need = need * (1 + np.sqrt(z_tau**2 + (spread.allowance(("gearbox.face_width", need)) / need) ** 2))
    b = np.maximum(ceil_to(need, 1e-3), ceil_to(6 * m + spread.allowance(("gearbox.face_width", 6 * m)), 1e-3))
    if goal.get("face_width") is not None:  # fixed by the user: the stress check decides
        b = np.where(need <= goal["face_width"], goal["face_width"], np.nan)
    gl = np.maximum(gearbox_length_rule(b, base, spread), shaft_rule(motor, base, spread))
    od = sp.var["spring_element.mean_diameter"][si] + sp.var["spring_element.wire_diameter"][si]
    sel = spring_element_length_rule(od, goal["encoder_axial"], base, spread, sp.var["spring_element.wire_diameter"][si])
    length = sel + gl + base["envelope.bearing_length"] + motor.thickness + base["envelope.mounting_plate_thickness"]
    spread_length = spread.allowance(("envelope.spring_element_length", sel), ("envelope.gearbox_length", gl),
                                     *((k, base[k]) for k in ("envelope.bearing_length",
                                                              "envelope.mounting_plate_thickness")))
    D = max(motor.diameter, base["gearbox.housing_outer_diameter"] + 2 * (base["gearbox.print_clearance"]
                                                                           + GROUND_WALL))
    D = float(np.ceil(D * 1e3 - 1e-9) * 1e-3) if goal.get("diameter") is None else goal["diameter"]
    V = math.pi * D**2 / 4 * length
    P = motor.rated_torque * motor.rated_speed
    motor_mass = motor.mass if motor.mass is not None else \
        MOTOR_DENSITY * math.pi * motor.diameter**2 / 4 * motor.thickness  # unknown: the geometry's motor body
    mass = (motor_mass + PRINTED_FILL * V * base["gearbox.density"] + sp.metal_mass[si]
            + base["mri.fastener_mass"])
    rel = lambda v, bound: (v - bound) / abs(bound)  # noqa: E731 (>= bound passes)
    margins = {"gearbox.root_stress": np.where(np.isnan(b), -1.0, 0.0),
               "requirements.torque_motor": rel(tau_m, tau_req), "requirements.speed_motor": rel(w_m, w_req),
               "requirements.speed_limit": rel(w_lim, w_req),
               "requirements.torque_spring": rel(tau_out * (1 - z_tau), tau_req),
               "envelope.max_length": rel(goal["length_max"], length + spread_length),
               "envelope.max_diameter": np.full(ti.size, rel(goal["diameter_max"], D))}
    if goal.get("stiffness_min") is not None:
        margins["design.stiffness_min"] = rel(k_s, goal["stiffness_min"])
    if goal.get("stiffness_max") is not None:
        margins["design.stiffness_max"] = rel(goal["stiffness_max"], k_s)
    if goal.get("ratio_min") is not None:
        margins["gearbox.ratio_min"] = rel(N_io, goal["ratio_min"])
    if goal.get("ratio_max") is not None:
        margins["gearbox.ratio_max"] = rel(goal["ratio_max"], N_io)
    figures = {"power_density": P / V, "mass": mass, "stiffness": k_s, "length": length, "diameter": np.full(
        ti.size, D), "face_width": b, "gearbox_length": gl, "spring_element_length": sel, "ratio": N_io,
        "torque_output_spring": tau_out, "torque_output_motor": tau_m, "speed_output": w_m, "power": np.full(
            ti.size, P)}
    return Combination(np.full(ti.size, i_motor), ti, si, figures, margins)


def pareto_front(objectives: np.ndarray) -> np.ndarray:
    """Indices of the non-dominated rows of an (n, k) array, every column to be maximised."""
    n = len(objectives)
    keep = np.ones(n, bool)
    for i in range(n):
        if not keep[i]:
            continue
        dominated = np.all(objectives >= objectives[i], axis=1) & np.any(objectives > objectives[i], axis=1)
        if dominated.any():
            keep[i] = False
    return np.nonzero(keep)[0]
