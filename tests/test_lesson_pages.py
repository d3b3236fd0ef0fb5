"""The website's lesson-page maker (jupyter_book/_ext/lesson_pages.py), without a browser.

It must drop what a static page cannot or must not show (tracebacks from stubs, stderr, live
widgets), keep everything else, and say when a lesson has an error that is a real bug.
"""

from __future__ import annotations

import doctest
import sys
from pathlib import Path

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook, new_output
from sphinx.errors import ExtensionError

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "jupyter_book" / "_ext"))
import lesson_pages  # noqa: E402 (the book's own Sphinx extension, found on the path above)

LINK = "../../student-guide.html#open-a-lesson-in-jupyterlab"


def _cell(source: str, outputs: list, nbgrader: dict | None = None):
    cell = new_code_cell(source, outputs=outputs)
    if nbgrader:
        cell.metadata["nbgrader"] = nbgrader
    return cell


def _error(name: str, message: str = "boom"):
    return new_output("error", ename=name, evalue=message, traceback=[f"{name}: {message}"])


EXERCISE = {"solution": True, "grade": False, "grade_id": "ex1"}
TEST = {"solution": False, "grade": True, "grade_id": "ex1-test", "points": 2}


def test_doctests():
    assert doctest.testmod(lesson_pages).failed == 0


def test_find_lessons_in_course_order(tmp_path):
    for name in ("10-later", "02-cartpole", "00-start", "notes", "03-x"):
        (tmp_path / name).mkdir()
        if name != "03-x":
            (tmp_path / name / f"{name}.ipynb").write_text("{}")
    (tmp_path / "03-x" / "other.ipynb").write_text("{}")  # not named after its folder
    assert [p.stem for p in lesson_pages.find_lessons(tmp_path)] == ["00-start", "02-cartpole", "10-later"]


def test_expected_errors_are_dropped_silently():
    nb = new_notebook(cells=[
        _cell("def act(s):\n    raise NotImplementedError()", [_error("NotImplementedError")], EXERCISE),
        _cell("check(act)", [_error("CheckFailed", "Exercise 1 isn't done yet")], TEST),
    ])  # fmt: skip
    assert lesson_pages.clean_for_page(nb, LINK, "Open") == []
    assert [c.outputs for c in nb.cells] == [[], []]


def test_unexpected_errors_are_dropped_and_reported():
    nb = new_notebook(cells=[
        _cell("print('hi')\n1/0", [new_output("stream", name="stdout", text="hi\n"), _error("ZeroDivisionError")]),
        _cell("check(act)", [_error("NameError", "name 'act' is not defined")], TEST),
        _cell("act(1)", [_error("CheckFailed")], EXERCISE),
    ])  # fmt: skip
    problems = lesson_pages.clean_for_page(nb, LINK, "Open")
    assert problems == [
        "cell 1 (demo cell) raised ZeroDivisionError: boom",
        "cell 2 (test cell) raised NameError: name 'act' is not defined",
        "cell 3 (exercise cell) raised CheckFailed: boom",
    ]
    assert nb.cells[0].outputs == [new_output("stream", name="stdout", text="hi\n")]
    assert nb.cells[1].outputs == [] and nb.cells[2].outputs == []


def test_stderr_is_dropped_and_progress_bars_keep_their_last_state():
    nb = new_notebook(cells=[
        _cell("train()", [
            new_output("stream", name="stdout", text="Training:   0%|\rTraining:  50%|"),
            new_output("stream", name="stdout", text="\rTraining: 100%|\ndone\n"),
            new_output("stream", name="stderr", text="UserWarning: something\n"),
        ]),
        _cell("check(x)", [new_output("stream", name="stderr", text="oops\n")], TEST),
    ])  # fmt: skip
    problems = lesson_pages.clean_for_page(nb, LINK, "Open")
    assert nb.cells[0].outputs == [new_output("stream", name="stdout", text="Training: 100%|\ndone\n")]
    assert problems == ["cell 2 (test cell) writes to stderr, which scores it 0 in nbgrader"]


def _widget_notebook():
    view = {"model_id": "box", "version_major": 2, "version_minor": 0}
    plot = new_output("display_data", data={"image/png": "iVBORw0KGgo=", "text/plain": "<Figure>"})
    state = {
        "box": {"model_name": "VBoxModel", "state": {
            "_model_name": "VBoxModel",
            "children": ["IPY_MODEL_slider", "IPY_MODEL_out", "IPY_MODEL_curve", "IPY_MODEL_empty"]}},
        "slider": {"model_name": "FloatSliderModel", "state": {
            "_model_name": "FloatSliderModel", "description": "alpha:", "value": 0.5}},
        "out": {"model_name": "OutputModel", "state": {"_model_name": "OutputModel", "outputs": [plot],
                                                       "_view_name": "OutputView"}},
        "curve": {"model_name": "ImageModel", "state": {"_model_name": "ImageModel", "format": "png", "value": {}},
                  "buffers": [{"data": "iVBORw0KGgoAAAA=", "encoding": "base64", "path": ["value"]}]},
        "empty": {"model_name": "ImageModel", "state": {"_model_name": "ImageModel", "format": "png"},
                  "buffers": [{"data": "", "encoding": "base64", "path": ["value"]}]},
        "unused": {"model_name": "IntSliderModel", "state": {
            "_model_name": "IntSliderModel", "description": "other", "value": 1}},
    }
    output = new_output("display_data", data={lesson_pages.WIDGET_VIEW: view,
                                              "text/plain": "VBox(children=(FloatSlider(...)))"})
    nb = new_notebook(cells=[_cell("explorer()", [output])])
    nb.metadata["widgets"] = {lesson_pages.WIDGET_STATE: {"state": state, "version_major": 2, "version_minor": 0}}
    return nb, plot


def test_a_widget_becomes_a_note_and_what_it_showed():
    nb, plot = _widget_notebook()
    assert lesson_pages.clean_for_page(nb, LINK, "Open the lesson in JupyterLab") == []
    note, shown, curve = nb.cells[0].outputs  # the empty picture is left out
    html = note.data["text/html"]
    assert "lesson-widget-note" in html and "JupyterLab" in html
    assert f'href="{LINK}"' in html
    assert "<strong>alpha</strong> (0.5)" in html and "other" not in html  # only this widget's controls
    assert shown == plot
    assert curve.data == {"image/png": "iVBORw0KGgoAAAA="}
    assert "widgets" not in nb.metadata  # or myst-nb would load widget scripts from the web
    assert "VBox(" not in nbformat.writes(nb)


def test_a_widget_without_saved_state_still_becomes_a_note():
    output = new_output("display_data", data={lesson_pages.WIDGET_VIEW: {"model_id": "gone"},
                                              "text/plain": "IntSlider(value=3)"})
    nb = new_notebook(cells=[_cell("slider", [output])])
    lesson_pages.clean_for_page(nb, LINK, "Open")
    assert len(nb.cells[0].outputs) == 1 and "controls" in nb.cells[0].outputs[0].data["text/html"]


def test_written_answer_cells_say_where_to_write():
    answer = new_markdown_cell("YOUR ANSWER HERE")
    answer.metadata["nbgrader"] = {"solution": True, "grade": True, "grade_id": "why", "points": 1}
    prose = new_markdown_cell("## Exercise 3: why? (1 point)")
    nb = new_notebook(cells=[prose, answer])
    lesson_pages.clean_for_page(nb, LINK, "Open")
    assert nb.cells[0].source == "## Exercise 3: why? (1 point)"
    assert "double-click this cell" in nb.cells[1].source and "YOUR ANSWER HERE" not in nb.cells[1].source


def test_launch_url_needs_a_repository_and_a_hub():
    assert lesson_pages.launch_url({}, "00-start") is None
    assert lesson_pages.launch_url({"repository_url": "https://github.com/ex/course"}, "00-start") is None
    hub = lesson_pages.launch_url(
        {"repository_url": "https://github.com/ex/course", "repository_branch": "dev",
         "launch_buttons": {"jupyterhub_url": "https://hub.school.example/"}},
        "00-start",
    )  # fmt: skip
    assert hub.startswith("https://hub.school.example/hub/user-redirect/git-pull?")
    assert "branch=dev" in hub and "course%2Fnotebooks%2F00-start%2F00-start.ipynb" in hub


def test_theme_launch_buttons_point_at_the_student_notebook():
    class App:
        class config:  # noqa: N801 (a stand-in for Sphinx's config)
            lesson_pages = "lessons"
            html_theme_options = {"path_to_docs": "jupyter_book"}

    url = "https://mybinder.org/v2/gh/ex/course/main?urlpath=lab/tree/jupyter_book/lessons/02-x/02-x.ipynb"
    context = {"header_buttons": [{"type": "group", "items": [{"url": url}]}]}
    lesson_pages.fix_launch_buttons(App, "lessons/02-x/02-x", "page.html", context, None)
    assert context["header_buttons"][0]["items"][0]["url"].endswith("urlpath=lab/tree/notebooks/02-x/02-x.ipynb")
    other = {"header_buttons": [{"url": url}]}
    lesson_pages.fix_launch_buttons(App, "intro", "page.html", other, None)
    assert other["header_buttons"][0]["url"] == url  # not a lesson page: left alone


def test_a_teachers_notebook_in_notebooks_stops_the_build(tmp_path):
    leaked = tmp_path / "01-x.ipynb"
    nb = new_notebook(cells=[new_code_cell("### BEGIN SOLUTION\nx = 1\n### END SOLUTION")])
    nbformat.write(nb, leaked)
    with pytest.raises(ExtensionError, match="BEGIN SOLUTION"):
        lesson_pages._check_no_solutions(leaked)
    nbformat.write(new_notebook(cells=[new_code_cell("# YOUR CODE HERE\nraise NotImplementedError()")]), leaked)
    lesson_pages._check_no_solutions(leaked)


def test_run_lesson_runs_a_copy_and_keeps_going_after_errors(tmp_path):
    lesson = tmp_path / "05-demo"
    lesson.mkdir()
    (lesson / "data.txt").write_text("42")
    nb = new_notebook(cells=[
        new_code_cell("raise NotImplementedError()"),
        new_code_cell("open('out.txt', 'w').write('x'); print(open('data.txt').read())"),
    ])  # fmt: skip
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(nb, lesson / "05-demo.ipynb")
    ran = lesson_pages.run_lesson(lesson / "05-demo.ipynb", timeout=60)
    assert ran.cells[0].outputs[0].ename == "NotImplementedError"
    assert ran.cells[1].outputs[0].text == "42\n"  # ran in a copy of the lesson's folder
    assert not (lesson / "out.txt").exists()  # what the lesson writes is thrown away
