"""Terminal rendering of an evaluation (`sea check`) with rich tables.

Report layer, presentation only: every number comes from checks.evaluate.
Colour only on a terminal and never with NO_COLOR set; piped or captured
output is plain text at its natural width (no ANSI codes, no wrapped rows),
so ids, values and pass/FAIL stay on one line for grep and for tests.
"""

from __future__ import annotations

import io
import os
import shutil
import sys

from sea_design.calc.checks import Evaluation, _fmt
from sea_design.report.content import margin_text

#: Width for output that is not a terminal: wide enough that no row wraps.
PLAIN_WIDTH = 10_000


def _table(title: str, header: list[str], rows: list[list[str]], styles: list[str | None] | None = None,
           prose: int | None = None):
    """A rich table; only the ``prose`` column (free text) may wrap on a narrow terminal."""
    from rich import box
    from rich.table import Table

    table = Table(title=title, title_justify="left", title_style="bold", box=box.SIMPLE_HEAD, show_edge=False,
                  pad_edge=False, header_style="bold")
    for i, h in enumerate(header):
        table.add_column(h, overflow="fold", no_wrap=i != prose)
    for r, style in zip(rows, styles or [None] * len(rows)):
        table.add_row(*r, style=style)
    return table


def _check_rows(ev: Evaluation) -> tuple[list[list[str]], list[str | None]]:
    rows, styles = [], []
    for c in ev.checks:
        if not c.evaluated:
            rows.append([c.id, "—", "—", "—", "not evaluated"])
            styles.append("yellow")
            continue
        margin = c.margin
        row = [c.id, _fmt(c.value, c.unit, c.display),
               f"{'≥' if c.kind == '>=' else '≤'} {_fmt(c.bound, c.unit, c.display)}",
               margin_text(margin), "pass" if c.ok else "FAIL"]
        rows.append(row)
        styles.append(None if c.ok else "bold red")
    return rows, styles


def _comparison_rows(ev: Evaluation) -> tuple[list[list[str]], list[str | None]]:
    rows, styles = [], []
    for c in ev.comparison:
        disp = ev.derived[c.id].display
        row = [c.id, c.published_text, _fmt(c.model, c.unit, disp), _fmt(c.difference, c.unit, disp),
               f"{c.relative * 100:+.2f} %", f"±{c.tolerance * 100:.2g} %", "agrees" if c.agrees else "DIFFERS",
               c.source]
        rows.append(row)
        styles.append(None if c.agrees else "yellow")
    return rows, styles


def _console(buf, color: bool | None, width: int | None):
    from rich.console import Console

    tty = sys.stdout.isatty()
    styled = tty if color is None else color
    if width is None:
        width = shutil.get_terminal_size().columns if tty and styled else PLAIN_WIDTH
    no_color = bool(os.environ.get("NO_COLOR")) or not styled
    return Console(file=buf, force_terminal=styled, no_color=no_color, color_system="auto" if styled else None,
                   width=width, highlight=False, emoji=False, markup=False, soft_wrap=False)


def evaluation_table(ev: Evaluation, color: bool | None = None, width: int | None = None) -> str:
    """The checks, derived quantities and published-vs-model figures as text.

    ``color``: None styles only when stdout is a terminal; ``width``: None is
    the terminal's width, or no wrapping at all when stdout is not a terminal.
    The last line is "N passed, M failed" or "all N checks pass".
    """
    buf = io.StringIO()
    con = _console(buf, color, width)
    con.print(f"sea check: {ev.spec.name}" + (f" - {ev.spec.title}" if ev.spec.title else ""), style="bold")
    con.print()
    rows, styles = _check_rows(ev)
    con.print(_table("Checks", ["check", "value", "bound", "margin", "result"], rows, styles))
    for c in ev.failed:
        con.print(f"  FAIL {c.id}: {c.text}", style="red")
    for c in ev.not_evaluated:
        con.print(f"  not evaluated {c.id}: {c.text}", style="yellow")
    con.print()
    derived = [[k, _fmt(d.value, d.unit, d.display), d.text] for k, d in ev.derived.items()]
    con.print(_table("Derived quantities", ["id", "value", "what"], derived, prose=2))
    if ev.comparison:
        con.print()
        rows, styles = _comparison_rows(ev)
        con.print(_table("Published vs model", ["id", "published", "model", "difference", "relative", "tolerance",
                                                "", "source"], rows, styles, prose=7))
    con.print()
    if not any(c.id.startswith("cad.") for c in ev.checks):
        con.print("(assembly checks: sea check --cad, or sea mesh)", style="dim")
    n_fail, n_skip = len(ev.failed), len(ev.not_evaluated)
    n_pass = len(ev.checks) - n_fail - n_skip
    line = f"{n_pass} passed, {n_fail} failed" if n_fail else f"all {n_pass} checks pass"
    con.print(line + (f", {n_skip} not evaluated" if n_skip else ""), style="bold red" if n_fail else "bold green")
    return "\n".join(line.rstrip() for line in buf.getvalue().rstrip("\n").splitlines())
