"""The spec's cross-field rules (pydantic ``model_validator(mode="after")`` functions) run on many rows at once.

Spec layer, used by :func:`sea_design.spec.tolerances.validate_rows` (the studies' validity mask). A
rule is plain Python (``if self.preload >= self.free_length: raise ValueError(...)``); here it runs
once per *path* instead of once per row: the section's values are arrays, and where a condition is
true for some rows and false for others the rows are split and the rule is run again on each part.
Every row of a part takes the same branches, so the part's outcome is exactly the rule's outcome
for each of its rows. Whatever the arrays cannot answer exactly (formatting a value into an error
message, ``math`` functions, an unexpected exception) falls back to the rule on each row of that
part, so the messages are the rule's own. The rules are read, never rewritten.
"""

from __future__ import annotations

import operator
import types
from collections.abc import Callable, Mapping

import numpy as np

#: Rule runs on parts before the remaining rows go one by one (a rule has a handful of conditions).
MAX_PASSES = 64


class _Split(BaseException):
    """A condition that differs between rows: the mask of the rows where it holds."""

    def __init__(self, mask: np.ndarray):
        super().__init__()
        self.mask = mask


class _Opaque(BaseException):
    """Something arrays cannot answer exactly: the part's rows are run one by one."""


def _wrap(x):
    return _Rows(x) if isinstance(x, np.ndarray) else x


def _value(x):
    return x.a if isinstance(x, _Rows) else x


def _binary(op):
    def forward(self, other):
        return _wrap(op(self.a, _value(other)))

    def reverse(self, other):
        return _wrap(op(_value(other), self.a))
    return forward, reverse


class _Rows:
    """A field's values on the rows of one part: arithmetic and comparisons give arrays; truth splits."""

    __slots__ = ("a",)
    __hash__ = None

    def __init__(self, a: np.ndarray):
        self.a = a

    def __bool__(self):
        truth = np.asarray(self.a != 0) if self.a.dtype != bool else self.a
        if truth.all():
            return True
        if not truth.any():
            return False
        raise _Split(truth)

    def __neg__(self):
        return _Rows(-self.a)

    def __pos__(self):
        return self

    def __abs__(self):
        return _Rows(np.abs(self.a))

    def _opaque(self, *args):
        raise _Opaque()

    __format__ = __str__ = __repr__ = __float__ = __int__ = __index__ = __round__ = __iter__ = __len__ = _opaque

    __add__, __radd__ = _binary(operator.add)
    __sub__, __rsub__ = _binary(operator.sub)
    __mul__, __rmul__ = _binary(operator.mul)
    __truediv__, __rtruediv__ = _binary(operator.truediv)
    __floordiv__, __rfloordiv__ = _binary(operator.floordiv)
    __mod__, __rmod__ = _binary(operator.mod)
    __pow__, __rpow__ = _binary(operator.pow)
    __lt__, __gt__ = _binary(operator.lt)[0], _binary(operator.gt)[0]
    __le__, __ge__ = _binary(operator.le)[0], _binary(operator.ge)[0]
    __eq__, __ne__ = _binary(operator.eq)[0], _binary(operator.ne)[0]


def _run_rows(rule: Callable, base: dict, cols: Mapping[str, np.ndarray], rows: np.ndarray,
              failed: dict[int, str]) -> None:
    """The rule on each row of ``rows`` (the reference path), failures into ``failed``."""
    for i in rows:
        view = types.SimpleNamespace(**{**base, **{k: v[i].item() for k, v in cols.items()}})
        try:
            rule(view)
        except (ValueError, AssertionError) as err:
            failed[int(i)] = str(err)


def rule_failures(rule: Callable, base: dict, cols: Mapping[str, np.ndarray], rows: np.ndarray) -> dict[int, str]:
    """Rows (of ``rows``) on which ``rule`` raises, with its message, for a section whose fields are
    ``base`` with the sampled ``cols`` (field -> array over every row) put in: what running the rule on
    each row's own values gives, in a few array passes."""
    failed: dict[int, str] = {}
    parts, passes = [np.asarray(rows)], 0
    while parts:
        part = parts.pop()
        if passes >= MAX_PASSES:
            _run_rows(rule, base, cols, part, failed)
            continue
        passes += 1
        view = types.SimpleNamespace(**{**base, **{k: _Rows(v[part]) for k, v in cols.items()}})
        try:
            rule(view)
        except _Split as split:
            parts += [part[split.mask], part[~split.mask]]
        except (ValueError, AssertionError) as err:  # the whole part took the branch that raises
            failed.update({int(i): str(err) for i in part})
        except (_Opaque, Exception):  # noqa: BLE001 (anything unexpected: the exact row-by-row path)
            _run_rows(rule, base, cols, part, failed)
    return failed


__all__ = ["MAX_PASSES", "rule_failures"]
