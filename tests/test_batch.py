"""The batched calculators (calc/batch.py) give, design by design, what evaluate gives.

Designs are sampled around the reference (specs/he2026_wrist.toml) across gear trains, modules, shifts,
springs, layouts, end fixings, motors and requirements; each is run through evaluate() as a spec and
through evaluate_batch() in one batch, and compared check by check. Tolerance: evaluate samples the
spring element at 2,001 angles and the trochoid at 2,001 carrier angles, the batch finds the length
extrema exactly and zooms to a finer step, so values agree to REL relative (of the larger of |value|
and |bound|, 1 nm at least for lengths); pass/fail agrees except where a value lies within that tolerance of its bound.
"""

from __future__ import annotations

import tomllib

import numpy as np
import pytest

from sea_design.calc.batch import FIELDS, arrays_from_specs, evaluate_batch
from sea_design.calc.checks import evaluate
from sea_design.spec import SpecError, reference_spec_path, spec_from_dict

REL = 1e-4
#: Smallest scale of the relative tolerance, per unit: lengths agree to 1 nm where both sides are about 0
#: (the trochoid gap of flanks in contact: evaluate's 2,001 samples give 2e-10 m, the zoom 1e-13 m).
FLOOR = {"m": 1e-5}
TRAINS = [(18, 12, 42, 4), (12, 12, 36, 4), (16, 16, 48, 4), (15, 15, 45, 5), (24, 12, 48, 4),
          (13, 14, 41, 3), (30, 15, 60, 5)]


def _ref() -> dict:
    data = tomllib.loads(reference_spec_path().read_text(encoding="utf-8"))
    data.pop("reference")
    return data


def _sample(rng) -> dict:
    d = _ref()
    gb, se, mot, req = d["gearbox"], d["spring_element"], d["motor"], d["requirements"]
    zs, zp, zr, n = TRAINS[rng.integers(len(TRAINS))]
    xp, xs = float(rng.choice([0.0, 0.2, 0.3, 0.45])), float(rng.choice([0.0, 0.1, 0.3]))
    gb.update(sun_teeth=zs, planet_teeth=zp, ring_teeth=zr, planets=n, profile_shift_sun=xs,
              profile_shift_planet=xp, profile_shift_ring=round(xs + 2 * xp + float(rng.choice([0, 0, 0.05])), 3),
              module=f"{rng.choice([0.8, 1.0, 1.25, 1.5])} mm", face_width=f"{rng.uniform(5, 14):.2f} mm",
              backlash=f"{rng.uniform(0.0, 0.2):.3f} mm")
    wire = rng.uniform(0.6, 1.2)
    se.update(wire_diameter=f"{wire:.3f} mm", mean_diameter=f"{rng.uniform(4.5, 7.5):.3f} mm",
              active_coils=float(rng.uniform(4, 10)), rate=f"{rng.uniform(2, 8):.3f} N/mm",
              centerline_radius=f"{rng.uniform(20, 28):.2f} mm", slider_seat_offset=f"{rng.uniform(2, 8):.2f} mm",
              free_length=f"{rng.uniform(12, 20):.2f} mm", range=f"{rng.uniform(6, 16):.2f} deg")
    se["total_coils"] = se["active_coils"] + 2
    if rng.random() < 0.3:
        se.update(end_fixing="seated", preload=f"{rng.uniform(0.5, 4):.2f} mm")
    if rng.random() < 0.5:
        mot.update(rating_frame="motor", rated_torque=f"{rng.uniform(0.3, 1.0):.3f} N*m",
                   rated_speed=f"{rng.uniform(8, 20):.2f} rad/s", velocity_limit_frame="motor",
                   velocity_limit="18 rad/s")
    req.update(payload_mass_max=f"{rng.uniform(1, 4):.2f} kg")
    if rng.random() < 0.3:
        d["envelope"].update(max_length="64 mm", max_diameter="79 mm")
    return d


def _designs(n: int, seed: int):
    rng = np.random.default_rng(seed)
    specs = []
    while len(specs) < n:
        try:
            specs.append(spec_from_dict(_sample(rng)))
        except SpecError:
            continue
    return specs


@pytest.mark.parametrize("seed", [1, 2, 3] + [pytest.param(s, marks=pytest.mark.slow) for s in range(4, 13)])
def test_batch_matches_evaluate_check_by_check(seed):
    specs = _designs(10, seed)
    res = evaluate_batch(arrays_from_specs(specs))
    outcomes = set()
    for i, spec in enumerate(specs):
        ev = evaluate(spec)
        outcomes |= {c.ok for c in ev.checks}
        assert {c.id for c in ev.checks} <= set(res.checks), "a check evaluate makes is missing from the batch"
        for c in ev.checks:
            b = res.checks[c.id]
            scale = max(abs(c.value), abs(c.bound), FLOOR.get(c.unit, 1e-9))
            if np.isfinite(c.value):
                assert abs(b.value[i] - c.value) <= REL * scale, (c.id, i, c.value, b.value[i])
            else:
                assert b.value[i] == c.value
            assert b.bound[i] == pytest.approx(c.bound, rel=1e-12, abs=0.0) or not np.isfinite(c.bound)
            assert b.allowance[i] == pytest.approx(c.allowance, rel=1e-12, abs=0.0), (c.id, i)
            if abs(c.value - c.bound) > REL * scale:
                assert bool(b.ok[i]) == c.ok, (c.id, i, c.value, c.bound)
    assert outcomes == {True, False}, "the sample should hold both passing and failing checks"


def test_batch_derived_extrema_match_evaluate():
    specs = _designs(6, 3)
    res = evaluate_batch(arrays_from_specs(specs))
    for i, spec in enumerate(specs):
        ev = evaluate(spec)
        for key in ("spring.rate_min", "spring.rate_max", "spring.centerline_min", "spring.centerline_max",
                    "spring.stiffness_output", "spring.torque_max_output", "gearbox.mesh_force",
                    "power_density.cylinder", "mri.metal_mass", "spring.deflection_max_output",
                    "encoder.angle_resolution_output", "encoder.torque_resolution_output", "controller.k",
                    "controller.k_v", "controller.b_v", "controller.time_constant"):
            e = ev.derived[key].value
            assert res.derived[key][i] == pytest.approx(e, rel=REL), key


def test_batch_reference_passes_and_fields_cover_the_spec():
    spec = spec_from_dict(_ref())
    res = evaluate_batch(arrays_from_specs([spec]))
    assert bool(res.passed[0])
    assert len(set(FIELDS)) == len(FIELDS)
    # He 2026 Sec. II-A: N_i^o = 3/10; reference-figures.md: k_s about 21.6 N*m/rad.
    assert res.derived["gearbox.ratio_input_output"][0] == pytest.approx(0.3)
    assert res.derived["spring.stiffness_output"][0] == pytest.approx(21.6, rel=0.01)
