"""The whole module as parts (issue 5): watertight parts, envelope, zero interference, a broken layout caught."""

from __future__ import annotations

import json
import math
import tomllib

import pytest

import sea_design
from sea_design.geometry import assembly as cad
from sea_design.spec import load_spec, reference_spec_path


@pytest.fixture(scope="module")
def reference_cad():
    spec = load_spec(reference_spec_path())
    return spec, cad.build(spec, phases=2)


def test_every_part_is_a_watertight_volume(reference_cad):
    _, c = reference_cad
    expected = {"sun", "planet", "carrier", "carrier_cap", "gearbox_housing", "ground_housing", "mounting_plate",
                "ball", "motor", "codewheel", "encoder_module", "spring_element_bearing",
                "spring_1", "spring_2", "spring_3", "spring_4"}
    assert set(c.parts) == expected
    for name, p in c.parts.items():
        tm = p.to_trimesh()
        assert tm.is_watertight and tm.is_winding_consistent and tm.is_volume, name
    # Bought parts are reference bodies, not printed (He 2026 Sec. II-B/C: springs, USM, encoder).
    assert {n for n, p in c.parts.items() if not p.printed} == {
        "ball", "motor", "codewheel", "encoder_module", "spring_element_bearing",
        "spring_1", "spring_2", "spring_3", "spring_4"}


def test_a_part_with_a_hole_fails_the_watertight_check(reference_cad):
    """cad.watertight must fail on a part that genuinely is not a closed solid, whatever manifold3d's
    release prints for its status: the carrier's mesh with one triangle removed (a hole) is refused as
    a solid (manifold3d 3.x: status Error.NotManifold; 4.x: ManifoldError), and a part left with no
    volume fails the check."""
    import dataclasses

    import manifold3d
    import numpy as np

    from sea_design.geometry.parts import is_solid, solid_from_mesh

    spec, c = reference_cad
    mesh = c.parts["carrier"].solid.to_mesh()
    vertices, faces = np.asarray(mesh.vert_properties)[:, :3], np.asarray(mesh.tri_verts)
    assert solid_from_mesh(vertices, faces) is not None  # the closed mesh is a solid
    assert solid_from_mesh(vertices, faces[1:]) is None  # one triangle less: a hole
    empty = manifold3d.Manifold()  # what a part's construction returns when nothing of it fits
    assert not is_solid(empty)
    broken = dataclasses.replace(c, parts={**c.parts, "carrier": dataclasses.replace(c.parts["carrier"], solid=empty)})
    checks, _ = cad.cad_checks(broken)
    watertight = next(ch for ch in checks if ch.id == "cad.watertight")
    assert not watertight.ok and watertight.value == 1 and "carrier" in watertight.text
    # The reference's own parts pass the same test.
    assert next(ch for ch in cad.cad_checks(c)[0] if ch.id == "cad.watertight").ok


def test_assembly_fits_the_envelope(reference_cad):
    # He 2026 Sec. II-C: Ø80 mm x 66 mm (12 + 18 + 9.5 + 4 + 22.5).
    spec, c = reference_cad
    checks, derived = cad.cad_checks(c)
    assert derived["cad.length"].value == pytest.approx(0.066, abs=1e-6)
    assert derived["cad.diameter"].value == pytest.approx(0.080, abs=1e-6)
    assert all(ch.ok for ch in checks), [ch.text for ch in checks if not ch.ok]


def test_zero_pairwise_interference(reference_cad):
    _, c = reference_cad
    assert len(c.placed) == 66  # 12 parts + 3 more planets + 48 balls + 4 springs - planet/ball templates
    assert {k: v for k, v in c.interference_mm3.items() if v > 1e-9} == {}


def test_moving_parts_keep_the_print_clearance(reference_cad):
    spec, c = reference_cad
    need = spec.gearbox.print_clearance * 1e3 - 4 * spec.gearbox.chordal_tolerance * 1e3
    for pair in cad.MOVING_PAIRS:
        key = "|".join(pair)
        assert c.gaps_mm[key] >= need, key


def test_housing_clears_the_ground_over_the_spring_range(reference_cad):
    # At +/-12 deg (Sec. II-B) the sliders and the housing still miss every grounded body.
    _, c = reference_cad
    for a in cad.WITH_HOUSING:
        for b in cad.GROUNDED:
            assert c.interference_mm3.get(f"{a}|{b}", c.interference_mm3.get(f"{b}|{a}", 0.0)) == 0.0


def test_metal_inventory():
    # Sec. II-D: metal only in the springs and the fasteners. 4 springs of 0.9 mm wire, 8 turns on 6 mm:
    # 4 x pi d^2/4 x pi D n_t = 383.7 mm^3 (hand calculation).
    ev = sea_design.evaluate(reference_spec_path())
    assert ev.value("mri.metal_volume_springs") * 1e9 == pytest.approx(383.7, abs=0.1)
    assert ev.value("mri.metal_volume") > ev.value("mri.metal_volume_springs")
    assert ev.value("mri.motor_distance_min") == pytest.approx(0.20)  # Sec. II-D: 20 to 30 cm


def test_wrong_axial_layout_is_caught(tmp_path):
    # A 14 mm gearbox cannot hold a 3 mm carrier, 10 mm planets and a 3 mm cap with clearances:
    # the cap runs into the bearing's middle ring.
    data = tomllib.loads(reference_spec_path().read_text())
    data["envelope"]["gearbox_length"] = "14 mm"
    ev = sea_design.evaluate(data, cad=True)
    assert not ev.check("layout.gearbox_length").ok  # the calculators already say it (issue 11)
    c = ev.check("cad.interference")
    assert not c.evaluated and "layout.gearbox_length failed" in c.text


def test_sea_mesh_whole_module(reference_mesh):
    r, out = reference_mesh
    assert r.exit_code == 0, r.output
    m = json.loads((out / "manifest.json").read_text())
    assert (out / "assembly.glb").stat().st_size > 0
    assert {c["id"] for c in m["checks"]} >= {"cad.envelope_diameter", "cad.envelope_length", "cad.interference"}
    assert all(c["ok"] for c in m["checks"])
    assert "mri.metal_mass" in m["mri"]
    names = {p["name"]: p for p in m["parts"]}
    assert names["spring_1"]["printed"] is False and names["ground_housing"]["printed"] is True
    assert not list(out.parent.glob(".cad.*"))  # no temporary folder left behind
    assert math.isclose(m["assembly"]["bbox_mm"][1][2] - m["assembly"]["bbox_mm"][0][2], 66.0, abs_tol=1e-3)


def test_interrupted_write_leaves_the_folder_as_it_was(tmp_path, monkeypatch):
    # A failure while writing leaves no half-written file and no stale manifest (issue 5).
    spec = load_spec(reference_spec_path())
    c = cad.build(spec, phases=1)
    out = tmp_path / "cad"
    cad.write(c, out)
    before = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    from sea_design.geometry import meshes

    calls = {"n": 0}
    real = meshes.stl_bytes

    def flaky(*args, **kwargs):  # the STL writer cad.write uses fails on the sixth part
        calls["n"] += 1
        if calls["n"] > 5:
            raise OSError("disk full")
        return real(*args, **kwargs)

    monkeypatch.setattr(meshes, "stl_bytes", flaky)
    with pytest.raises(OSError, match="disk full"):
        cad.write(c, out)
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir()} == before
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".cad.")]
