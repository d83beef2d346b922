"""The print set: each printed part laid on its best face, its copies packed on as few plates as fit the bed, and
the process checks (minimum feature, FDM overhangs), the printed gear dimensions, and PrusaSlicer's estimates.

Geometry layer, after the assembly: takes a CadSet and the spec's ``[print]`` section; the files are written by
:mod:`sea_design.geometry.export`.
"""

from __future__ import annotations

import math
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sea_design.geometry.meshes import align_vectors, footprint_rotation, hull_facets

#: Smallest feature each process makes, mm, with its source. FDM uses one extrusion line instead (below).
PROCESS_MIN_FEATURE_MM = {
    # HP gives 0.3 mm for short walls in the XY plane and 0.5 mm in Z; parts lie on their largest flat face, so
    # a gear prints flat and its tip land lies in XY (the reading specs/he2026_wrist.toml's min_feature cites).
    "mjf": (0.3, "HP Multi Jet Fusion design guidelines: short walls in the XY plane 0.3 mm (0.5 mm in Z)"),
    "sla": (0.4, "SLA design guides (Addema, addema.se/guides-sla): supported walls at least 0.4 mm"),
}
#: FDM: the gap between parts that move against each other, mm, with its source (a design must keep it for the
#: parts to run; the spec's gearbox.print_clearance and gearbox.min_clearance of an FDM design).
FDM_CLEARANCE_MM = (0.4, "3D Orchard's fit guide for 0.4 mm nozzles: 0.40 mm between parts 'able to move', "
                         "0.35 mm 'adjustable, but does not move' (learn.3dorchard.com, part tolerance)")
#: PrusaSlicer's automatic perimeter extrusion width is 1.125 x the nozzle (Slic3r Flow::auto_extrusion_width):
#: a land narrower than one such line is not laid as its own line.
FDM_LINE_FACTOR = 1.125
#: FDM: a face whose normal points down more than this from the horizontal needs support (the 45 deg rule).
OVERHANG_DEG = 45.0
#: A part rests on a face of at least this fraction of its largest flat face's area (not on an edge or a rim).
STABLE_FRACTION = 0.1
#: Downward faces closer than this to the lowest point lie on the bed [mm].
BED_TOL_MM = 1e-3
#: FDM: the longest span laid as a bridge without support [mm]. FDM design tables give 10 mm for an unsupported
#: horizontal bridge before it sags (my3dpm's FDM/FFF design table, blog.my3dpm.com/post/fdm-fff-design-table), and
#: PrusaSlicer's default ``dont_support_bridges = 1`` lays bridges without support (its bridge detection).
BRIDGE_MM = 10.0
#: FDM: the anchored edges of a bridge lie within this fraction of its span from either side of it.
ANCHOR_FRACTION = 0.25
#: How FDM support is counted, in words (the print set's rule, the manifest, the report).
SUPPORT_RULE = (f"support counted under faces steeper than {OVERHANG_DEG:g} deg off the horizontal, except those "
                f"within one layer of the bed, regions within half an extrusion line of the layer below, and bridges "
                f"(held on two sides, at most {BRIDGE_MM:g} mm across: FDM design tables' unsupported bridge span; "
                "PrusaSlicer's default dont_support_bridges lays them without support)")


@dataclass
class Orientation:
    """How one part lies on the bed: ``matrix`` (4x4, mm) turns it onto its face with its box's corner at 0."""

    part: str
    matrix: np.ndarray
    down: np.ndarray  # the part-frame outward normal that faces the bed
    size: np.ndarray  # box after orienting, mm
    contact_mm2: float  # area of the part's faces on the bed
    overhang_mm2: float  # downward area steeper than OVERHANG_DEG, off the bed
    quantity: int
    #: FDM: the part of overhang_mm2 that needs support (not a bridge, not in the first layer), and what is not
    #: counted: {"first_layer": mm^2, "bridged": mm^2, "widest_bridge_mm": mm}. Zero and empty for MJF and SLA.
    support_mm2: float = 0.0
    support_free: dict = field(default_factory=dict)


@dataclass
class Placement:
    part: str
    copy: int
    matrix: np.ndarray  # of the oriented part (Orientation.matrix applied): a quarter turn if turned, the move
    turned: bool


@dataclass
class PrintSet:
    process: str
    bed_mm: tuple[float, float, float]
    spacing_mm: float
    rule: str
    orientations: dict[str, Orientation]
    plates: list[list[Placement]] = field(default_factory=list)
    unplaced: list[str] = field(default_factory=list)
    section: object = None  # the spec's [print] section it was planned for

    @property
    def support_area_mm2(self) -> float:
        """FDM: the area printed on supports, every copy counted [mm^2] (0 for MJF and SLA)."""
        return sum(o.support_mm2 * o.quantity for o in self.orientations.values())


def _print_section(section):
    if section is None:
        from sea_design.spec.model import Print

        section = Print()
    return section


def surface_stats(mesh, R: np.ndarray) -> tuple[float, float, float]:
    """(bed contact area, overhang area beyond OVERHANG_DEG off the bed, height) of a mesh turned by R [mm^2, mm]."""
    z = np.asarray(mesh.vertices, float) @ R[2]
    nz = np.asarray(mesh.face_normals, float) @ R[2]
    area = np.asarray(mesh.area_faces, float)
    z0 = z.min()
    on_bed = (z[mesh.faces] <= z0 + BED_TOL_MM).all(axis=1) & (nz < -0.999)
    steep = nz < -math.sin(math.radians(OVERHANG_DEG))  # a downward face within 45 deg of horizontal
    return float(area[on_bed].sum()), float(area[steep & ~on_bed].sum()), float(z.max() - z0)


def support_area(mesh, R: np.ndarray, layer_mm: float, line_mm: float) -> tuple[float, dict]:
    """FDM: the area of a mesh turned by R that needs support [mm^2], and the downward area that does not.

    Of the faces that face down steeper than OVERHANG_DEG, off the bed (as :func:`surface_stats` counts them):

    - those within one layer (``layer_mm``) of the bed are laid in the first layer, on the bed;
    - each connected region of the others is measured across: the smallest width of its outline seen from
      above, or, where smaller, twice its area seen from above over its outline's length (the width of a ring
      or of a strip bent round). A region no wider than half an extrusion line (``line_mm``) is held by the
      line laid over its edge (half of it rests on the layer below);
    - a region at most BRIDGE_MM across is a bridge where it is held on two sides. An edge of its outline is
      held where the face beyond it runs down from the edge (a wall or a slope below it). A region with one
      outline (a slot's ceiling, a horizontal bore's top) is held on two sides where held edges lie within
      ANCHOR_FRACTION of its width from both sides across it; one with several outlines (a ring-shaped roof)
      where at least two of them are held over half their length. A ledge held along one side only, a ring
      held inside or outside only, is not a bridge;
    - the rest needs support.

    Returns (support area, {"first_layer": mm^2, "bridged": mm^2, "widest_bridge_mm": mm}) [mm^2].
    """
    from sea_design.geometry.meshes import _components, _shared_edges

    v = np.asarray(mesh.vertices, float) @ np.asarray(R, float).T
    faces = np.asarray(mesh.faces)
    nz = np.asarray(mesh.face_normals, float) @ R[2]
    area = np.asarray(mesh.area_faces, float)
    fz = v[faces, 2]
    z0 = v[:, 2].min()
    on_bed = (fz <= z0 + BED_TOL_MM).all(axis=1) & (nz < -0.999)
    steep = (nz < -math.sin(math.radians(OVERHANG_DEG))) & ~on_bed
    first = steep & (fz.max(axis=1) <= z0 + layer_mm + BED_TOL_MM)
    rest = steep & ~first
    a, b = _shared_edges(faces)
    fa, fb = a // 3, b // 3
    label = _components(len(faces), np.stack([fa, fb], axis=1)[rest[fa] & rest[fb]])
    outline = _outlines(v, faces, a, fa, fb, rest, label)
    support, bridged, widest = 0.0, 0.0, 0.0
    for region in np.unique(label[rest]):
        members = rest & (label == region)
        on = outline["label"] == region
        seen = float((area[members] * -nz[members]).sum())
        perimeter = float(outline["length"][on].sum())
        hull_width, u, lo, hi = _min_width(v[faces[members]].reshape((-1, 3))[:, :2])
        width = min(hull_width, 2 * seen / perimeter) if perimeter > 0 else hull_width
        held = outline["held"][on]
        loops = outline["loop"][on]
        held_loops = sum(float(outline["length"][on][held & (loops == k)].sum())
                         >= 0.5 * float(outline["length"][on][loops == k].sum()) for k in np.unique(loops))
        s = outline["xy"][on][held] @ u
        across = (len(np.unique(loops)) == 1 and len(s) > 0 and s.min() <= lo + ANCHOR_FRACTION * hull_width
                  and s.max() >= hi - ANCHOR_FRACTION * hull_width)
        if width <= line_mm / 2 or (width <= BRIDGE_MM and (across or held_loops >= 2)):
            bridged += float(area[members].sum())
            widest = max(widest, width)
        else:
            support += float(area[members].sum())
    return support, {"first_layer": round(float(area[first].sum()), 2), "bridged": round(bridged, 2),
                     "widest_bridge_mm": round(widest, 3)}


def _outlines(v, faces, a, fa, fb, inside_set, label) -> dict:
    """The outline edges of the regions of ``inside_set`` (faces labelled by ``label``): for each edge between
    a face of a region and a face outside it, the region, its middle seen from above, its length seen from
    above, its closed outline (loop id) and whether the face beyond it runs down from it (held)."""
    from sea_design.geometry.meshes import _components

    ends = faces[:, [0, 1, 1, 2, 2, 0]].reshape((-1, 2))[a]
    mid = (v[ends[:, 0]] + v[ends[:, 1]]) / 2
    length = np.hypot(*(v[ends[:, 1]] - v[ends[:, 0]])[:, :2].T)
    centroid_z = v[faces].mean(axis=1)[:, 2]
    parts = {"label": [], "xy": [], "length": [], "held": [], "ends": []}
    for inside, outside in ((fa, fb), (fb, fa)):
        edge = inside_set[inside] & ~inside_set[outside]
        parts["label"].append(label[inside[edge]])
        parts["xy"].append(mid[edge, :2])
        parts["length"].append(length[edge])
        parts["held"].append(centroid_z[outside[edge]] < mid[edge, 2] - BED_TOL_MM)
        parts["ends"].append(ends[edge])
    out = {k: np.concatenate(x) for k, x in parts.items()}
    out["loop"] = _components(len(v), out.pop("ends"))[np.concatenate(parts["ends"])[:, 0]] if len(out["label"]) \
        else np.zeros(0, np.int64)
    return out


def _min_width(points: np.ndarray) -> tuple[float, np.ndarray, float, float]:
    """(smallest width, the unit direction across it, lowest and highest projection on it) of planar points'
    convex hull (rotating calipers over the hull's edges); width 0 for points on a line."""
    from sea_design.geometry.parts import _m3

    polys = _m3().CrossSection.hull_points(np.asarray(points, np.float64)).to_polygons()
    hull = np.asarray(max(polys, key=len), np.float64) if polys else np.zeros((0, 2))
    if len(hull) < 3:
        return 0.0, np.array([1.0, 0.0]), 0.0, 0.0
    edges = np.roll(hull, -1, axis=0) - hull
    length = np.hypot(edges[:, 0], edges[:, 1])
    keep = length > 1e-10
    normals = np.column_stack([-edges[keep, 1], edges[keep, 0]]) / length[keep, None]
    proj = normals @ hull.T
    widths = proj.max(axis=1) - proj.min(axis=1)
    k = int(np.argmin(widths))
    return float(widths[k]), normals[k], float(proj[k].min()), float(proj[k].max())


def _candidates(part, limit: int = 12) -> list[np.ndarray]:
    """Outward normals of the largest flat faces of the convex hull (a part can only rest on those), and the axes."""
    normals = list(hull_facets(part.solid)[0][:limit])
    normals += [np.array(a, float) for a in ((0, 0, -1), (0, 0, 1), (1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0))]
    out = []
    for n in normals:
        if not any(np.dot(n, m) > 1 - 1e-6 for m in out):
            out.append(n / np.linalg.norm(n))
    return out


def orient(part, process: str, layer_mm: float = 0.2, line_mm: float = 0.45) -> Orientation:
    """Lay a part on its best face for the process.

    MJF (powder bed, no supports): the largest flat face on the bed, then the lowest height.
    SLA: the least downward area steeper than 45 degrees off the bed, then the largest face on the bed.
    FDM: the least area that needs support (:func:`support_area`, with the layer height ``layer_mm`` and the
    extrusion line ``line_mm``), then the least downward area steeper than 45 degrees, then the largest face on
    the bed. Candidates are the convex hull's flat faces and the six axis directions, of which only those
    whose face on the bed has STABLE_FRACTION of the largest one's area count; of equal candidates, the
    first (the hull's larger faces, then the face down in the part's own frame). The part is then turned
    about the vertical to its smallest footprint rectangle and moved to the bed's corner.
    """
    mesh = part.mesh()
    options = []
    for n in _candidates(part):
        R = align_vectors(n, [0.0, 0.0, -1.0])
        contact, overhang, height = surface_stats(mesh, R)
        options.append([n, R, contact, overhang, height, 0.0, {}])
    largest = max(o[2] for o in options)
    stable = [o for o in options if o[2] >= STABLE_FRACTION * largest]  # never on an edge or a corner
    if process == "fdm":
        for o in stable:
            o[5], o[6] = support_area(mesh, o[1], layer_mm, line_mm)
    key = {"mjf": lambda o: (-round(o[2], 1), round(o[4], 3)),
           "sla": lambda o: (round(o[3], 1), -round(o[2], 1), round(o[4], 3)),
           "fdm": lambda o: (round(o[5], 1), round(o[3], 1), -round(o[2], 1), round(o[4], 3))}[process]
    n, R, contact, overhang, _, support, free = min(stable, key=key)
    v = np.asarray(mesh.vertices, float) @ R.T
    Rz = np.eye(3)
    Rz[:2, :2] = footprint_rotation(v[:, :2])
    M = np.eye(4)
    M[:3, :3] = Rz @ R
    v = np.asarray(mesh.vertices, float) @ M[:3, :3].T
    M[:3, 3] = -v.min(axis=0)
    size = v.max(axis=0) - v.min(axis=0)
    return Orientation(part.name, M, n, size, contact, overhang, int(part.info.get("count", 1)), support, free)


def _quarter_turn(size) -> np.ndarray:
    """Turn an oriented part 90 degrees about the vertical and keep its box's corner at the origin."""
    Q = np.eye(4)
    Q[:2, :2] = [[0.0, -1.0], [1.0, 0.0]]
    Q[0, 3] = size[1]
    return Q


def pack(orientations: dict[str, Orientation], bed: tuple[float, float, float], gap: float):
    """Shelf packing (first fit, decreasing height) of every copy's footprint box on as few plates as fit.

    Each copy is a rectangle of its footprint plus ``gap``; shelves run along x, stacked in y from ``gap``
    off the edge. A copy goes into the first shelf of any plate it fits, turned a quarter if that is what
    fits; otherwise it opens a shelf, then a plate. Returns (plates, names of parts that fit no bed).
    """
    bx, by, bz = bed
    copies, unplaced = [], []
    for name, o in orientations.items():
        fits = o.size[2] <= bz and ((o.size[0] + 2 * gap <= bx and o.size[1] + 2 * gap <= by)
                                    or (o.size[1] + 2 * gap <= bx and o.size[0] + 2 * gap <= by))
        if not fits:
            unplaced.append(name)
            continue
        copies += [(name, k + 1) for k in range(o.quantity)]
    copies.sort(key=lambda c: (-max(orientations[c[0]].size[:2]), c[0], c[1]))
    plates: list[dict] = []  # {"shelves": [[y0, height, x_used]], "y_used": float, "items": [...]}
    for name, k in copies:
        o = orientations[name]
        w, h = o.size[0], o.size[1]
        if w < h:  # long side along the shelf
            options = [(h, w, True), (w, h, False)]
        else:
            options = [(w, h, False), (h, w, True)]
        if not _place(plates, name, k, o, options, bx, by, gap):
            plates.append({"shelves": [], "y_used": gap, "items": []})
            _place(plates, name, k, o, options, bx, by, gap)
    return [p["items"] for p in plates], unplaced


def _place(plates, name, k, o, options, bx, by, gap) -> bool:
    for plate in plates:
        for shelf in plate["shelves"]:
            for w, h, turned in options:
                if shelf[2] + w + gap <= bx and h <= shelf[1]:
                    _put(plate, name, k, o, turned, shelf[2], shelf[0])
                    shelf[2] += w + gap
                    return True
    for plate in plates:
        for w, h, turned in options:
            if plate["y_used"] + h + gap <= by and gap + w + gap <= bx:
                plate["shelves"].append([plate["y_used"], h, gap + w + gap])
                _put(plate, name, k, o, turned, gap, plate["y_used"])
                plate["y_used"] += h + gap
                return True
    return False


def _put(plate, name, k, o, turned, x, y):
    M = _quarter_turn(o.size) if turned else np.eye(4)
    T = np.eye(4)
    T[:2, 3] = (x, y)
    plate["items"].append(Placement(name, k, T @ M, turned))


def plan(cad, section=None) -> PrintSet:
    """The print set of a CadSet: every printed part oriented, its copies (``info['count']``) packed on plates.

    ``section`` is a spec's ``[print]`` section; by default the CadSet's own spec's.
    """
    if section is None and getattr(cad, "module", None) is not None:
        section = cad.module.spec.print
    s = _print_section(section)
    bed = (s.bed_x * 1e3, s.bed_y * 1e3, s.bed_z * 1e3)
    layer, line = s.layer_height * 1e3, min_feature_mm(s)[0]
    orientations = {n: orient(p, s.process, layer, line) for n, p in cad.parts.items() if p.printed}
    plates, unplaced = pack(orientations, bed, s.spacing * 1e3)
    rule = {"mjf": "largest flat face on the bed, then least height (powder bed: no supports)",
            "sla": f"least downward area steeper than {OVERHANG_DEG:g} deg off the bed, then largest face on the bed",
            "fdm": f"least area that needs support, then least downward area steeper than {OVERHANG_DEG:g} deg, then "
                   f"largest face on the bed; {SUPPORT_RULE}"}[s.process]
    return PrintSet(s.process, bed, s.spacing * 1e3, rule, orientations, plates, unplaced, s)


def min_feature_mm(section) -> tuple[float, str]:
    """The smallest feature the process makes [mm] and where that figure comes from."""
    s = _print_section(section)
    if s.process == "fdm":
        line = FDM_LINE_FACTOR * s.nozzle * 1e3
        return line, (f"one FDM extrusion line: {FDM_LINE_FACTOR:g} x the {s.nozzle * 1e3:g} mm nozzle "
                      "(PrusaSlicer's automatic perimeter width)")
    return PROCESS_MIN_FEATURE_MM[s.process]


#: The tip land is measured this far inside the tip circle, where the flanks cross it [mm] (the chordal tolerance):
#: the corners between flank and tip are cut by the print-clearance offset and the polygons.
TIP_PROBE_MM = 0.005


def outline_dimensions(solid, z: float, internal: bool) -> dict:
    """Tip and root diameters and the arc tooth thickness at the tip of the toothed outline in a section at ``z``.

    External gear: the outer contour (largest radius); internal: the innermost contour. The tip land is
    the arc between the two flank crossings of the circle TIP_PROBE_MM inside the tip circle (towards the
    root), the median over the teeth [mm].
    """
    polys = [np.asarray(p, float) for p in solid.slice(z).to_polygons()]
    radii = [np.hypot(p[:, 0], p[:, 1]) for p in polys]
    i = int(np.argmin([r.min() for r in radii])) if internal else int(np.argmax([r.max() for r in radii]))
    p, r = polys[i], radii[i]
    r_tip, r_root = (r.min(), r.max()) if internal else (r.max(), r.min())
    rc = r_tip + TIP_PROBE_MM if internal else r_tip - TIP_PROBE_MM
    inside_tooth = (r < rc) if internal else (r > rc)
    start = int(np.argmin(inside_tooth))  # begin outside a tooth, so no tooth wraps round the list
    p, r, inside_tooth = np.roll(p, -start, axis=0), np.roll(r, -start), np.roll(inside_tooth, -start)
    q, rq = np.roll(p, -1, axis=0), np.roll(r, -1)
    cross = np.nonzero(inside_tooth != np.roll(inside_tooth, -1))[0]
    t = (rc - r[cross]) / (rq[cross] - r[cross])
    pts = p[cross] + t[:, None] * (q[cross] - p[cross])
    ang = np.arctan2(pts[:, 1], pts[:, 0])
    spans = [abs(math.remainder(ang[k + 1] - ang[k], 2 * math.pi)) for k in range(0, len(ang) - 1, 2)]
    land = float(np.median(spans) * rc) if spans else 0.0
    return {"tip_diameter_mm": round(2 * float(r_tip), 4), "root_diameter_mm": round(2 * float(r_root), 4),
            "tip_thickness_mm": round(land, 4), "teeth_measured": len(spans)}


def gear_dimensions(cad) -> dict:
    """Each gear's dimensions: nominal (the design, before the print-clearance offset) and printed.

    Every tooth thickness is the calculators' (``gearbox.tip_thickness_*_nominal`` and ``gearbox.tip_thickness_*``,
    the figures `sea check` judges), read from the CadSet's Module; the printed tip and root diameters and the
    tooth count are measured on the mesh's section at mid face width (:func:`outline_dimensions`), which shows
    the mesh is the gear the calculators checked.
    """
    from sea_design.geometry.parts import stations_mm

    module = cad.module
    train, L = module.train, stations_mm(module)
    z = L.gear_z0 + L.face / 2
    out = {}
    for part, key, internal in (("sun", "sun", False), ("planet", "planet", False), ("gearbox_housing", "ring", True)):
        if part not in cad.parts:
            continue
        measured = outline_dimensions(cad.parts[part].solid, z, internal)
        out[part] = {
            "gear": key,
            "nominal": {"tip_diameter_mm": round(train.d_a[key] * 1e3, 4), "root_diameter_mm": round(train.d_f[key] * 1e3, 4),
                        "tip_thickness_mm": round(module.value(f"gearbox.tip_thickness_{key}_nominal") * 1e3, 4)},
            "printed": {"tip_diameter_mm": measured["tip_diameter_mm"], "root_diameter_mm": measured["root_diameter_mm"],
                        "tip_thickness_mm": round(module.value(f"gearbox.tip_thickness_{key}") * 1e3, 4),
                        "teeth_measured": measured["teeth_measured"]},
            "note": "nominal: the gear design (backlash thinning, tip shortening) before the print-clearance offset; "
                    "printed: tip and root diameters measured on the mesh's section at mid face width, the tip land "
                    "(arc tooth thickness at the printed tip circle) as the calculators give it "
                    f"(gearbox.tip_thickness_{key})",
        }
    return out


def support_warnings(ps: PrintSet) -> list[dict]:
    """FDM: one warning per part that no orientation lays without support, with its support area (the print
    set counts it; a part on supports still prints, so it is not a failed check). Empty for MJF and SLA."""
    if ps.process != "fdm":
        return []
    out = []
    for name, o in ps.orientations.items():
        if o.support_mm2 > 0:
            out.append({"id": f"print.supports_{name}", "part": name, "support_mm2": round(o.support_mm2, 2),
                        "copies": o.quantity,
                        "text": f"{name} on its best face needs supports under {o.support_mm2:.1f} mm^2 (of "
                                f"{o.overhang_mm2:.1f} mm^2 facing down steeper than {OVERHANG_DEG:g} deg; "
                                f"{o.support_free.get('bridged', 0):.1f} mm^2 bridged, "
                                f"{o.support_free.get('first_layer', 0):.1f} mm^2 in the first layer)"})
    return out


def print_checks(cad, ps: PrintSet):
    """Process checks of the print set, as Check / Derived objects: tip lands against the process's
    minimum feature and every part on the bed; for FDM the area printed on supports (a Derived figure, and a
    warning per part in :func:`support_warnings`, not a failed check)."""
    from sea_design.calc.results import Check, Derived

    checks, derived = [], {}
    minimum, source = min_feature_mm(ps.section)
    for gear in ("sun", "planet", "ring"):  # the calculators' tip lands (gearbox.tip_thickness_*), one figure each
        land = cad.module.value(f"gearbox.tip_thickness_{gear}") * 1e3
        nominal = cad.module.value(f"gearbox.tip_thickness_{gear}_nominal") * 1e3
        checks.append(Check(f"print.tip_land_{gear}", land >= minimum, land * 1e-3, minimum * 1e-3, "m",
                            f"printed {gear} tip land {land:.3f} mm (nominal {nominal:.3f} mm) against the "
                            f"{ps.process.upper()} minimum feature {minimum:.3f} mm ({source})", ">=", "mm"))
    checks.append(Check("print.fits_bed", not ps.unplaced, float(len(ps.unplaced)), 0.0, "1",
                        f"every printed part fits the {ps.bed_mm[0]:g} x {ps.bed_mm[1]:g} x {ps.bed_mm[2]:g} mm bed"
                        if not ps.unplaced else f"larger than the bed: {', '.join(ps.unplaced)}", "<="))
    if ps.process == "fdm":
        derived["print.support_area"] = Derived(ps.support_area_mm2 * 1e-6, "m^2", "FDM area printed on supports, every copy "
                                                f"counted ({SUPPORT_RULE})")
    derived["print.plates"] = Derived(float(len(ps.plates)), "1", f"{ps.process.upper()} plates for one module")
    copies = sum(o.quantity for o in ps.orientations.values())
    derived["print.copies"] = Derived(float(copies), "1", "printed parts per module, every copy counted")
    return checks, derived


PRUSA_SLICER = "prusa-slicer"
#: Keys of `prusa-slicer --info` that report a repair of the mesh (printed only when something was fixed).
REPAIR_KEYS = ("degenerate_facets", "edges_fixed", "facets_removed", "facets_reversed", "backwards_edges",
               "open_edges", "facets_added")


#: Where Debian's prusa-slicer keeps the profiles PrusaSlicer ships (its vendor bundles).
VENDOR_BUNDLES = (Path("/usr/share/PrusaSlicer/profiles/PrusaResearch.ini"),
                  Path("/usr/share/prusa-slicer/profiles/PrusaResearch.ini"))
#: FDM with a 0.4 mm nozzle and 0.2 mm layers: the stock Prusa profiles PrusaSlicer ships for that printer
#: (printer, print, filament presets of PrusaResearch.ini), each resolved through its ``inherits`` chain.
STOCK_FDM = (("printer", "Original Prusa i3 MK3S & MK3S+"), ("print", "0.20mm QUALITY @MK3"),
             ("filament", "Generic PETG"))
#: Preset keys that describe the preset, not the print (the command line would refuse them).
PRESET_ONLY = ("inherits", "renamed_from", "compatible_printers_condition", "compatible_prints_condition",
               "compatible_printers", "compatible_prints", "alias", "printer_model", "printer_variant",
               "default_print_profile", "default_filament_profile", "thumbnails")


def stock_profile(bundle: Path, presets=STOCK_FDM) -> dict[str, str]:
    """The settings of PrusaSlicer's stock presets (kind, name) of a vendor bundle, each resolved through its
    ``inherits`` chain (parents in order, then its own keys), printer, print and filament merged."""
    import configparser

    cp = configparser.RawConfigParser(strict=False, interpolation=None, delimiters=("=",))
    cp.optionxform = str
    cp.read(bundle, encoding="utf-8")

    def resolve(kind, name):
        own = dict(cp[f"{kind}:{name}"])
        out = {}
        for parent in (p.strip().strip('"') for p in own.get("inherits", "").split(";")):
            if parent:
                out.update(resolve(kind, parent))
        out.update(own)
        return out

    merged = {}
    for kind, name in presets:
        merged.update(resolve(kind, name))
    return {k: v for k, v in merged.items() if k not in PRESET_ONLY}


def _stock_bundle(ps: PrintSet, s) -> Path | None:
    """The vendor bundle whose stock presets (:data:`STOCK_FDM`) slice the print set: FDM with a 0.4 mm nozzle and
    0.2 mm layers where PrusaSlicer's profiles are installed; else None (PrusaSlicer's defaults)."""
    if ps.process != "fdm" or not math.isclose(s.nozzle * 1e3, 0.4) or not math.isclose(_layer_mm(s), 0.2):
        return None
    return _vendor_bundle()


def _vendor_bundle() -> Path | None:
    return next((p for p in VENDOR_BUNDLES if p.exists()), None)


def _layer_mm(s) -> float:
    """The layer height sliced, [mm]: the spec's, at most 0.75 x the nozzle."""
    return min(s.layer_height * 1e3, 0.75 * s.nozzle * 1e3)


def slicer_profile(ps: PrintSet, section=None, supports: bool = False) -> str:
    """A PrusaSlicer profile (.ini) for the print set's plates, on the spec's bed.

    FDM with a 0.4 mm nozzle and 0.2 mm layers, where PrusaSlicer's profiles are installed: its stock Original
    Prusa i3 MK3S preset with "0.20mm QUALITY @MK3" and "Generic PETG" (:data:`STOCK_FDM`), on the spec's bed,
    with supports on (PrusaSlicer's automatic supports; bridges not supported, PrusaSlicer's own default, as
    :func:`support_area` counts them) when ``supports``. Otherwise a
    minimal profile over PrusaSlicer's defaults: the spec's bed, nozzle and layer, PA12-like filament density,
    15 % infill; for MJF and SLA plates that is a filament printer's estimate on the same bed (what a slicer
    accepts, and an order of magnitude for time and material), not the service's own figures.
    """
    s = _print_section(section if section is not None else ps.section)
    bx, by, bz = ps.bed_mm
    nozzle, layer = s.nozzle * 1e3, _layer_mm(s)
    bed = [f"bed_shape = 0x0,{bx:g}x0,{bx:g}x{by:g},0x{by:g}", f"max_print_height = {bz:g}"]
    bundle = _stock_bundle(ps, s)
    if bundle is not None:
        stock = stock_profile(bundle)
        stock.update(dict(line.split(" = ", 1) for line in bed))
        stock["support_material"] = "1" if supports else "0"
        stock["dont_support_bridges"] = "1"  # PrusaSlicer's own default (Prusa's MK3 presets set 0): the count's rule
        return "\n".join(f"{k} = {v}" for k, v in stock.items()) + "\n"
    return "\n".join(bed + [
        f"nozzle_diameter = {nozzle:g}", f"layer_height = {layer:g}", f"first_layer_height = {layer:g}",
        "filament_diameter = 1.75", "filament_density = 1.01", "filament_type = PA", "perimeters = 2",
        "fill_density = 15%", f"support_material = {1 if supports else 0}", "gcode_flavor = marlin2",
        "complete_objects = 0", ""])


def profile_name(ps: PrintSet, section=None) -> str:
    """What :func:`slicer_profile` slices with, in words (the report's and the manifest's note)."""
    s = _print_section(section if section is not None else ps.section)
    if _stock_bundle(ps, s) is not None:
        return ("PrusaSlicer's stock " + " / ".join(name for _, name in STOCK_FDM)
                + " presets on the spec's bed, supports on for the plates whose parts need them")
    return (f"PrusaSlicer's defaults with the spec's {s.nozzle * 1e3:g} mm nozzle and {s.layer_height * 1e3:g} mm "
            "layers, 2 perimeters, 15 % infill, PA filament (1.01 g/cm^3)")


#: How long one PrusaSlicer run may take [s] before its plate is reported as not sliced (a plate with supports
#: takes several times as long as one without).
SLICE_TIMEOUT_S = 3600.0


def _run(args, timeout):
    """PrusaSlicer's run; one that does not finish in ``timeout`` seconds is reported as a failed run."""
    try:
        return subprocess.run(args, capture_output=True, text=True, timeout=timeout, check=False)
    except subprocess.TimeoutExpired:
        return subprocess.CompletedProcess(args, -1, "", f"error: prusa-slicer did not finish within {timeout:g} s")


def slice_plate(plate: Path, profile: Path, timeout: float = SLICE_TIMEOUT_S) -> dict:
    """Slice one plate with PrusaSlicer: estimated time, filament, errors and any mesh repairs it made."""
    info = _run([PRUSA_SLICER, "--loglevel", "1", "--info", str(plate)], timeout)
    repairs = {}
    for line in info.stdout.splitlines():
        key, _, value = line.partition("=")
        if key.strip() in REPAIR_KEYS and value.strip() not in ("0", ""):
            repairs[key.strip()] = value.strip()
    with tempfile.TemporaryDirectory(prefix="sea-slice-") as tmp:
        gcode = Path(tmp) / "plate.gcode"
        run = _run([PRUSA_SLICER, "--loglevel", "1", "--export-gcode", "--load", str(profile), "--output",
                    str(gcode), str(plate)], timeout)
        text = gcode.read_text(errors="replace") if gcode.exists() else ""
    errors = [ln for ln in (run.stderr + run.stdout).splitlines() if "error" in ln.lower()]
    if run.returncode != 0 or not text:
        errors.append(f"prusa-slicer exited {run.returncode} without G-code")
    tail = text[-20000:]

    def field(pattern):
        m = re.search(pattern, tail)
        return m.group(1).strip() if m else None

    time_text = field(r"; estimated printing time \(normal mode\) = (.+)")
    grams, cm3, mm = (field(rf"; filament used \[{u}\] = ([0-9.]+)") for u in ("g", "cm3", "mm"))
    seconds = _seconds(time_text) if time_text else None
    out = {"seconds": seconds, "time": time_text, "filament_g": float(grams) if grams else None,
           "filament_cm3": float(cm3) if cm3 else None, "filament_mm": float(mm) if mm else None,
           "repairs": repairs, "errors": errors[:10]}
    out["summary"] = (f"PrusaSlicer: {time_text}, {out['filament_g']:.1f} g" if time_text and grams else "not sliced")
    return out


def _seconds(text: str) -> float:
    units = {"d": 86400, "h": 3600, "m": 60, "s": 1}
    return float(sum(int(n) * units[u] for n, u in re.findall(r"(\d+)([dhms])", text)))


def slice_all(folder: Path, ps: PrintSet, section=None) -> dict:
    """Slice every ``plate-N.3mf`` in ``folder``; a missing PrusaSlicer gives ``{"skipped": reason}``.

    A plate with a part that needs supports (FDM: ``support_mm2`` > 0) is sliced with supports on
    (``prusa-slicer-supports.ini``), the others without (``prusa-slicer.ini``).
    """
    if shutil.which(PRUSA_SLICER) is None:
        return {"skipped": "prusa-slicer is not installed (Debian: apt-get install prusa-slicer)"}
    profiles = {}
    out = {}
    for k in range(1, len(ps.plates) + 1):
        supports = any(ps.orientations[pl.part].support_mm2 > 0 for pl in ps.plates[k - 1] if pl.part in ps.orientations)
        if supports not in profiles:
            profiles[supports] = Path(folder) / ("prusa-slicer-supports.ini" if supports else "prusa-slicer.ini")
            profiles[supports].write_text(slicer_profile(ps, section, supports))
        out[f"plate-{k}"] = slice_plate(Path(folder) / f"plate-{k}.3mf", profiles[supports])
        if ps.process == "fdm":
            out[f"plate-{k}"]["supports"] = supports
    return out
