"""The planetary train of a spec: circles, centre distances, contact ratios, stresses, printability.

Calculators layer: strings the gears.py formulas together for the sun / planet / ring of one spec or of a
batch of designs (every field of :class:`GearTrain` a scalar or an array over designs, SI units), for the
checks and for the geometry.

References
----------
1. ISO 21771:2007, Gears - Cylindrical involute gears and gear pairs - Concepts and geometry.
2. VDI 2736 Blatt 2:2014, Thermoplastische Zahnräder - Stirnradgetriebe - Tragfähigkeitsberechnung
   (tangential force at the reference circle, Sec. 4).
3. Litvin, F. L., Fuentes, A., Gear Geometry and Applied Theory, 2nd ed., Cambridge University Press, 2004
   (internal gears: tip interference and the trochoid of the pinion's tip, Ch. 10).
4. Müller, H. W., Die Umlaufgetriebe, 2nd ed., Springer, 1998 (torques and ratios of the simple planetary set).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sea_design.calc import gears, kinematics
from sea_design.calc.registry import calculator


@dataclass(frozen=True)
class GearTrain:
    """Derived data of the planetary train, SI units; every field a scalar (one design) or an array (a batch)."""

    Zs: object
    Zp: object
    Zr: object
    N: object
    m: object
    alpha: object
    xs: object
    xp: object
    xr: object
    ha: object
    hf: object
    rho: object
    thinning: object  # tooth-thickness reduction on the reference circle, each gear, m
    alpha_w_sp: object
    alpha_w_pr: object
    a_sp: object  # working centre distance sun-planet, m
    a_pr: object  # working centre distance planet-ring, m
    tip_reduction: object  # k, module units, on sun and planet tips
    d_a: dict
    d_f: dict
    d_b: dict
    eps_sp: object
    eps_pr: object

    @property
    def a_w(self):
        return self.a_sp


def gear_train(gb) -> GearTrain:
    """From a spec's gearbox section (scalars) or a batch's (arrays over designs).

    >>> from sea_design.spec import load_spec, reference_spec_path
    >>> t = gear_train(load_spec(reference_spec_path()).gearbox)
    >>> round(t.a_sp * 1e3, 3), round(t.eps_sp, 3)   # the reference module
    (19.102, 1.357)
    """
    Zs, Zp, Zr, N, m, a = gb.sun_teeth, gb.planet_teeth, gb.ring_teeth, gb.planets, gb.module, gb.pressure_angle
    xs, xp, xr = gb.profile_shift_sun, gb.profile_shift_planet, gb.profile_shift_ring
    ha, hf = gb.addendum_coefficient, gb.dedendum_coefficient
    aw_sp_ang = gears.working_pressure_angle(Zs, Zp, xs, xp, a)
    aw_pr_ang = gears.working_pressure_angle(Zp, Zr, xp, xr, a, internal=True)
    a_sp = gears.center_distance(m, Zs, Zp, a, aw_sp_ang)
    a_pr = gears.center_distance(m, Zp, Zr, a, aw_pr_ang, internal=True)
    k = tip_shortening(m, Zs, Zp, xs, xp, a_sp)
    d_a = {
        "sun": gears.tip_diameter_external(m, Zs, xs, ha) - 2 * k * m,
        "planet": gears.tip_diameter_external(m, Zp, xp, ha) - 2 * k * m,
        "ring": np.maximum(gears.tip_diameter_internal(m, Zr, xr, ha), gears.base_diameter(m, Zr, a) + 0.1 * m),
    }
    d_f = {
        "sun": gears.root_diameter_external(m, Zs, xs, hf),
        "planet": gears.root_diameter_external(m, Zp, xp, hf),
        "ring": gears.root_diameter_internal(m, Zr, xr, hf),
    }
    d_b = {name: gears.base_diameter(m, z, a) for name, z in (("sun", Zs), ("planet", Zp), ("ring", Zr))}
    eps_sp = gears.contact_ratio_external(d_a["sun"], d_b["sun"], d_a["planet"], d_b["planet"], a_sp, aw_sp_ang, m, a)
    eps_pr = gears.contact_ratio_internal(d_a["planet"], d_b["planet"], d_a["ring"], d_b["ring"], a_pr, aw_pr_ang, m, a)
    thinning = backlash_thinning(gb.backlash, a)
    return GearTrain(Zs, Zp, Zr, N, m, a, xs, xp, xr, ha, hf, gb.tip_radius_coefficient, thinning, aw_sp_ang,
                     aw_pr_ang, a_sp, a_pr, k, d_a, d_f, d_b, eps_sp, eps_pr)


@calculator
def tip_shortening(m, Zs, Zp, xs, xp, a_sp):
    r"""Tip shortening k of sun and planet (module units) that keeps the standard tip clearance [1, Sec. 5.4].

    .. math:: k = \max\left(0,\ x_s + x_p - \frac{a_w - m (z_s + z_p)/2}{m}\right)

    A positively shifted pair moves apart by less than the sum of its shifts, so the tips are shortened by
    the difference. The reference's 18/12 pair with x_p = 0.3 at module 1.25 and a_w = 19.1 mm: 0.3 - 0.28 = 0.02.

    >>> round(tip_shortening(1.25e-3, 18, 12, 0.0, 0.3, 19.1e-3), 4)
    0.02
    """
    return np.maximum(0.0, (xs + xp) - (a_sp - m * (Zs + Zp) / 2) / m)


@calculator
def backlash_thinning(backlash, alpha):
    r"""Tooth-thickness reduction on the reference circle of each gear for a normal backlash j_n, [m].

    .. math:: \Delta s = \frac{j_n}{2 \cos\alpha}

    Each of the two flanks in mesh gives half [1, Sec. 7.3]: 0.1 mm at 20 deg is 0.0532 mm a tooth.

    >>> round(backlash_thinning(0.1e-3, math.radians(20)) * 1e3, 4)
    0.0532
    """
    return backlash / (2 * np.cos(alpha))


def tip_thickness(train: GearTrain, which: str):
    """Arc tooth thickness at the tip circle of the sun or the planet, [m]."""
    return printed_tip_thickness(train, which, 0.0)


def ring_tip_thickness(train: GearTrain):
    """Arc tooth thickness at the ring's tip circle, [m] (the internal tooth widens outward)."""
    return printed_tip_thickness(train, "ring", 0.0)


@calculator
def mesh_force(tau_output, train: GearTrain, load_sharing):
    r"""Tangential force at the reference circle of the sun-planet mesh, heaviest-loaded planet, [N].

    .. math:: F_t = K_\gamma \frac{\tau_o N_i^o}{N\, m z_s / 2}

    The sun carries N_i^o of the output torque (lossless), split over N planets [4]; VDI 2736-2 and
    ISO 6336-3 define F_t at the reference circle (d = m z) [2], which is smaller than the working pitch
    circle of a positively shifted pair, so the force is larger. The ring mesh carries the same force.
    The reference's 3.185 N*m on four planets of an 18-tooth sun, module 1.25, load sharing 1.15:
    3.185 x 0.3 x 1.15 / (4 x 11.25 mm) = 24.42 N.

    >>> from types import SimpleNamespace
    >>> round(mesh_force(3.1847, SimpleNamespace(Zs=18, Zr=42, N=4, m=1.25e-3), 1.15), 2)
    24.42
    """
    tau_sun = tau_output * kinematics.ratio_input_output(train.Zs, train.Zr)
    return load_sharing * tau_sun / (train.N * gears.reference_diameter(train.m, train.Zs) / 2)


@calculator
def output_backlash(train: GearTrain, flank_gap_sp, flank_gap_pr):
    r"""Free play of the carrier with sun and ring held, [rad].

    With transverse play j_1, j_2 at the two meshes (twice the flank gap on each side), the
    planet centre can move (j_1 + j_2)/2, so :math:`\delta_c = (j_1 + j_2)/(2 a_w)`.
    """
    j1 = 2 * flank_gap_sp / np.cos(train.alpha_w_sp)
    j2 = 2 * flank_gap_pr / np.cos(train.alpha_w_pr)
    return (j1 + j2) / (2 * train.a_sp)


#: Carrier angles of the trochoid scan's coarse grid over four ring pitches (then refined around its minimum).
TROCHOID_COARSE = 41


def trochoid_rows(train: GearTrain) -> np.ndarray:
    """The trochoid scan's inputs of each design, (..., 29): ring (reference, base, tip radii, space width on
    the reference circle), planet tip radius, centre distance, teeth, inv(alpha), then the cosine and sine of
    each of the ten tip corners' angles on the planet (k 2 pi / Zp -+ the tip's half-angle, k = -2..2)."""
    m, a, Zp, Zr = train.m, train.alpha, train.Zp, train.Zr
    rb_p, ra_p = train.d_b["planet"] / 2, train.d_a["planet"] / 2
    s_p = gears.tooth_thickness_reference(m, train.xp, a) - train.thinning
    with np.errstate(invalid="ignore"):
        psi_tip = s_p / (m * Zp) + gears.inv(a) - gears.inv(np.arccos(np.minimum(1.0, rb_p / ra_p)))
    e_r = ring_space_width(train)
    corners = [k * 2 * np.pi / Zp + sgn * psi_tip for k in range(-2, 3) for sgn in (-1.0, 1.0)]
    cols = [m * Zr / 2, train.d_b["ring"] / 2, train.d_a["ring"] / 2, e_r, ra_p, train.a_pr, Zp, Zr, gears.inv(a)]
    cols += [f(c) for c in corners for f in (np.cos, np.sin)]
    return np.stack(np.broadcast_arrays(*[np.asarray(c, dtype=float) for c in cols]), axis=-1)


def internal_tip_clearance(train: GearTrain):
    """Smallest gap between the planet's tip corners and the ring's teeth along the whole mesh, [m].

    The planet rolls inside the fixed ring at the working centre distance; its tip corners trace
    trochoids in the ring's frame [3]. A corner beyond the ring's tip circle must stay inside a tooth
    space, whose half-angle at radius r is eta(r) = e/(2 r_ref) + inv(alpha) - inv(alpha_r). A
    negative gap is tip (trochoid) interference; the involute flanks in contact give the backlash
    as the smallest gap. Returns (gap, ring-frame angle of the planet centre where it occurs), each a
    scalar or an array over designs: a coarse scan of the carrier angle over four ring pitches refined
    around its minimum (calc/scans.py).
    """
    from sea_design.calc import scans

    out = scans.run("trochoid", trochoid_rows(train), TROCHOID_COARSE, width=2)
    gap, psi = out[..., 0], out[..., 1]
    return (float(gap), float(psi)) if np.ndim(gap) == 0 else (gap, psi)


@calculator
def ring_space_width(train: GearTrain):
    r"""Width of the ring's tooth space on its reference circle, [m]: the pitch less its (thinned) tooth.

    .. math:: e = \pi m - (s_{ring} - \Delta s)

    An internal gear's space is an external tooth of the same base circle [1, Sec. 5.6]: a standard ring,
    module 1, no thinning, has half the pitch, 1.5708 mm.

    >>> from types import SimpleNamespace
    >>> round(ring_space_width(SimpleNamespace(m=1e-3, xr=0.0, alpha=math.radians(20), thinning=0.0)) * 1e3, 4)
    1.5708
    """
    return train.m * np.pi - (gears.tooth_thickness_reference(train.m, train.xr, train.alpha, internal=True)
                              - train.thinning)


def printed_tip_diameters(train: GearTrain, delta) -> dict:
    """Tip diameters of the printed outlines, each offset by ``delta`` into its material, [m].

    The outline is shrunk by ``delta`` (half the print clearance): the external tips come in by delta,
    the ring's tips (inside its bore) go out by delta.
    """
    return {"sun": train.d_a["sun"] - 2 * delta, "planet": train.d_a["planet"] - 2 * delta,
            "ring": train.d_a["ring"] + 2 * delta}


@calculator
def printed_tip_thickness(train: GearTrain, which: str, delta):
    r"""Arc tooth thickness at the printed tip circle, [m], the flanks offset by ``delta`` into the tooth.

    A normal offset of an involute is the involute of the same base circle moved along it, so the arc
    thickness at radius r loses :math:`2\delta / \cos\alpha_y` (:math:`\cos\alpha_y = r_b / r`); it is
    taken at the printed tip radius (nominal less delta for sun and planet, plus delta for the ring).
    ``delta = 0`` gives the nominal tip land. The ring's tooth is the pitch less its space, and its space
    an external tooth of the same base circle [1, Sec. 5.6]. NaN where the tip lies inside the base circle.
    """
    d_a = printed_tip_diameters(train, delta)[which]
    m, a = train.m, train.alpha
    with np.errstate(invalid="ignore"):
        cos_y = np.minimum(1.0, train.d_b[which] / d_a)
        if which == "ring":
            e_y = gears.tooth_thickness_at(d_a, ring_space_width(train), gears.reference_diameter(m, train.Zr),
                                           train.d_b["ring"], a)
            return np.pi * d_a / train.Zr - e_y - 2 * delta / cos_y
        z = train.Zs if which == "sun" else train.Zp
        x = train.xs if which == "sun" else train.xp
        s = gears.tooth_thickness_reference(m, x, a) - train.thinning
        return gears.tooth_thickness_at(d_a, s, gears.reference_diameter(m, z), train.d_b[which], a) - 2 * delta / cos_y


def printed_contact_ratios(train: GearTrain, delta):
    """Transverse contact ratios (sun-planet, planet-ring) with the printed tip circles, [-].

    A printed tip on or inside its base circle leaves the tooth no involute flank: the pair has no conjugate
    contact, and its contact ratio is 0 (not the NaN of the square root; see :func:`tip_inside_base`); so is
    a pair whose tips do not overlap along the line of action (a negative path of contact).
    """
    d_a = printed_tip_diameters(train, delta)
    m, a = train.m, train.alpha
    inside = tip_inside_base(train, delta)
    eps_sp = gears.contact_ratio_external(d_a["sun"], train.d_b["sun"], d_a["planet"], train.d_b["planet"],
                                          train.a_sp, train.alpha_w_sp, m, a)
    eps_pr = gears.contact_ratio_internal(d_a["planet"], train.d_b["planet"], d_a["ring"], train.d_b["ring"],
                                          train.a_pr, train.alpha_w_pr, m, a)
    # Tips that do not overlap along the line of action give a negative path of contact: no contact either.
    return (np.where(inside["sun"] | inside["planet"], 0.0, np.maximum(eps_sp, 0.0)),
            np.where(inside["planet"] | inside["ring"], 0.0, np.maximum(eps_pr, 0.0)))


def tip_inside_base(train: GearTrain, delta) -> dict:
    """For each gear, whether its printed tip circle lies on or inside its base circle (no involute flank).

    The ring is internal: its teeth point inwards, so its involute lies outside the base circle and its tip
    circle must be larger than the base circle too.
    """
    d_a = printed_tip_diameters(train, delta)
    return {w: np.asarray(d_a[w] <= train.d_b[w]) for w in ("sun", "planet", "ring")}


def form_diameter(train: GearTrain, which: str):
    """Where the generated involute of the sun or planet starts (its form circle), [m]; see gears.form_diameter."""
    z = train.Zs if which == "sun" else train.Zp
    x = train.xs if which == "sun" else train.xp
    return gears.form_diameter_generated(train.m, z, x, train.alpha, train.hf, train.rho)


def involute_interference(train: GearTrain, delta) -> dict:
    """Each printed tip's reach along its line of action against where the other gear's involute starts, [m].

    Returns {"sun": (reach, bound), "planet": (reach, bound), "ring": (reach, bound)}: a sun or planet tip
    must end contact before the other gear's generated form circle (reach <= bound), the ring's tip after the
    planet's form circle (reach >= bound) [1, Sec. 5.4].
    """
    d_pr = printed_tip_diameters(train, delta)
    roll_f = {w: np.nan_to_num(gears.line_of_action_reach(form_diameter(train, w), train.d_b[w]))
              for w in ("sun", "planet")}
    path = train.a_sp * np.sin(train.alpha_w_sp)
    # A tip inside its base circle has no involute: it reaches no distance along the line of action (0, not NaN).
    reach = {w: np.nan_to_num(gears.line_of_action_reach(d_pr[w], train.d_b[w])) for w in ("sun", "planet", "ring")}
    out = {tip: (reach[tip], path - roll_f[other]) for tip, other in (("sun", "planet"), ("planet", "sun"))}
    out["ring"] = (reach["ring"], train.a_pr * np.sin(train.alpha_w_pr) + roll_f["planet"])
    return out


__all__ = ["GearTrain", "backlash_thinning", "form_diameter", "gear_train", "internal_tip_clearance",
           "involute_interference", "mesh_force", "output_backlash", "printed_contact_ratios",
           "printed_tip_diameters", "printed_tip_thickness", "ring_tip_thickness", "tip_inside_base", "tip_shortening",
           "tip_thickness", "trochoid_rows"]
