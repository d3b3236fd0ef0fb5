import doctest
import json
import os
import stat

import numpy as np
import pytest

import helpers.results
from helpers.results import FILE_NAME, ResultsError, curves, gather_results, plot_results, save_results


@pytest.fixture
def course(tmp_path, monkeypatch):
    """A course folder with lesson folders side by side; the current folder is 07-q-learning."""
    for name in ("03-cartpole-logic", "07-q-learning", "13-analysis"):
        (tmp_path / name).mkdir()
    monkeypatch.chdir(tmp_path / "07-q-learning")
    return tmp_path


def test_doctests():
    assert doctest.testmod(helpers.results).failed == 0


def test_save_writes_plain_json_beside_the_notebook(course, capsys):
    path = save_results("07-q-learning", scores=np.array([0, 1, 1]), settings={"discount": np.float64(0.95)},
                        games=np.int64(3), game="FrozenLake-v1")
    assert path == course / "07-q-learning" / FILE_NAME
    record = json.loads(path.read_text())
    assert record["lesson"] == "07-q-learning"
    assert record["values"] == {"scores": [0, 1, 1], "settings": {"discount": 0.95}, "games": 3,
                                "game": "FrozenLake-v1"}
    assert type(record["values"]["games"]) is int
    assert '  "scores": [0, 1, 1],\n' in path.read_text()  # one line per value keeps the file short
    assert "Saved 4 results of 07-q-learning" in capsys.readouterr().out


def test_saving_again_adds_and_replaces(course):
    save_results("07-q-learning", a=1, b=2)
    save_results("07-q-learning", b=3)
    values = json.loads((course / "07-q-learning" / FILE_NAME).read_text())["values"]
    assert values == {"a": 1, "b": 3}


def test_a_broken_old_file_is_replaced(course):
    (course / "07-q-learning" / FILE_NAME).write_text("{not json")
    save_results("07-q-learning", a=1)
    assert json.loads((course / "07-q-learning" / FILE_NAME).read_text())["values"] == {"a": 1}


@pytest.mark.parametrize("bad, words", [
    ({"agent": object()}, "agent is object, which cannot be saved"),
    ({"f": print}, "f is builtin_function_or_method"),
    ({"x": float("nan")}, "x is nan, which is not a usable number"),
    ({"d": {1: 2}}, "the names in a saved dictionary must be text"),
    ({"curve": [1, 2, {3}]}, "curve[2] is set"),
    ({"long": list(range(20_001))}, "save fewer"),
    ({}, "Nothing to save"),
])
def test_values_that_cannot_be_saved_are_named(course, bad, words):
    with pytest.raises(ResultsError, match=None) as error:
        save_results("07-q-learning", **bad)
    assert words in str(error.value)
    assert not (course / "07-q-learning" / FILE_NAME).exists()


@pytest.mark.parametrize("lesson", ["Lesson 7", 7, "", "q-learning"])
def test_the_lesson_must_be_a_folder_name(course, lesson):
    with pytest.raises(ResultsError, match="such as '07-q-learning'"):
        save_results(lesson, a=1)


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="needs a folder root cannot write to")
def test_a_read_only_folder_is_reported_not_raised(course, capsys):
    folder = course / "07-q-learning"
    folder.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        assert save_results("07-q-learning", a=1) is None
    finally:
        folder.chmod(stat.S_IRWXU)
    out = capsys.readouterr().out
    assert "Could not save the results" in out and "works as before" in out
    assert not (folder / FILE_NAME).exists()


def test_a_denied_write_is_reported_not_raised(course, capsys, monkeypatch):
    def denied(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(type(course), "write_text", denied)
    assert save_results("07-q-learning", a=1) is None
    assert "Could not save the results" in capsys.readouterr().out


def test_gather_finds_saved_lessons_and_names_the_missing_ones(course):
    save_results("07-q-learning", scores=[0, 0, 1, 1], settings={"discount": 0.95})
    gathered = gather_results(course)
    assert gathered.found == {"07-q-learning": {"scores": [0, 0, 1, 1], "settings": {"discount": 0.95}}}
    missing = dict(gathered.missing)
    assert missing[3] == "03-cartpole-logic has no results.json yet"
    assert missing[4] == "no folder 04-... beside this lesson's folder"
    assert 7 not in missing and 13 not in missing
    assert ("07-q-learning", "settings: discount", "0.95") in gathered.rows()
    text = str(gathered)
    assert "07-q-learning" in text and "03 (03-cartpole-logic has no results.json yet)" in text
    assert "<table>" in gathered._repr_html_()


def test_gather_with_nothing_saved_says_what_to_run(course):
    gathered = gather_results(course)
    assert gathered.found == {}
    assert str(gathered).startswith("No saved results found yet.")
    assert "Run those lessons to the end" in str(gathered)
    fig = plot_results(gathered)
    assert "No learning curves saved yet" in fig.axes[0].texts[0].get_text()


def test_a_damaged_file_is_named_and_the_rest_still_gathered(course):
    save_results("07-q-learning", a=1)
    (course / "03-cartpole-logic" / FILE_NAME).write_text("[1, 2")
    gathered = gather_results(course)
    assert list(gathered.found) == ["07-q-learning"]
    (path, what), = gathered.problems
    assert path.endswith(os.path.join("03-cartpole-logic", FILE_NAME))
    assert "is damaged" in what and "Delete it and run lesson 03-cartpole-logic again" in what
    assert 3 not in dict(gathered.missing)  # named once, as damaged


def test_a_file_of_the_wrong_shape_counts_as_damaged(course):
    (course / "03-cartpole-logic" / FILE_NAME).write_text(json.dumps({"lesson": "03", "values": [1]}))
    assert "is damaged" in gather_results(course).problems[0][1]


def test_a_course_folder_that_does_not_exist_is_named(tmp_path):
    gathered = gather_results(tmp_path / "nowhere")
    assert "cannot look into this folder" in gathered.problems[0][1]
    assert len(gathered.missing) == len(helpers.results.EXPECTED_LESSONS)


def test_plot_has_one_panel_per_curve(course, monkeypatch):
    save_results("07-q-learning", learning_curve=[0, 1] * 50, scores=[3, 4, 5], settings={"discount": 0.95},
                 average=0.5, flag_curve=[True, False])
    monkeypatch.chdir(course / "03-cartpole-logic")
    save_results("03-cartpole-logic", other_curve=[1.5, 2.5, 3.0])
    gathered = gather_results(course)
    assert list(curves(gathered)) == ["03-cartpole-logic: other_curve", "07-q-learning: learning_curve"]
    fig = plot_results(gathered)
    assert [ax.get_title() for ax in fig.axes] == list(curves(gathered))
    assert list(fig.axes[1].lines[0].get_ydata()) == [0, 1] * 50
    assert fig._repr_png_().startswith(b"\x89PNG")


def test_describe_shortens_long_curves():
    assert helpers.results.describe([1, 2, 3]) == "[1, 2, 3]"
    assert helpers.results.describe(list(range(10))) == "10 values: first 0, last 9, lowest 0, highest 9, average 4.5"


def test_gather_looks_nowhere_during_grading(course, monkeypatch):
    save_results("07-q-learning", a=1)
    monkeypatch.setattr(helpers.results.builtins, "__grading_guard__", object(), raising=False)
    gathered = gather_results(course)
    assert gathered.found == {} and gathered.missing == []
    assert "being graded" in gathered.problems[0][1]


def test_expected_lessons_are_exactly_the_lessons_that_save_results():
    """Lesson 13 names the lessons with no saved results yet: the list must match the lessons."""
    import re
    from pathlib import Path

    import nbformat

    saving = set()
    for path in sorted((Path(__file__).resolve().parents[1] / "solutions").glob("*/*.ipynb")):
        nb = nbformat.read(path, as_version=4)
        for cell in nb.cells:
            graded = cell.metadata.get("nbgrader", {}).get("grade") or cell.metadata.get("nbgrader", {}).get("solution")
            if cell.cell_type == "code" and not graded and re.search(r"save_results\(\s*\"" + path.stem, cell.source):
                saving.add(int(path.stem[:2]))
    assert saving == set(helpers.results.EXPECTED_LESSONS)
