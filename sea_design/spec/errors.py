"""The errors a user's input raises: each says which field, what was expected and what arrived.

Spec layer. ``quote`` keeps what arrived short: a message never echoes a megabyte back.
"""

from __future__ import annotations

import difflib
from typing import Any

#: At most this many characters of a value that arrived are quoted in a message.
QUOTE_CHARS = 40


class SpecError(ValueError):
    """The spec (or a scenario) cannot be read or is invalid: one line per problem, naming the file and field."""


class UnitError(SpecError):
    """A quantity could not be read: wrong dimension, no unit, not finite, out of range."""


def kind_of(value: Any) -> str:
    """What a TOML value is, in words.

    >>> kind_of(0.3), kind_of(True), kind_of("x"), kind_of([1])
    ('a number', 'a true/false value', 'text', 'an array')
    """
    if isinstance(value, bool):
        return "a true/false value"
    if isinstance(value, int):
        return "a whole number"
    if isinstance(value, float):
        return "a number"
    if isinstance(value, str):
        return "text"
    if isinstance(value, (list, tuple)):
        return "an array"
    if isinstance(value, dict):
        return "a table"
    return f"a {type(value).__name__}"


def quote(value: Any, limit: int = QUOTE_CHARS) -> str:
    """``repr`` of ``value``, cut to its first ``limit`` characters plus '...' when longer.

    >>> quote("4.3 N")
    "'4.3 N'"
    >>> quote("x" * 100)
    "'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx'..."
    """
    if isinstance(value, str):
        return repr(value) if len(value) <= limit else repr(value[:limit]) + "..."
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**limit:
        return f"an integer of {len(str(abs(value)))} digits"
    if isinstance(value, (list, tuple, dict)):
        kind = type(value).__name__
        if len(value) > 8:
            return f"a {kind} of {len(value)} items"
    try:
        text = repr(value)
    except (RecursionError, ValueError):
        return f"a deeply nested {type(value).__name__}"
    return text if len(text) <= limit else text[:limit] + "..."


def did_you_mean(name: str, known) -> str:
    """'; did you mean 'x'?' for the nearest of ``known`` to a misspelt name, or '' when none is near."""
    near = difflib.get_close_matches(name, list(known), n=1, cutoff=0.6)
    return f"; did you mean '{near[0]}'?" if near else ""

