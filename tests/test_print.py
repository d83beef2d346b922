"""The print set (issue 16): orientation, packing on the bed, process checks, printed dimensions, and PrusaSlicer."""

from __future__ import annotations

import json
import math
import shutil
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest

import sea_design
from sea_design.geometry import assembly, export, printing
from sea_design.geometry.parts import Part
from sea_design.spec import load_spec, reference_spec_path

NS = {"m": export.CORE_NS}
FDM_SMALL_BED = reference_spec_path().read_text(encoding="utf-8") + """
[print]
process = "fdm"
bed_x = "120 mm"
bed_y = "120 mm"
bed_z = "120 mm"
nozzle = "0.4 mm"
layer_height = "0.2 mm"
"""


@pytest.fixture(scope="module")
def reference():
    spec = load_spec(reference_spec_path())
    cad = assembly.build(spec, phases=1)
    return spec, cad, printing.plan(cad, spec.print)


@pytest.fixture(scope="module")
def fdm(tmp_path_factory):
    path = tmp_path_factory.mktemp("fdm") / "fdm.toml"
    path.write_text(FDM_SMALL_BED)
    spec = load_spec(path)
    cad = assembly.build(spec, phases=1)
    return spec, cad, printing.plan(cad, spec.print)


def _mushroom(cap_on_top: bool = True) -> Part:
    """A 3 mm stem, 10 mm tall, under (or over) a 10 mm-radius, 2 mm cap."""
    import manifold3d as m3

    stem = m3.Manifold.cylinder(10.0, 3.0, 3.0, 256)
    cap = m3.Manifold.cylinder(2.0, 10.0, 10.0, 256).translate((0, 0, 10.0 if cap_on_top else -2.0))
    return Part("mushroom", stem + cap, True, "PA12", 1010.0, {"count": 3})


def test_overhang_area_of_a_known_shape():
    # Cap on top, stem down: the cap's underside ring, pi (10^2 - 3^2) = 285.9 mm^2, faces straight down.
    part = _mushroom()
    contact, overhang, height = printing.surface_stats(part.to_trimesh(), np.eye(3))
    assert overhang == pytest.approx(math.pi * (100 - 9), rel=1e-3)  # 256-gon: area within 0.1 %
    assert contact == pytest.approx(math.pi * 9, rel=1e-3) and height == pytest.approx(12.0)


@pytest.mark.parametrize("process", ["fdm", "sla", "mjf"])
def test_best_face_is_the_cap(process):
    # Turned over, the cap lies on the bed: nothing overhangs and it is the largest flat face.
    o = printing.orient(_mushroom(), process)
    assert o.down == pytest.approx([0, 0, 1], abs=1e-9)
    assert o.overhang_mm2 == pytest.approx(0.0, abs=1e-9)
    assert o.contact_mm2 == pytest.approx(math.pi * 100, rel=1e-3) and o.quantity == 3
    v = export.printing_vertices(_mushroom(), o.matrix)
    assert v.min(axis=0) == pytest.approx([0, 0, 0], abs=1e-9)


def test_shelf_packing_of_squares():
    # 30 mm squares with 5 mm gaps on a 100 mm bed: floor((100 - 5) / 35) = 2 per row and 2 rows, so 9 squares
    # need ceil(9 / 4) = 3 plates.
    sq = printing.Orientation("sq", np.eye(4), np.array([0, 0, -1.0]), np.array([30.0, 30.0, 5.0]), 900.0, 0.0, 9)
    plates, unplaced = printing.pack({"sq": sq}, (100.0, 100.0, 50.0), 5.0)
    assert [len(p) for p in plates] == [4, 4, 1] and unplaced == []
    big = printing.Orientation("big", np.eye(4), np.array([0, 0, -1.0]), np.array([95.0, 20.0, 5.0]), 1.0, 0.0, 1)
    assert printing.pack({"big": big}, (100.0, 100.0, 50.0), 5.0) == ([], ["big"])


def _plate_boxes(path: Path):
    """Every build item's box, from the 3MF file itself (object vertices moved by the item transform)."""
    root = ET.fromstring(zipfile.ZipFile(path).read("3D/3dmodel.model"))
    verts = {}
    for obj in root.iterfind("m:resources/m:object", NS):
        verts[obj.get("id")] = (obj.get("name"), np.array([[float(v.get(a)) for a in "xyz"]
                                                           for v in obj.iterfind("m:mesh/m:vertices/m:vertex", NS)]))
    boxes = []
    for item in root.iterfind("m:build/m:item", NS):
        name, v = verts[item.get("objectid")]
        m = np.array([float(x) for x in item.get("transform").split()]).reshape(4, 3)
        w = v @ m[:3] + m[3]
        boxes.append((name, w.min(axis=0), w.max(axis=0)))
    return boxes


@pytest.mark.parametrize("which", ["reference", "fdm"])
def test_every_copy_is_on_a_plate_on_the_bed_apart(which, request, tmp_path):
    spec, cad, ps = request.getfixturevalue(which)
    manifest = export.write(cad, tmp_path / "cad", (), None, print_set=ps)
    counts = {}
    bx, by, bz = ps.bed_mm
    for k, plate in enumerate(manifest["print"]["plates"], start=1):
        boxes = _plate_boxes(tmp_path / "cad" / plate["file"])
        import trimesh  # a second reader sees every copy (it keys build items by part number)

        assert len(trimesh.load(tmp_path / "cad" / plate["file"]).dump()) == len(boxes)
        for name, lo, hi in boxes:
            counts[name] = counts.get(name, 0) + 1
            assert lo[2] == pytest.approx(0.0, abs=1e-4)  # on the bed
            assert lo[0] >= ps.spacing_mm - 1e-4 and lo[1] >= ps.spacing_mm - 1e-4
            assert hi[0] <= bx - ps.spacing_mm + 1e-4 and hi[1] <= by - ps.spacing_mm + 1e-4 and hi[2] <= bz
        for i, (_, lo1, hi1) in enumerate(boxes):
            for _, lo2, hi2 in boxes[i + 1:]:
                gap = max(lo2[0] - hi1[0], lo1[0] - hi2[0], lo2[1] - hi1[1], lo1[1] - hi2[1])
                assert gap >= ps.spacing_mm - 1e-4
    # He 2026 Sec. II-A: four planets; one of every other printed part.
    assert counts == {"sun": 1, "planet": 4, "carrier": 1, "carrier_cap": 1, "gearbox_housing": 1,
                      "ground_housing": 1, "mounting_plate": 1}
    # On a 120 mm bed the two 80 mm housings and the 68 mm gearbox housing cannot share a plate (80 + 68 > 110).
    assert len(manifest["print"]["plates"]) == (1 if which == "reference" else 4)
    assert {n: e["quantity"] for n, e in manifest["print"]["parts"].items()} == counts


def test_printed_gear_dimensions(reference):
    spec, cad, _ = reference
    dims = printing.gear_dimensions(cad)
    # Issue 16: nominal sun tip 24.953 mm, 24.70 on the printed mesh (half the 0.25 mm clearance off each side).
    assert dims["sun"]["nominal"]["tip_diameter_mm"] == pytest.approx(24.953, abs=1e-3)
    assert dims["sun"]["printed"]["tip_diameter_mm"] == pytest.approx(24.953 - 0.25, abs=2e-3)
    assert dims["gearbox_housing"]["printed"]["tip_diameter_mm"] == pytest.approx(51.5 + 0.25, abs=2e-3)
    # The tip land is one figure, the calculators' (sea check's gearbox.tip_thickness_*); issue 11 Sec. 2's
    # independent measurement of the meshes (the arc 5 um inside the tip circle, where the flanks are a little
    # wider) agrees with it to 0.01 mm: tip lands 0.68 (sun), 0.40 (planet), 0.83 (ring).
    ev = sea_design.evaluate(spec)
    z = cad.module.stations.gear_z0 * 1e3 + cad.module.stations.face * 1e3 / 2
    for part, gear, land in (("sun", "sun", 0.68), ("planet", "planet", 0.40), ("gearbox_housing", "ring", 0.83)):
        calculated = dims[part]["printed"]["tip_thickness_mm"]
        assert calculated == pytest.approx(ev.value(f"gearbox.tip_thickness_{gear}") * 1e3, abs=1e-4), part
        measured = printing.outline_dimensions(cad.parts[part].solid, z, part == "gearbox_housing")
        assert measured["tip_thickness_mm"] == pytest.approx(calculated, abs=0.01), part
        assert measured["tip_thickness_mm"] == pytest.approx(land, abs=0.01), part
    teeth = {"sun": spec.gearbox.sun_teeth, "planet": spec.gearbox.planet_teeth,
             "gearbox_housing": spec.gearbox.ring_teeth}
    assert {p: d["printed"]["teeth_measured"] for p, d in dims.items()} == teeth


def test_fdm_checks_name_the_nozzle_and_count_the_supports(fdm):
    spec, cad, ps = fdm
    checks, derived = printing.print_checks(cad, ps)
    by_id = {c.id: c for c in checks}
    # Issue 16: the planet's 0.40 mm tip land is one 0.4 mm nozzle wide, less than one 0.45 mm extrusion line.
    land = by_id["print.tip_land_planet"]
    assert not land.ok and land.bound == pytest.approx(0.45e-3) and "nozzle" in land.text
    assert by_id["print.tip_land_sun"].ok
    assert not [i for i in by_id if i.startswith("print.overhang")]  # supports: counted and warned, not failed
    # Issue 16: carrier and both housings keep 500-4,200 mm^2 that needs support; the gears and the plate none.
    warned = {w["part"]: w for w in printing.support_warnings(ps)}
    assert set(warned) == {"carrier", "gearbox_housing", "ground_housing"}
    for name, w in warned.items():
        assert 500 <= w["support_mm2"] <= 4200 and "needs supports" in w["text"], w
    total = sum(o.support_mm2 * o.quantity for o in ps.orientations.values())
    assert derived["print.support_area"].value == pytest.approx(total * 1e-6)
    assert derived["print.plates"].value == 4 and derived["print.copies"].value == 10


def test_mjf_has_no_overhang_checks_and_cites_its_minimum(reference):
    spec, cad, ps = reference
    checks, _ = printing.print_checks(cad, ps)
    assert not [c for c in checks if c.id.startswith("print.overhang")]  # powder bed: no supports
    assert all("HP Multi Jet Fusion" in c.text for c in checks if c.id.startswith("print.tip_land"))


def _slice_and_check(folder: Path, ps):
    result = printing.slice_all(folder, ps)
    assert set(result) == {f"plate-{k}" for k in range(1, len(ps.plates) + 1)}
    for name, r in result.items():
        assert r["errors"] == [] and r["repairs"] == {}, (name, r)
        assert r["seconds"] > 0 and r["filament_g"] > 0, (name, r)
    return result


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("prusa-slicer") is None, reason="needs Debian's prusa-slicer (apt-get install prusa-slicer)")
def test_prusa_slicer_slices_every_reference_plate(reference, tmp_path):
    _, cad, ps = reference
    export.write_print_set(cad, ps, tmp_path)
    result = _slice_and_check(tmp_path, ps)
    # The plate holds 92.3 cm^3 of parts (the manifest's volumes); perimeters + 15 % infill use less than that.
    volume = sum(cad.parts[n].volume_mm3 * o.quantity for n, o in ps.orientations.items()) * 1e-3
    assert 0.3 * volume < result["plate-1"]["filament_cm3"] < volume


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("prusa-slicer") is None, reason="needs Debian's prusa-slicer (apt-get install prusa-slicer)")
def test_prusa_slicer_slices_every_fdm_plate(fdm, tmp_path):
    _, cad, ps = fdm
    export.write_print_set(cad, ps, tmp_path)
    _slice_and_check(tmp_path, ps)


def test_sea_mesh_writes_the_print_set(reference_mesh):
    r, out = reference_mesh
    m = json.loads((out / "manifest.json").read_text())
    assert (out / "print" / "plate-1.3mf").exists() and (out / "print" / "planet.3mf").exists()
    assert "print/plate-1.3mf: " in r.output and "planet x4" in r.output
    ids = {c["id"] for c in m["checks"]}
    assert {"print.tip_land_sun", "print.tip_land_planet", "print.tip_land_ring", "print.fits_bed"} <= ids
    entry = {p["name"]: p for p in m["parts"]}["sun"]["dimensions"]
    assert set(entry) >= {"nominal", "printed", "note"} and m["print"]["plates"][0]["contents"]["planet"] == 4
    # Exit 1 exactly when a check fails.
    assert r.exit_code == (0 if all(c["ok"] for c in m["checks"]) else 1), r.output


@pytest.mark.skipif(shutil.which("prusa-slicer") is None, reason="needs Debian's prusa-slicer (apt-get install prusa-slicer)")
def test_slicer_check_sees_a_broken_mesh(tmp_path):
    # A 10 mm cube with one triangle missing has 3 open edges: the "no repairs" test would catch it.
    import trimesh

    box = trimesh.creation.box((10.0, 10.0, 10.0))
    plate = tmp_path / "plate-1.3mf"
    plate.write_bytes(export.model_3mf([export.MeshObject("box", box.vertices + 30.0, box.faces[1:], "PA12")],
                                       [(0, None)], "broken"))
    ps = printing.PrintSet("fdm", (100.0, 100.0, 100.0), 5.0, "", {}, [[]])
    result = printing.slice_all(tmp_path, ps)
    assert result["plate-1"]["repairs"] == {"open_edges": "3"}


def test_slicing_without_prusa_slicer_says_why(monkeypatch, tmp_path):
    monkeypatch.setattr(printing.shutil, "which", lambda name: None)
    result = printing.slice_all(tmp_path, printing.PrintSet("mjf", (1.0, 1.0, 1.0), 1.0, "", {}, [[]]))
    assert "apt-get install prusa-slicer" in result["skipped"]
