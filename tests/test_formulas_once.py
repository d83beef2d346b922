"""One formula, one place: every calculator is reached by `evaluate` and by `evaluate_batch`, and no formula of a
calculator is typed again anywhere in the package.

Two ways a second copy would show. (1) The calculators registered by sea_design.calc.registry.calculator and
the public functions of the formula modules are each called when `evaluate` checks designs and when
`evaluate_batch` checks a batch (a profiler records the functions that run): a formula only one path reaches
is a formula the other path computes some other way. (2) Every arithmetic expression of three operators or
more in a calculator is compared, with its names renamed in order of appearance, against every expression of
every function of the package: an equal one outside that calculator is the formula written again.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import sys
from pathlib import Path

import pytest

import sampler
from sea_design.calc.registry import REGISTRY
from sea_design.spec import SpecError, load_spec

PACKAGE = Path(__file__).resolve().parent.parent / "sea_design"
#: Modules whose public functions are formulas or the geometry the checks read.
FORMULA_MODULES = ("gears", "springs", "kinematics", "actuator", "mri", "planetary", "spring_element", "layout",
                   "element", "scans")
#: Public functions of those modules that neither path calls, and why.
NOT_ON_THE_PATHS = {
    "sea_design.calc.spring_element.segment_distance": "numpy reference of the scans' segment distance (tests)",
    "sea_design.calc.spring_element.layout_clearances": "dense numpy reference of the spring-gap scan (tests)",
    "sea_design.calc.gears.assembles_evenly": "the planets' spacing; the spec's own rule rejects an uneven train",
    "sea_design.calc.layout.seat_posts": "the geometry's seat posts (the checks read post_corners directly)",
    "sea_design.calc.layout.encoder_box": "the geometry's encoder footprint (the room kernel builds its own row)",
    "sea_design.calc.layout.slider_box": "the geometry's slider block (the room kernel turns it itself)",
    "sea_design.calc.layout.axial_needs": "the lengths `sea design` sizes by, from the same axial terms",
    "sea_design.calc.layout.axial_stacks": "the stacks `sea study` reports, from the same axial terms",
    "sea_design.calc.layout.mm_up": "a sizing rule of `sea design`; a spec states its sizes",
    "sea_design.calc.layout.envelope_diameter_sized": "a sizing rule of `sea design`; a spec states its sizes",
    "sea_design.calc.layout.housing_room": "a sizing rule of `sea design`; a spec states its sizes",
    "sea_design.calc.layout.housing_for_rim": "a sizing rule of `sea design`; a spec states its sizes",
    "sea_design.calc.layout.housing_for_parts": "a sizing rule of `sea design`; a spec states its sizes",
    "sea_design.calc.layout.outer_row_pitch_diameter": "a sizing rule of `sea design`; a spec states its sizes",
    "sea_design.calc.layout.ball_count": "a sizing rule of `sea design`; a spec states its sizes",
    "sea_design.calc.layout.inner_row_sizing": "a sizing rule of `sea design`; a spec states its sizes",
    "sea_design.calc.scans.distinct_rows": "used by every scan for a batch of more than one design",
    "sea_design.calc.planetary.tip_thickness": "the nominal tip land for the geometry's manifest",
    "sea_design.calc.planetary.ring_tip_thickness": "the nominal tip land for the geometry's manifest",
}
#: Shapes that two different formulas share (the same arithmetic on other symbols), and why they are not copies.
SHAPE_TWINS = {
    "tip_diameter_external ~ root_diameter_internal": "m z + 2 m (h + x): the addendum of one, the dedendum of the other",
    "root_diameter_external ~ tip_diameter_internal": "m z - 2 m (h - x): likewise",
}
MIN_OPERATORS = 3


def _designs():
    specs = []
    for k, data in enumerate(sampler.designs(24, seed=4)):
        se = data["spring_element"]
        if k % 3 == 1:
            se.update(end_fixing="seated", preload="1.5 mm")
        if k % 4 == 2:
            se.update(sliders=1, springs=2)
        try:
            specs.append(load_spec(data))
        except SpecError:
            continue
    return specs


def _called(fn) -> set:
    """The code objects of every Python function that runs inside fn()."""
    seen = set()

    def prof(frame, event, arg):
        if event == "call":
            seen.add(frame.f_code)
    sys.setprofile(prof)
    try:
        fn()
    finally:
        sys.setprofile(None)
    return seen


def _public_formulas():
    out = {}
    for name in FORMULA_MODULES:
        mod = importlib.import_module(f"sea_design.calc.{name}")
        for attr, obj in vars(mod).items():
            if attr.startswith("_") or not inspect.isfunction(obj) or obj.__module__ != mod.__name__:
                continue
            out[f"{mod.__name__}.{attr}"] = getattr(obj, "calculator", obj).__code__
    out.update({k: fn.__code__ for k, fn in REGISTRY.items()})
    return out


@pytest.fixture(scope="module")
def paths():
    import os

    from sea_design import evaluate, evaluate_batch

    specs = _designs()
    one = _called(lambda: [evaluate(s).curve for s in specs[:8]])
    saved = os.environ.get("SEA_DESIGN_COMPILED")
    os.environ["SEA_DESIGN_COMPILED"] = "0"  # interpreted, so the profiler sees the scans run (compiled: test_scans)
    try:
        many = _called(lambda: evaluate_batch(specs * 2)[0])
    finally:
        os.environ.pop("SEA_DESIGN_COMPILED") if saved is None else os.environ.update(SEA_DESIGN_COMPILED=saved)
    return one, many


def test_every_calculator_is_reached_by_evaluate_and_by_the_batch(paths):
    one, many = paths
    missing = {k: (code in one, code in many) for k, code in _public_formulas().items()
               if k not in NOT_ON_THE_PATHS and not (code in one and code in many)}
    assert not missing, f"reached by (evaluate, evaluate_batch) only partly: {missing}"


def _operators(node) -> int:
    return sum(isinstance(n, (ast.BinOp, ast.UnaryOp)) for n in ast.walk(node))


def _canonical(node) -> str:
    """The expression with its names (and dotted names) renamed in order of appearance; numpy / math calls kept."""
    names: dict[str, str] = {}

    class Rename(ast.NodeTransformer):
        def visit_Attribute(self, n):
            if isinstance(n.value, ast.Name) and n.value.id in ("np", "math"):
                return ast.Name(id=f"fn_{n.attr}", ctx=ast.Load())
            return ast.Name(id=names.setdefault(ast.unparse(n), f"v{len(names)}"), ctx=ast.Load())

        def visit_Name(self, n):
            return ast.Name(id=names.setdefault(n.id, f"v{len(names)}"), ctx=ast.Load())

    tree = ast.parse(ast.unparse(node), mode="eval").body
    return ast.unparse(Rename().visit(tree))


def _functions():
    for path in sorted(PACKAGE.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef):
                yield path.relative_to(PACKAGE.parent), node


def _formulas(fn):
    return [n for n in ast.walk(fn) if isinstance(n, ast.BinOp) and _operators(n) >= MIN_OPERATORS]


def test_no_formula_of_a_calculator_is_written_twice():
    funcs = list(_functions())
    calculators = {}
    for path, fn in funcs:
        if any(ast.unparse(d).endswith("calculator") for d in fn.decorator_list):
            for n in _formulas(fn):
                calculators.setdefault(_canonical(n), set()).add((str(path), fn.name))
    copies = []
    for path, fn in funcs:
        for n in _formulas(fn):
            owners = calculators.get(_canonical(n), set()) - {(str(path), fn.name)}
            twins = {f"{fn.name} ~ {o}" for _, o in owners} | {f"{o} ~ {fn.name}" for _, o in owners}
            if owners and not twins & set(SHAPE_TWINS):
                copies.append(f"{path}:{n.lineno} {fn.name}: {ast.unparse(n)[:80]} (as in "
                              f"{', '.join(sorted(o for _, o in owners))})")
    assert not copies, "a calculator's formula written again:\n" + "\n".join(copies)


def test_the_detector_sees_a_copy(tmp_path):
    """The EN 13906-1 rate typed into another function is found (else the test above proves nothing)."""
    src = ("from sea_design.calc.registry import calculator\n@calculator\ndef rate(G, d, D, n):\n"
           "    return G * d**4 / (8.0 * D**3 * n)\n\ndef screen(shear, wire, coil, coils):\n"
           "    return shear * wire**4 / (8.0 * coil**3 * coils)\n")
    tree = ast.parse(src)
    fns = [n for n in tree.body if isinstance(n, ast.FunctionDef)]
    assert _canonical(_formulas(fns[0])[0]) == _canonical(_formulas(fns[1])[0])
