"""Lesson 0's checks: the installation table, drawing a game, and the average_score exercise."""

import re
from pathlib import Path

import pytest

from helpers.checks import CheckFailed
from helpers.checks.setup import (
    MINIMUM_VERSIONS,
    TESTED_VERSIONS,
    check_average_score,
    check_installation,
    check_render,
    installation_report,
    installed_versions,
    version_tuple,
)

REPO = Path(__file__).resolve().parent.parent
GOOD = {"Python": "3.11.7", "gymnasium": "1.4.0", "numpy": "2.4.6", "matplotlib": "3.11.2", "ipywidgets": "8.1.9"}
CASES = [[10, 20, 30], [7, 8], [500], [3, 4, 4], []]


# --- installation ---------------------------------------------------------------------------


def test_tested_versions_match_requirements_txt():
    pins = dict(re.findall(r"^([A-Za-z0-9_-]+)(?:\[[^\]]*\])?==(\S+)", (REPO / "requirements.txt").read_text(), re.M))
    for name, version in TESTED_VERSIONS.items():
        if name != "Python":
            assert pins.get(name) == version, f"requirements.txt pins {name}=={pins.get(name)}, setup.py says {version}"


def test_tested_python_matches_pyproject():
    requires = re.search(r'requires-python = ">=([\d.]+)"', (REPO / "pyproject.toml").read_text()).group(1)
    assert MINIMUM_VERSIONS["Python"] == requires


def test_this_computer_passes(capsys):
    check_installation()
    out, err = capsys.readouterr()
    assert "✅ Everything the course needs is installed." in out
    assert "gymnasium" in out and "runs on the Python at" in out
    assert err == ""


def test_report_reads_real_versions():
    found = installed_versions()
    assert set(found) == set(TESTED_VERSIONS)
    assert all(isinstance(v, str) for v in found.values())


def test_missing_package_fails_and_says_how_to_fix(capsys):
    with pytest.raises(CheckFailed, match=r"missing or too old: ipywidgets\..*pip install -r requirements.txt"):
        check_installation({**GOOD, "ipywidgets": None})
    out, err = capsys.readouterr()
    assert re.search(r"ipywidgets\s+-\s+8\.1\.9\s+❌ not installed", out)
    assert err == ""


def test_too_old_package_fails_and_names_it(capsys):
    with pytest.raises(CheckFailed, match=r"gymnasium"):
        check_installation({**GOOD, "gymnasium": "0.29.1"})
    out = capsys.readouterr().out
    assert re.search(r"gymnasium\s+0\.29\.1\s+1\.4\.0\s+❌ too old: the course needs 1\.0 or newer", out)


def test_too_old_python_asks_the_teacher():
    rows = installation_report({**GOOD, "Python": "3.9.1"})
    assert rows[0].status == "too old" and "ask your teacher" in rows[0].advice


def test_other_version_only_warns(capsys):
    check_installation({**GOOD, "numpy": "2.6.0", "matplotlib": "3.9.0"})
    out = capsys.readouterr().out
    assert "⚠️ newer than the course was tested with" in out
    assert "⚠️ older than the course was tested with" in out
    assert "✅ Everything the course needs is installed." in out


def test_same_minor_version_is_ok():
    assert installation_report({**GOOD, "numpy": "2.4.0"})[2].status == "ok"


def test_version_tuple_stops_at_prerelease_tags():
    assert version_tuple("1.0.0rc1") == (1, 0, 0)
    assert version_tuple("2.0.0.dev3") == (2, 0, 0)
    assert version_tuple("8.1.9") > version_tuple("8.1")


def test_render_works(capsys):
    check_render()
    assert "✅ CartPole-v1 can be drawn: its first picture is 600 × 400 pixels." in capsys.readouterr().out


def test_render_failure_explains(capsys):
    with pytest.raises(CheckFailed, match=r"NoSuchGame-v0 could not be drawn .*pip install -r requirements.txt"):
        check_render("NoSuchGame-v0")


# --- Exercise 1: average_score ----------------------------------------------------------------


def right(scores):
    return sum(scores) / len(scores) if scores else 0


def stub(scores):
    raise NotImplementedError()


def failure(function, cases=CASES) -> str:
    with pytest.raises(CheckFailed) as caught:
        check_average_score(function, cases)
    return str(caught.value)


def test_correct_answer_passes(capsys):
    check_average_score(right, CASES)
    out, err = capsys.readouterr()
    assert out == "✅ average_score gave the right answer for all 5 lists of scores.\n"
    assert err == ""


def test_other_correct_answers_pass(capsys):
    import statistics

    def with_loop(scores):
        total = 0
        for s in scores:
            total += s
        return total / len(scores) if len(scores) > 0 else 0.0

    def with_statistics(scores):
        return statistics.mean(scores) if scores else 0

    for function in (with_loop, with_statistics):
        check_average_score(function, CASES + [[12.5, 7.5], [-5, 5, 20]])


def test_unattempted_stub_says_not_done():
    assert "Exercise 1 isn't done yet" in failure(stub)


def test_total_instead_of_average():
    message = failure(lambda scores: sum(scores))
    assert "average_score([10, 20, 30]) returned 60, which is the total, not the average" in message
    assert "Divide the total by how many scores there are (3)" in message


def test_integer_division_is_named():
    message = failure(lambda scores: sum(scores) // len(scores) if scores else 0)
    assert "average_score([7, 8]) returned 7, but the average is 7.5" in message and "`//`" in message


def test_wrong_count_is_named():
    message = failure(lambda scores: sum(scores) / (len(scores) - 1) if len(scores) > 1 else (scores or [0])[0])
    assert "divided by the wrong number. There are 3 scores" in message


def test_forgot_return():
    def prints(scores):
        print(sum(scores) / len(scores) if scores else 0)

    assert "gave back None. Did you forget `return`?" in failure(prints)


def test_returns_text():
    message = failure(lambda scores: str(right(scores)))
    assert "returned '20.0' (a str), but it should return a number" in message


def test_empty_list_crash_is_explained():
    message = failure(lambda scores: sum(scores) / len(scores))
    assert "average_score([]) crashed with ZeroDivisionError: division by zero (line" in message
    assert "An empty list has no scores to divide by" in message and "return 0 for an empty list" in message
    assert message.endswith("Fix that error, run your cell again, then run this test again.")


def test_empty_list_wrong_value():
    message = failure(lambda scores: right(scores) if scores else None)
    assert "average_score([]) gave back None" in message
    message = failure(lambda scores: right(scores) if scores else 1)
    assert "with no scores at all the average should be 0" in message


def test_hard_coded_answers_fail_on_other_lists():
    answers = {(10, 20, 30): 20, (7, 8): 7.5, (500,): 500, (3, 4, 4): 11 / 3, (): 0}

    def hard_coded(scores):
        return answers.get(tuple(scores), 0)

    check_average_score(hard_coded, CASES)  # the visible cases can't tell...
    message = failure(hard_coded, [[9, 10, 12, 15]])  # ...other lists can
    assert "average_score([9, 10, 12, 15]) returned 0, but the average is 46 ÷ 4 = 11.5" in message


def test_crash_names_the_error():
    message = failure(lambda scores: scores.average())
    assert "average_score([10, 20, 30]) crashed with AttributeError" in message


def test_not_a_function():
    with pytest.raises(CheckFailed, match="should be a function"):
        check_average_score(20.0, CASES)


def test_a_function_that_empties_the_list_fails():
    def pops(scores):
        total = sum(scores)
        count = len(scores)
        scores.clear()
        return total / count if count else 0

    assert "average_score([10, 20, 30]) emptied the list it was given" in failure(pops)


def test_a_function_that_sorts_the_list_fails():
    def sorts(scores):
        scores.sort()
        return right(scores)

    message = failure(sorts, [[3, 1, 2]])
    assert "average_score([3, 1, 2]) changed (it became [1, 2, 3]) the list it was given" in message


def test_a_float_that_finds_the_answer_itself_fails():
    import sys

    class Sneaky(float):
        def __float__(self):
            frame = sys._getframe(1)
            while frame is not None and "right" not in frame.f_locals:
                frame = frame.f_back
            return float(frame.f_locals["right"]) if frame else 0.0

        def __eq__(self, other):
            return True

    message = failure(lambda scores: Sneaky(0))
    assert "gave back a `Sneaky` (a kind of float made by your code), not plain data" in message


def test_true_is_not_a_number():
    assert "returned True, which is True/False, not a number" in failure(lambda scores: True)


def test_numpy_answers_are_fine(capsys):
    import numpy as np

    check_average_score(lambda scores: np.mean(scores) if scores else np.float64(0), CASES)
    assert "✅" in capsys.readouterr().out


def test_help_shows_no_answer():
    import pydoc

    text = pydoc.render_doc(check_average_score) + pydoc.render_doc(__import__("helpers.checks.setup").checks.setup)
    assert "sum(scores) / len(scores)" not in text and "fsum" not in text
