"""Markdown tables that render whatever their cells hold: each cell escaped (a ``|`` as ``\\|``, a line break as a
space, so that a run folder's name cannot end a row or add a column) and one separator cell per header cell."""

from __future__ import annotations

from collections.abc import Iterable, Sequence


def cell(value: object) -> str:
    """``value`` as the text of one table cell: ``|`` escaped, backslashes kept, line breaks and other control
    characters as spaces."""
    text = str(value).replace("\\", "\\\\").replace("|", "\\|")
    return "".join(" " if ord(c) < 32 or c in "\x7f\u2028\u2029\x85" else c for c in text)


def row(cells: Iterable[object]) -> str:
    """One table row of ``cells``, each escaped."""
    return "| " + " | ".join(cell(c) for c in cells) + " |"


def table(head: Sequence[object], rows: Iterable[Sequence[object]]) -> list[str]:
    """The lines of a table: ``head``, its separator (one ``---`` per column) and ``rows``; ValueError for a row
    of another number of cells than ``head``."""
    lines = [row(head), "|" + "---|" * len(head)]
    for i, cells in enumerate(rows):
        if len(cells) != len(head):
            raise ValueError(f"table row {i}: {len(cells)} cells, the header has {len(head)}")
        lines.append(row(cells))
    return lines
