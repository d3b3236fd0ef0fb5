"""A test cell scores by whether its check failed, whatever the code it ran displayed or logged.

nbgrader 0.9.6 reads the first value a test cell displays as its score (student code can display
one: ``sys.displayhook("ok")``) and gives 0 to a cell that wrote to stderr (a correct answer that
logs a warning). :class:`ScoreTestsByTheirChecks` runs after the notebook ran and before nbgrader
saves the scores (SaveAutoGrades).
"""

from __future__ import annotations

from nbformat.notebooknode import from_dict
from nbgrader import utils as nbutils
from nbgrader.preprocessors import NbGraderPreprocessor

from grading.notes import add_note, cell_label

DISPLAYED_VALUE = "a test cell displayed a value; it was ignored and the test was scored by its check"
WARNING_NOTE = "\u26a0\ufe0f This cell also printed a warning (it does not cost points):\n"


def is_test_cell(cell) -> bool:
    """A graded code cell that is not an answer: a test, scored by nbgrader from its outputs."""
    return cell.cell_type == "code" and nbutils.is_grade(cell) and not nbutils.is_solution(cell)


def score_by_check(cell) -> bool:
    """Leave in a test cell only outputs nbgrader cannot read as a score; True if it displayed a value.

    nbgrader 0.9.6 (``utils.determine_grade``) gives a test cell 0 if an output is an error *or
    stderr*, and stops at the first ``execute_result``: full points for text, that number for a
    number (an error for a number above the cell's points). Student code running inside the test
    can display a value (``sys.displayhook('ok')``) or log a warning, so a value becomes a plain
    display (shown, never read as a score) and stderr becomes marked stdout. Errors stay, so the
    cell scores by whether its check failed.

    >>> import nbformat
    >>> cell = nbformat.v4.new_code_cell("check(...)", metadata={"nbgrader": {"grade": True, "points": 1}})
    >>> cell.outputs = [nbformat.v4.new_output("execute_result", {"text/plain": "'ok'"}, execution_count=3),
    ...                 nbformat.v4.new_output("stream", name="stderr", text="WARNING:root:slow\\n")]
    >>> score_by_check(cell), [o.output_type for o in cell.outputs], cell.outputs[1].name
    (True, ['display_data', 'stream'], 'stdout')
    >>> nbutils.determine_grade(cell)
    (1.0, 1.0)
    """
    displayed = False
    outputs, warning = [], None
    for output in cell.get("outputs", []):
        kind = output.get("output_type")
        if kind == "stream" and output.get("name") == "stderr":
            if warning is None:
                warning = from_dict({"output_type": "stream", "name": "stdout", "text": WARNING_NOTE})
                outputs.append(warning)
            warning.text += output.get("text", "")
            continue
        warning = None
        if kind == "execute_result":
            displayed = True
            output = from_dict({"output_type": "display_data", "data": dict(output.get("data", {})),
                                "metadata": dict(output.get("metadata", {}))})
        outputs.append(output)
    cell.outputs = outputs
    return displayed


class ScoreTestsByTheirChecks(NbGraderPreprocessor):
    """A test cell scores by whether its check failed, whatever the code it ran displayed or logged.

    Runs after the notebook ran and before nbgrader saves the scores (SaveAutoGrades). A test
    that displayed a value is noted for the class report; a warning stays visible in the
    feedback, marked as costing nothing.
    """

    def preprocess(self, nb, resources):
        for index, cell in enumerate(nb.cells):
            if is_test_cell(cell) and score_by_check(cell):
                add_note(nb, "displayed-value", DISPLAYED_VALUE, cell=cell_label(cell, index))
        return nb, resources
