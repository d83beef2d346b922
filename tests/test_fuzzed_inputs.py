"""Inputs that once crashed or stalled `sea check` (found by fuzzing the reference spec, each the reference with
only the named fields changed): each is now a failed check with numbers, exit 1, no traceback."""

from __future__ import annotations

import math

import pytest
from typer.testing import CliRunner

from sea_design.cli import app
from tests.conftest import REFERENCE


def _check(path) -> tuple[int, dict, str]:
    """`sea check`'s exit code and text, and the checks as the API gives them (``--json`` adds the levers, a
    search of its own, which the test does not need)."""
    from sea_design import evaluate

    r = CliRunner().invoke(app, ["check", str(path)])
    assert "Traceback" not in r.output and (r.exception is None or isinstance(r.exception, SystemExit)), r.output
    checks = {c.id: {"ok": c.ok, "value": c.value, "bound": c.bound, "evaluated": c.evaluated}
              for c in evaluate(path).checks}
    for k, c in checks.items():
        if c["evaluated"] and not c["ok"]:
            assert f"FAIL {k}:" in r.output, k
    return r.exit_code, checks, r.output


def _failed(checks: dict) -> set[str]:
    return {k for k, c in checks.items() if c["evaluated"] and not c["ok"]}


def test_a_four_tooth_sun_at_module_0_1_fails_its_checks(write_spec):
    # Was: ValueError (math domain error) in the contact ratio, exit 3.
    path = write_spec(("sun_teeth = 18", "sun_teeth = 4"), ("ring_teeth = 42", "ring_teeth = 28"),
                      ('module = "1.25 mm"', 'module = "0.1 mm"'))
    code, checks, text = _check(path)
    assert code == 1
    # The ratio N_i^o = Z_s / (Z_s + Z_r) = 4 / 32 (sun in, carrier out, ring held).
    assert checks["gearbox.ratio_min"]["value"] == pytest.approx(4 / 32, rel=1e-12)
    # A 0.1 mm module leaves no printable tooth: every tip land is below the 0.3 mm minimum feature, in numbers.
    for gear in ("sun", "planet", "ring"):
        c = checks[f"gearbox.tip_thickness_{gear}"]
        assert not c["ok"] and math.isfinite(c["value"]) and c["value"] < c["bound"], gear
    assert {"gearbox.ratio_min", "gearbox.rack_tip", "gearbox.undercut_sun"} <= _failed(checks)
    # Was: NaN contact ratios. The sun's tip circle m (z + 2) = 0.6 mm less the 0.25 mm print clearance is
    # 0.35 mm at most, inside its base circle m z cos 20 deg = 0.3759 mm: no involute flank, so no conjugate
    # contact (ISO 21771's path of contact needs both tips outside their base circles): a contact ratio of 0.
    assert 0.1 * (4 + 2) - 0.25 < 0.1 * 4 * math.cos(math.radians(20))
    for pair in ("sun_planet", "planet_ring"):
        c = checks[f"gearbox.contact_ratio_{pair}"]
        assert c["value"] == 0.0 and not c["ok"], pair
    for tip in ("sun", "planet", "ring"):
        assert math.isfinite(checks[f"gearbox.involute_interference_{tip}_tip"]["value"]), tip
    assert " nan " not in text.lower() and "+nan" not in text.lower()


@pytest.mark.parametrize("free_length", ["1 mm", "5 mm"])
def test_a_spring_shorter_than_its_installed_length_fails_the_solid_margin(write_spec, free_length):
    # Was: a numba SystemError in the batch's spring kernel, exit 3.
    path = write_spec(('free_length = "14.8 mm"', f'free_length = "{free_length}"'))
    code, checks, _ = _check(path)
    _, reference, _ = _check(REFERENCE)
    assert code == 1
    c = checks["spring.solid_margin"]
    # The solid length plus the minimum coil gaps (EN 13906-1) does not depend on the free length.
    assert c["bound"] == pytest.approx(reference["spring.solid_margin"]["bound"], rel=1e-12)
    assert not c["ok"] and c["value"] < float(free_length.split()[0]) * 1e-3 < c["bound"]


def test_sixty_four_springs_on_32_sliders_fail_the_clearance(write_spec):
    # Was: 30 s in a Python loop over sliders x springs x angles. 64 springs on the 25 mm centreline circle
    # have 2 pi 25 / 64 = 2.45 mm each, less than one spring's outer diameter: they overlap.
    path = write_spec(("springs = 4 ", "springs = 64 "), ("sliders = 2 ", "sliders = 32 "))
    code, checks, _ = _check(path)
    assert code == 1
    c = checks["spring.clearance"]
    assert not c["ok"] and c["value"] < 0
