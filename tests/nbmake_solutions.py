"""What the course asks of a solution notebook's run, on top of nbmake's (``pytest --nbmake solutions/``).

nbmake runs each notebook top to bottom in its own folder and fails on a cell that fails, except
a cell tagged ``raises-exception``: every exercise and test cell carries that tag, so that Run All
carries on past an unfinished exercise in the student's copy. In a solution no cell may fail,
and a test cell must stay quiet: no word on stderr (every student would see it as a warning, and
nbgrader without the course's grading step scores such a cell 0) and no value shown on its last
line (nbgrader reads a number there as the score). tests/conftest.py gives nbmake's items for
solutions/ this class.
"""

from __future__ import annotations

from pathlib import Path

from nbmake.nb_run import NotebookRun
from nbmake.pytest_items import NotebookFailedException, NotebookItem


class SolutionNotClean(Exception):
    """A solution notebook ran to the end, but a cell failed or a test cell was not quiet."""


def nbgrader_meta(cell) -> dict:
    return cell.metadata.get("nbgrader", {})


def is_test_cell(cell) -> bool:
    meta = nbgrader_meta(cell)
    return cell.cell_type == "code" and bool(meta.get("grade")) and not meta.get("solution")


def describe(cell) -> str:
    name = nbgrader_meta(cell).get("grade_id") or (cell.source.strip().splitlines() or ["(empty)"])[0][:60]
    return f"cell {name!r}"


def problems(notebook) -> list[str]:
    """What is wrong with a solution notebook that has run: failing cells, noisy test cells."""
    found = []
    for cell in notebook.cells:
        for output in cell.get("outputs", []):
            if output.output_type == "error":
                found.append(f"{describe(cell)} fails: {output.ename}: {output.evalue}")
        if is_test_cell(cell):
            for output in cell.outputs:
                if output.output_type == "stream" and output.name == "stderr":
                    found.append(f"{describe(cell)} writes to stderr (students see it as a warning; plain nbgrader "
                                 f"scores it 0): {output.text[:300]!r}")
                if output.output_type == "execute_result":
                    found.append(
                        f"{describe(cell)} shows a value on its last line: nbgrader reads a number there as "
                        "the cell's score (and stops grading a student when it is above the points); end "
                        "the cell with a check, or put `;` after the last line"
                    )
    return found


class SolutionRun(NotebookItem):
    """nbmake's run of one solution notebook, then the checks above on the cells it ran."""

    def runtest(self):
        option = self.config.option
        result = NotebookRun(Path(self.filename), option.nbmake_timeout, verbose=bool(option.verbose),
                             kernel=option.nbmake_kernel).execute()
        if result.error is not None:
            raise NotebookFailedException(result)
        found = problems(result.nb)
        if found:
            raise SolutionNotClean(f"solutions/{Path(self.filename).stem}:\n" + "\n".join(found))

    def repr_failure(self, excinfo, style=None):
        if excinfo.errisinstance(SolutionNotClean):
            return str(excinfo.value)
        return super().repr_failure(excinfo, style)
