"""Feedback never shows hidden tests: not in a cell, not in a traceback, not in printed output.

:class:`ClearHiddenTestsAndTheirTracebacks` is nbgrader's ClearHiddenTests (which takes hidden
tests out of the cells' code) that also cuts the tracebacks of those cells (IPython prints the
lines around the failing one). A notebook
can still print a test's code itself (``print(In[-1])``, or ``inspect`` from inside a function the
test calls). :class:`RemoveHiddenTestLines` runs in ``nbgrader generate_feedback`` and drops every
line of every output that contains a line of a hidden test of this notebook, taken from the
gradebook.

>>> hidden = hidden_lines(["check(f(3) == 6)\\n### BEGIN HIDDEN TESTS\\ncheck(f(-4) == -8, 'secret')\\n"
...                        "### END HIDDEN TESTS"])
>>> sorted(hidden)
["check(f(-4) == -8, 'secret')"]
>>> scrub("ok\\n>>> check(f(-4) == -8, 'secret')\\ndone", hidden)
'ok\\n[a line of a hidden test was removed]\\ndone'
"""

from __future__ import annotations

import re

from nbformat.notebooknode import from_dict
from nbgrader.preprocessors import ClearHiddenTests, NbGraderPreprocessor

REMOVED = "[a line of a hidden test was removed]"
_ANSI = re.compile(r"\x1b\[[0-9;]*[A-Za-z]")
_MIN_LENGTH = 6  # shorter lines (")", "pass") say nothing and appear everywhere


def _squash(text: str) -> str:
    return " ".join(_ANSI.sub("", text).split())


def hidden_lines(sources: list[str], visible: list[str] = ()) -> set[str]:
    """The lines inside ``### BEGIN/END HIDDEN TESTS`` that no other line shows (not even in part).

    A hidden ``check(`` is part of the visible ``check(x, 3)``: it gives nothing away.
    """
    hidden, elsewhere = set(), {_squash(line) for text in visible for line in text.split("\n")}
    for source in sources:
        inside = False
        for line in source.split("\n"):
            if "BEGIN HIDDEN TESTS" in line:
                inside = True
            elif "END HIDDEN TESTS" in line:
                inside = False
            elif inside:
                hidden.add(_squash(line))
            else:
                elsewhere.add(_squash(line))
    candidates = {line for line in hidden - elsewhere if len(line) >= _MIN_LENGTH}
    return {line for line in candidates if not any(line in other for other in elsewhere)}


def scrub(text: str, hidden: set[str]) -> str:
    """``text`` with every line that contains a hidden line (or its markers) replaced by a note."""
    if not hidden or not text:
        return text
    lines = text.split("\n")
    out = [REMOVED if "HIDDEN TESTS" in line or any(h in _squash(line) for h in hidden) else line for line in lines]
    return "\n".join(out)


def _scrub_value(value, hidden):
    if isinstance(value, str):
        return scrub(value, hidden)
    if isinstance(value, list):
        return [_scrub_value(v, hidden) for v in value]
    if isinstance(value, dict):
        return from_dict({k: _scrub_value(v, hidden) for k, v in value.items()})
    return value


class ClearHiddenTestsAndTheirTracebacks(ClearHiddenTests):
    """Remove hidden tests from feedback, including from the error messages of those cells.

    IPython prints the lines around the failing line of a cell, so the traceback of a failed
    test cell would show its hidden tests. In a cell that had hidden tests the traceback is
    cut down to the error's name and message (our checkers' messages explain the mistake).
    """

    def preprocess_cell(self, cell, resources, cell_index):
        had_hidden_tests = self.begin_test_delimeter in cell.source
        cell, resources = super().preprocess_cell(cell, resources, cell_index)
        if had_hidden_tests and cell.cell_type == "code":
            for output in cell.outputs:
                if output.output_type == "error":
                    output.traceback = [f"\x1b[0;31m{output.ename}\x1b[0m: {output.evalue}"]
        return cell, resources


class RemoveHiddenTestLines(NbGraderPreprocessor):
    """Drop lines of hidden tests from every output of the feedback notebook."""

    def preprocess(self, nb, resources):
        from nbgrader.api import Gradebook

        info = resources.get("nbgrader", {})
        sources = []
        try:
            with Gradebook(info["db_url"]) as gb:
                notebook = gb.find_notebook(info["notebook"], info["assignment"])
                sources = [c.source for c in notebook.source_cells]
        except Exception as error:  # no gradebook entry: fall back to what the notebook has
            self.log.warning("Hidden tests not found in the gradebook (%s); using the notebook's cells", error)
        sources += [c.source for c in nb.cells]
        self.hidden = hidden_lines(sources)
        return super().preprocess(nb, resources)

    def preprocess_cell(self, cell, resources, index):
        if cell.cell_type != "code" or not self.hidden:
            return cell, resources
        for output in cell.get("outputs", []):
            for key in ("text", "evalue", "traceback", "data"):
                if key in output:
                    output[key] = _scrub_value(output[key], self.hidden)
        return cell, resources


# Feedback shows outputs in <pre>, which never wraps: a long checker message or traceback line
# ran off the right edge. These rules wrap every output line at the page's edge (long words too).
WRAP_CSS = """
/* Long lines of output (a checker's message, a traceback, a warning) wrap at the page's edge. */
div.output_area pre, div.output_subarea pre, div.output_text pre {
  white-space: pre-wrap;
  overflow-wrap: anywhere;
  word-break: normal;
}
div.output_subarea { max-width: 100%; overflow-x: hidden; }
"""


class WrapLongOutputLines(NbGraderPreprocessor):
    """Add :data:`WRAP_CSS` to the feedback page (runs after nbconvert's CSSHTMLHeaderPreprocessor).

    >>> resources = {"inlining": {"css": ["body {}"]}}
    >>> _ = WrapLongOutputLines().preprocess(None, resources)
    >>> resources["inlining"]["css"][-1] == WRAP_CSS
    True
    """

    def preprocess(self, nb, resources):
        css = resources.setdefault("inlining", {}).setdefault("css", [])
        if isinstance(css, str):
            css = resources["inlining"]["css"] = [css]
        if WRAP_CSS not in css:
            css.append(WRAP_CSS)
        return nb, resources
