"""The committed cad/ of the reference module matches what the code generates (figures, not bytes).

Regenerate with (--slice records PrusaSlicer's time and material per plate, which the committed report reads):
    sea mesh specs/he2026_wrist.toml --out cad/he2026-wrist --slice
    sea report specs/he2026_wrist.toml --out reports/he2026-wrist --no-stamp --cad cad/he2026-wrist
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from sea_design.geometry import assembly as cad
from sea_design.spec import load_spec, reference_spec_path

COMMITTED = Path(__file__).resolve().parent.parent / "cad" / "he2026-wrist" / "manifest.json"


def test_committed_cad_matches_generated():
    committed = json.loads(COMMITTED.read_text())
    fresh = cad.build(load_spec(reference_spec_path())).manifest()
    assert [p["name"] for p in fresh["parts"]] == [p["name"] for p in committed["parts"]], "part list drifted"
    for new, old in zip(fresh["parts"], committed["parts"]):
        assert new["volume_mm3"] == pytest.approx(old["volume_mm3"], rel=1e-6), new["name"]
        assert new["mass_g"] == pytest.approx(old["mass_g"], rel=1e-6), new["name"]
        assert np.allclose(new["bbox_mm"], old["bbox_mm"], atol=1e-3), new["name"]
        assert new["watertight"] == old["watertight"] and new["printed"] == old["printed"]
    assert fresh["assembly"]["bodies"] == committed["assembly"]["bodies"]
    assert np.allclose(fresh["assembly"]["bbox_mm"], committed["assembly"]["bbox_mm"], atol=1e-3)
    assert fresh["assembly"]["interference_mm3"] == pytest.approx(committed["assembly"]["interference_mm3"], abs=1e-6)
    for key, value in committed["assembly"]["min_gap_mm"].items():
        assert fresh["assembly"]["min_gap_mm"][key] == pytest.approx(value, abs=1e-3), key
    # Every file the manifest names is committed.
    for p in committed["parts"]:
        assert (COMMITTED.parent / p["file"]).exists() and (COMMITTED.parent / p["stl"]).exists()
