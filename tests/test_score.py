"""A test cell scores by its check."""

import doctest

import nbformat
import pytest

from grading import notes, score


def test_doctests():
    assert doctest.testmod(score).failed == 0


def _test_cell(*outputs):
    cell = nbformat.v4.new_code_cell("check(...)", metadata={"nbgrader": {"grade": True, "solution": False,
                                                                          "points": 2, "grade_id": "t"}})
    cell.outputs = [nbformat.from_dict(o) for o in outputs]
    return cell


def _stream(name, text):
    return {"output_type": "stream", "name": name, "text": text}


def _value(text):
    return {"output_type": "execute_result", "data": {"text/plain": text}, "metadata": {}, "execution_count": 4}


ERROR = {"output_type": "error", "ename": "CheckFailed", "evalue": "double(3) should be 6.", "traceback": []}


@pytest.mark.parametrize("outputs, before, after", [
    ([_value("'ok'"), ERROR], 2.0, 0.0),   # nbgrader alone: full points before it reaches the error
    ([_value("99")], "error", 2.0),        # nbgrader alone: a number above the points stops grading
    ([_value("1")], 1.0, 2.0),             # nbgrader alone: that number is the score
    ([_stream("stderr", "WARNING:root:slow\n")], 0.0, 2.0),
    ([_stream("stderr", "WARNING:root:slow\n"), ERROR], 0.0, 0.0),
    ([_stream("stdout", "Well done!\n")], 2.0, 2.0),
])
def test_a_test_scores_by_its_check_alone(outputs, before, after):
    from nbgrader.utils import determine_grade

    cell = _test_cell(*outputs)
    try:
        plain = determine_grade(cell)[0]
    except ValueError:
        plain = "error"
    assert plain == before  # what nbgrader 0.9.6 does without this step
    score.score_by_check(cell)
    assert determine_grade(cell)[0] == after
    nbformat.validate(nbformat.v4.new_notebook(cells=[cell]))


def test_warnings_are_marked_and_kept_in_order():
    cell = _test_cell(_stream("stderr", "one\n"), _stream("stderr", "two\n"), _stream("stdout", "ok\n"),
                      _stream("stderr", "three\n"))
    assert score.score_by_check(cell) is False
    assert [(o.name, o.text) for o in cell.outputs] == [
        ("stdout", score.WARNING_NOTE + "one\ntwo\n"), ("stdout", "ok\n"), ("stdout", score.WARNING_NOTE + "three\n")]


def test_only_test_cells_change_and_a_displayed_value_is_noted():
    nb = nbformat.v4.new_notebook()
    answer = nbformat.v4.new_code_cell("double(3)", metadata={"nbgrader": {"grade": False, "solution": True,
                                                                           "grade_id": "ex1"}})
    answer.outputs = [nbformat.from_dict(_value("6")), nbformat.from_dict(_stream("stderr", "x\n"))]
    nb.cells = [answer, _test_cell(_value("'ok'"))]
    score.ScoreTestsByTheirChecks().preprocess(nb, {})
    assert [o.output_type for o in nb.cells[0].outputs] == ["execute_result", "stream"]
    assert nb.cells[1].outputs[0].output_type == "display_data"
    assert notes.notes_of(nb) == [{"kind": "displayed-value", "detail": score.DISPLAYED_VALUE, "cell": "t"}]
