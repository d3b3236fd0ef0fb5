"""Hidden tests never reach feedback, even when a notebook prints them itself.

The whole feedback run (``nbgrader generate_feedback``) is in tests/test_hostile.py and
tests/test_term.py.
"""

import doctest

from nbformat.v4 import new_code_cell, new_notebook, new_output

from grading import feedback
from grading.feedback import REMOVED, RemoveHiddenTestLines, hidden_lines, scrub

TEST_CELL = "check(f(3) == 6)\n### BEGIN HIDDEN TESTS\ncheck(\n    f(-4) == -8, 'secret')\n### END HIDDEN TESTS"


def test_doctests():
    assert doctest.testmod(feedback).failed == 0


def test_only_lines_nothing_else_shows_are_secret():
    assert hidden_lines([TEST_CELL]) == {"f(-4) == -8, 'secret')"}  # "check(" is part of a visible line


def test_printed_hidden_tests_are_removed_line_by_line():
    hidden = hidden_lines([TEST_CELL])
    printed = "ok\n### BEGIN HIDDEN TESTS\n    f(-4) == -8, 'secret')\nall done"
    assert scrub(printed, hidden) == f"ok\n{REMOVED}\n{REMOVED}\nall done"
    assert scrub("nothing to see", hidden) == "nothing to see"


def test_the_preprocessor_cleans_every_kind_of_output(tmp_path):
    nb = new_notebook(cells=[new_code_cell(TEST_CELL, outputs=[
        new_output("stream", name="stdout", text="f(-4) == -8, 'secret')\n"),
        new_output("error", ename="CheckFailed", evalue="no", traceback=["x", "    f(-4) == -8, 'secret')"]),
        new_output("execute_result", data={"text/plain": "f(-4) == -8, 'secret')"}, execution_count=1),
    ])])
    nb, _ = RemoveHiddenTestLines().preprocess(nb, {"nbgrader": {"db_url": f"sqlite:///{tmp_path / 'empty.db'}",
                                                               "notebook": "x", "assignment": "x"}})
    outputs = nb.cells[0].outputs
    assert outputs[0].text == REMOVED + "\n"
    assert outputs[1].traceback == ["x", REMOVED]
    assert outputs[2].data["text/plain"] == REMOVED
