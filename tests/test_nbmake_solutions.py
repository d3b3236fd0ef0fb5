"""The checks nbmake's runs of solutions/ get: no cell fails, tagged or not, and test cells stay quiet."""

import nbformat
from nbformat.v4 import new_code_cell, new_notebook, new_output

from nbmake_solutions import problems

TAGS = {"tags": ["raises-exception"]}


def cell(grade_id, outputs, *, test=True):
    meta = {"nbgrader": {"grade_id": grade_id, "grade": test, "solution": not test, "points": 1}, **TAGS}
    return new_code_cell("check()", metadata=meta, outputs=outputs)


def test_a_clean_run_has_no_problems():
    passed = cell("agent-test", [new_output("stream", text="✅ ok\n")])
    assert problems(new_notebook(cells=[cell("agent", [], test=False), passed])) == []


def test_a_failing_tagged_cell_is_named_though_nbmake_lets_it_pass():
    error = new_output("error", ename="CheckFailed", evalue="the pole fell", traceback=[])
    assert problems(new_notebook(cells=[cell("agent-test", [error])])) == [
        "cell 'agent-test' fails: CheckFailed: the pole fell"]


def test_a_test_cell_that_writes_to_stderr_or_shows_a_value_is_named():
    noisy = cell("agent-test", [new_output("stream", name="stderr", text="warning\n"),
                                new_output("execute_result", data={"text/plain": "7"}, execution_count=1)])
    found = problems(nbformat.from_dict(new_notebook(cells=[noisy])))
    assert len(found) == 2
    assert found[0] == ("cell 'agent-test' writes to stderr (students see it as a warning; plain nbgrader scores "
                        "it 0): 'warning\\n'")
    assert found[1].startswith("cell 'agent-test' shows a value on its last line")


def test_an_exercise_cell_may_print_to_stderr():
    exercise = cell("agent", [new_output("stream", name="stderr", text="x")], test=False)
    assert problems(new_notebook(cells=[exercise])) == []
