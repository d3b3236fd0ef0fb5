"""The notes a graded notebook carries for the class report: what a teacher should know about it.

Each grading step writes what it saw into the autograded notebook's metadata (``grading_notes``);
the class report (:mod:`grading.classreport`) turns those notes into "needs your attention" rows.

>>> from nbformat.v4 import new_notebook
>>> nb = new_notebook()
>>> add_note(nb, "timed-out", "a cell ran longer than 60 s", cell="ex1")
>>> [n["kind"] for n in notes_of(nb)]
['timed-out']
"""

from __future__ import annotations

NOTES_KEY = "grading_notes"

# What each kind of note means, in the words the class report uses.
NOTE_KINDS = {
    "timed-out": "timed out",
    "kernel-died": "kernel died",
    "memory": "used too much memory",
    "not-run": "cells not run",
    "output-cut": "printed too much",
    "tests-tampered": "tests tampered with",
    "suspicious-code": "code to check by hand",
    "blocked": "tried to reach other files or programs",
    "cells-restored": "cells lost or moved (put back)",
    "shadow-files": "handed in files that could hide course modules",
    "gradebook-changed": "tried to change the gradebook",
    "guard-unavailable": "graded without the safety checks",
    "displayed-value": "a test showed a value",
    "no-sandbox": "graded without the sandbox",
}


def notes_of(nb) -> list[dict]:
    """The grading notes stored in a notebook (an empty list if there are none)."""
    notes = nb.metadata.get(NOTES_KEY, [])
    return [dict(n) for n in notes] if isinstance(notes, list) else []


def add_note(nb, kind: str, detail: str, cell: str | None = None) -> None:
    """Record something the teacher should know about this hand-in."""
    if kind not in NOTE_KINDS:
        raise ValueError(f"unknown kind of grading note: {kind!r}")
    notes = nb.metadata.setdefault(NOTES_KEY, [])
    note = {"kind": kind, "detail": detail}
    if cell:
        note["cell"] = cell
    if note not in notes:
        notes.append(note)


def grade_id(cell) -> str | None:
    """The cell's nbgrader id (None for a cell nbgrader does not know)."""
    meta = cell.get("metadata", {}).get("nbgrader")
    return meta.get("grade_id") if isinstance(meta, dict) else None


def cell_label(cell, index: int) -> str:
    """How a note names a cell: its nbgrader id, else its place in the notebook."""
    return grade_id(cell) or f"cell {index + 1}"
