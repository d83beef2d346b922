"""spec.rules.rule_failures: the spec's cross-field rules on many rows at once give what each row alone gives.

The reference is the rule itself, run on one row's values at a time (what pydantic runs when a variant
spec is built); every row's verdict and message must match.
"""

from __future__ import annotations

import math
import types

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sea_design.spec import load_spec, reference_spec_path
from sea_design.spec.rules import MAX_PASSES, rule_failures
from sea_design.spec.tolerances import _reads, _rules


def _row_by_row(rule, base, cols, rows):
    out = {}
    for i in rows:
        view = types.SimpleNamespace(**{**base, **{k: v[i].item() for k, v in cols.items()}})
        try:
            rule(view)
        except (ValueError, AssertionError) as err:
            out[int(i)] = str(err)
    return out


SPEC = load_spec(reference_spec_path())
#: Every section with a cross-field rule that reads a number, with the rule.
SECTIONS = [(name, rule) for name in type(SPEC).model_fields
            if hasattr(getattr(SPEC, name), "__pydantic_decorators__")
            for rule in _rules(type(getattr(SPEC, name)))
            if any(isinstance(getattr(getattr(SPEC, name), f), (int, float)) for f in _reads(rule, getattr(SPEC, name)))]


def _columns(section, rule, rng, n):
    """Each numeric field the rule reads, spread 0.5x to 1.5x around its nominal (integers stay whole), so
    every condition of the rule holds on some rows and fails on others."""
    cols = {}
    for f in sorted(_reads(rule, section)):
        v = getattr(section, f)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            continue
        if isinstance(v, int):
            cols[f] = rng.integers(max(1, v // 2), v + v // 2 + 2, n).astype(float)
        else:
            cols[f] = v * rng.uniform(0.5, 1.5, n)
    half = rng.random(n) < 0.5  # integer equalities would almost never hold: make them hold on half the rows
    if {"ring_teeth", "sun_teeth", "planet_teeth"} <= set(cols):
        cols["ring_teeth"] = np.where(half, cols["sun_teeth"] + 2 * cols["planet_teeth"], cols["ring_teeth"])
    if {"springs", "sliders"} <= set(cols):
        cols["springs"] = np.where(half, 2 * cols["sliders"], cols["springs"])
    return cols


def test_every_rule_of_the_spec_is_covered():
    assert {name for name, _ in SECTIONS} >= {"requirements", "gearbox", "spring_element", "bearing", "controller"}


@pytest.mark.parametrize("name, rule", SECTIONS, ids=[f"{n}.{r.__name__}" for n, r in SECTIONS])
@given(seed=st.integers(0, 2**32 - 1))
@settings(max_examples=25, deadline=None)
def test_rows_at_once_equal_each_row_alone(name, rule, seed):
    section = getattr(SPEC, name)
    rng = np.random.default_rng(seed)
    n = 400
    cols = _columns(section, rule, rng, n)
    rows = np.nonzero(rng.random(n) < 0.9)[0]  # a subset, as validate_rows passes the rows still valid
    base = dict(section.__dict__)
    assert rule_failures(rule, base, cols, rows) == _row_by_row(rule, base, cols, rows)


def _branchy(self):
    """A rule whose true branch does not raise, so a part must be split to be exact."""
    limit = 2.0 if self.a > self.b else 5.0
    if self.a * self.c > limit:
        raise ValueError("a * c over its limit")
    if math.sqrt(abs(self.c)) > 3:  # math functions need a float: those rows go one by one
        raise ValueError(f"c = {self.c:g} too large")
    return self


def _assertive(self):
    assert min(self.a, self.b) < 2 or self.c % 2 == 0, "even c where a and b reach 2"
    return self


@pytest.mark.parametrize("rule", [_branchy, _assertive])
def test_branches_and_fallbacks_are_exact(rule):
    rng = np.random.default_rng(7)
    n = 2000
    cols = {"a": rng.uniform(0, 4, n), "b": rng.uniform(0, 4, n), "c": rng.integers(-12, 13, n).astype(float)}
    rows = np.arange(n)
    got = rule_failures(rule, {}, cols, rows)
    assert 0.05 * n < len(got) < 0.95 * n  # both outcomes occur
    assert got == _row_by_row(rule, {}, cols, rows)


def test_pass_limit_hands_the_rest_to_rows():
    """A rule with more distinct paths than MAX_PASSES still gives every row's own answer."""
    def many(self):
        for k in range(MAX_PASSES + 10):
            if self.a > k:
                continue
            if self.a > k - 0.5:
                raise ValueError("just under a whole number")
        return self
    cols = {"a": np.random.default_rng(1).uniform(0, MAX_PASSES + 10, 3000)}
    rows = np.arange(3000)
    assert rule_failures(many, {}, cols, rows) == _row_by_row(many, {}, cols, rows)
