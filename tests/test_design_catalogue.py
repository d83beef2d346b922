"""The motor catalogue (spec/catalogues/motors.toml): valid, sourced or marked, and the reference motor as published."""

from __future__ import annotations

from pathlib import Path

import pytest

from sea_design.spec import SpecError, load_spec, reference_spec_path
from sea_design.spec.catalogue import load_catalogue


def test_every_motor_is_sourced_or_marked_reconstructed():
    cat = load_catalogue()
    assert len(cat.motor) >= 5
    for m in cat.motor:
        assert m.sources and (m.reconstructed or "none" not in m.sources.lower()), m.name
        assert m.rated_torque > 0 and m.rated_speed > 0 and m.velocity_limit >= m.rated_speed * 0.99


def test_reference_motor_matches_the_paper_through_the_reference_ratio():
    # He 2026 Sec. II-C: 2.5 N*m at 4.8 rad/s at the output (12.0 W) with N_i^o = 0.3 (Sec. II-A);
    # Sec. III-A: velocity limit 5.2 rad/s at the output.
    m = load_catalogue().get("tekceleo wlg-75-r")
    ref = load_spec(reference_spec_path()).motor
    n_io = 0.3
    assert m.rated_torque / n_io == pytest.approx(ref.rated_torque)
    assert m.rated_speed * n_io == pytest.approx(ref.rated_speed)
    assert m.velocity_limit * n_io == pytest.approx(ref.velocity_limit, rel=1e-6)
    assert m.rated_power == pytest.approx(12.0)
    assert m.thickness == pytest.approx(ref.thickness)


def test_unknown_motor_names_the_choices():
    with pytest.raises(SpecError, match="USR60"):
        load_catalogue().get("Maxon EC 45")


def test_spec_table_round_trips_into_a_spec(reference_dict):
    from sea_design.spec import spec_from_dict

    for m in load_catalogue().motor:
        data = dict(reference_dict)
        data["motor"] = m.spec_table()
        spec = spec_from_dict(data)
        assert spec.motor.rated_torque == pytest.approx(m.rated_torque, rel=1e-5)
        assert spec.motor.velocity_bandwidth == pytest.approx(m.velocity_bandwidth, rel=1e-5)


def test_a_misspelt_catalogue_key_gets_the_catalogue_s_own_suggestion(tmp_path):
    # The catalogue's keys are not a spec's: a typo in a motor entry is matched against the catalogue entry's
    # fields (the Catalogue model), not the spec's [motor] section, which has no 'reconstructed'.
    from sea_design.spec.catalogue import MOTORS_PATH, load_catalogue

    text = Path(MOTORS_PATH).read_text(encoding="utf-8").replace("\nreconstructed =", "\nreconstructd =", 1)
    path = tmp_path / "motors.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(SpecError) as err:
        load_catalogue(path)
    message = str(err.value)
    assert "reconstructd" in message and "did you mean 'reconstructed'" in message, message
