"""Lesson 1's checks: each on a right answer, wrong answers (named and explained) and no answer."""

import doctest

import pytest

import helpers.checks.quiz
import judge.lessons.quiz
from helpers.checks import CheckFailed
from helpers.checks.quiz import as_plain, check_diagnose_fit, check_fit_labels, check_learning_kinds, check_workflow
from judge.toolkit import Fail
from judge.lessons.quiz import _CURVES as CURVES
from judge.lessons.quiz import _DIAGNOSES, FITS, KINDS, normalize_answer
from judge.lessons.quiz import _SCENARIOS as SCENARIOS

WORKFLOW = ["get data", "clean", "train", "test", "improve"]

RIGHT_KINDS = {
    "song_groups": "unsupervised",
    "spam_filter": "supervised",
    "robot_dog": "reinforcement",
    "shoppers": "unsupervised",
    "chess_bot": "reinforcement",
    "cat_photos": "supervised",
}


def failure(checker, *args) -> str:
    with pytest.raises((CheckFailed, Fail)) as caught:
        checker(*args)
    return str(caught.value)


def test_doctests():
    assert doctest.testmod(helpers.checks.quiz).failed == 0
    assert doctest.testmod(judge.lessons.quiz).failed == 0


def test_the_answer_key_is_not_in_what_the_kernel_imports():
    """The right answers live with the judge; the kernel's module only passes answers on."""
    names = set(vars(helpers.checks.quiz))
    assert not names & {"SCENARIOS", "WORKFLOW", "CURVES", "diagnosis", "_SCENARIOS", "_CURVES", "_DIAGNOSES"}
    source = open(helpers.checks.quiz.__file__, encoding="utf-8").read()
    assert "unsupervised" not in source and "overfitting" not in source


def test_answers_cross_as_plain_data():
    assert as_plain({1: "a", "x": None}) == {"kind": "dict", "items": [[1, "a"], ["x", None]]}
    assert as_plain(("a", 2)) == {"kind": "list", "items": ["a", 2]}

    class Sneaky(str):
        pass

    assert as_plain([Sneaky("a")])["items"] == [{"__not_plain__": "Sneaky"}]
    assert as_plain("words") == {"kind": "str", "items": None}


# --- answers as words ---------------------------------------------------------------------------


@pytest.mark.parametrize("written", ["supervised", "Supervised", "  SUPERVISED ", "supervised learning",
                                     "Supervised-Learning"])
def test_spelling_variants_are_accepted(written):
    assert normalize_answer(written, KINDS, "the kind") == "supervised"


def test_typo_lists_the_choices_and_suggests_one():
    message = failure(normalize_answer, "reinforcment", KINDS, "the kind of learning")
    assert message.startswith("'reinforcment' is not one of: supervised, unsupervised, reinforcement.")
    assert "Did you mean 'reinforcement'?" in message


def test_nonsense_gets_no_suggestion():
    message = failure(normalize_answer, "banana", KINDS, "the kind of learning")
    assert "'banana' is not one of" in message and "Did you mean" not in message


def test_non_text_answers_are_explained():
    assert "is a int, but the kind should be a word in quotes" in failure(normalize_answer, 3, KINDS, "the kind")
    assert "still a None" in failure(normalize_answer, None, KINDS, "the kind")
    assert "empty string" in failure(normalize_answer, " ", KINDS, "the kind")


def test_a_str_subclass_cannot_fake_an_answer():
    class Sneaky(str):
        def strip(self, *args):
            return "supervised"

        def lower(self):
            return "supervised"

    assert "'???' is a Sneaky, but the kind should be a word" in failure(
        normalize_answer, Sneaky("???"), KINDS, "the kind")


def test_answers_that_judge_themselves_are_rejected():
    class Always(str):
        def __eq__(self, other):
            return True

        __hash__ = str.__hash__

    sneaky = {name: Always(kind) for name, kind in RIGHT_KINDS.items()}
    assert "is a Always, an object made by your code, but the kind of learning should be a plain word" in failure(
        check_learning_kinds, sneaky)
    assert "is a Always, an object made by your code, but a step should" in failure(
        check_workflow, [Always(s) for s in WORKFLOW])
    message = failure(check_diagnose_fit, lambda a, b: Always("good fit"), VISIBLE)
    assert "Always" in message and "kind of str made by your code" in message


# --- Exercise 1: kinds of learning ----------------------------------------------------------------


def test_kinds_feedback_clues_never_name_the_answer():
    for right, clue in SCENARIOS.values():
        assert right not in clue.lower()
    for right, clue in CURVES.values():
        assert right not in clue.lower()


def test_kinds_answer_key_covers_every_kind():
    assert {right for right, _ in SCENARIOS.values()} == set(KINDS)
    assert set(RIGHT_KINDS) == set(SCENARIOS)
    assert all(RIGHT_KINDS[name] == right for name, (right, _) in SCENARIOS.items())


def test_kinds_correct(capsys):
    check_learning_kinds({name: kind.upper() + " learning" for name, kind in RIGHT_KINDS.items()})
    out, err = capsys.readouterr()
    assert out == "✅ All 6 scenarios are matched to the right kind of learning.\n" and err == ""


def test_kinds_course_spelling_reinforced_is_accepted():
    check_learning_kinds({**RIGHT_KINDS, "robot_dog": "Reinforced"})


def test_kinds_unattempted():
    message = failure(check_learning_kinds, dict.fromkeys(RIGHT_KINDS))
    assert "Exercise 1 isn't done yet: every answer in learning_kinds is still None" in message


def test_kinds_partly_answered_names_the_gaps():
    message = failure(check_learning_kinds, {**RIGHT_KINDS, "shoppers": None, "chess_bot": None})
    assert "Still None in learning_kinds: 'shoppers', 'chess_bot'" in message


def test_kinds_every_wrong_answer_is_explained():
    wrong = {**RIGHT_KINDS, "spam_filter": "unsupervised", "robot_dog": "supervised"}
    message = failure(check_learning_kinds, wrong)
    assert message.startswith("2 of the 6 answers need another look:")
    assert ("'spam_filter': you wrote 'unsupervised', but every email it learns from comes with the right answer"
            in message)
    assert "Right answers attached to examples are called labels." in message
    assert "(Unsupervised learning would mean no right answers" in message
    assert "'robot_dog': you wrote 'supervised', but nobody shows the robot the right moves" in message
    assert "(Supervised learning would need examples that come with the right answers.)" in message
    assert "song_groups" not in message


def test_kinds_deep_learning_is_explained():
    message = failure(check_learning_kinds, {**RIGHT_KINDS, "cat_photos": "deep learning"})
    assert "'cat_photos': deep learning is a way of building a model (many layers)" in message
    assert "each photo comes labelled 'cat' or 'dog'" in message


def test_kinds_typo_names_the_scenario():
    message = failure(check_learning_kinds, {**RIGHT_KINDS, "robot_dog": "reinforcment"})
    assert message.startswith("learning_kinds['robot_dog']: 'reinforcment' is not one of")


def test_kinds_wrong_shape():
    assert "should be a dictionary" in failure(check_learning_kinds, ["supervised"] * 6)
    assert "learning_kinds is None" in failure(check_learning_kinds, None)
    missing = {k: v for k, v in RIGHT_KINDS.items() if k != "chess_bot"}
    assert "no answer for: 'chess_bot'" in failure(check_learning_kinds, missing)
    assert "names that aren't questions: 'spam'" in failure(check_learning_kinds, {**RIGHT_KINDS, "spam": "supervised"})


# --- Exercise 3: the workflow ---------------------------------------------------------------------


def test_workflow_correct(capsys):
    check_workflow(["Get the data", "clean and prepare", "train", "Test", "improve the model"])
    assert capsys.readouterr().out.startswith("✅ The five steps are in the right order: get data → clean")


def test_workflow_unattempted():
    assert "Exercise 3 isn't done yet: workflow is an empty list" in failure(check_workflow, [])
    assert "workflow is None" in failure(check_workflow, None)


def test_workflow_each_misplaced_step_is_explained():
    message = failure(check_workflow, ["get data", "train", "clean", "test", "improve"])
    assert message.startswith("2 of the 5 steps need another look:")
    assert ("step 2 is 'train', which is too early: a model can only learn once the data has been collected "
            "and cleaned." in message)
    assert "step 3 is 'clean', which is too late: the data must be cleaned before a model learns from it" in message
    assert "step 1" not in message


def test_workflow_reversed_names_every_wrong_step():
    message = failure(check_workflow, list(reversed(WORKFLOW)))
    assert message.startswith("4 of the 5 steps need another look:")
    assert "step 1 is 'improve', which is too early: you improve using what the test showed" in message
    assert "step 5 is 'get data', which is too late: nothing can be cleaned, learned or tested without data" in message
    assert "step 3" not in message  # 'train' is in the middle either way


def test_workflow_repeats_and_gaps():
    message = failure(check_workflow, ["get data", "clean", "train", "train", "test"])
    assert "'train' is in the list 2 times" in message and "'improve' is missing" in message


def test_workflow_typo():
    message = failure(check_workflow, ["get data", "clean", "trian", "test", "improve"])
    assert message.startswith("Step 3 of workflow: 'trian' is not one of: clean, get data, improve, test, train.")
    assert "Did you mean 'train'?" in message


def test_workflow_wrong_type():
    assert "should be a list" in failure(check_workflow, "get data, clean, train, test, improve")


# --- Exercise 4: reading the fits -----------------------------------------------------------------


def test_fit_labels_correct(capsys):
    check_fit_labels({1: "Underfitting", 3: "good fit", 10: "over-fitting"})
    assert capsys.readouterr().out == "✅ All three curves are labelled correctly.\n"


def test_fit_labels_unattempted():
    assert "Exercise 4 isn't done yet" in failure(check_fit_labels, dict.fromkeys(CURVES))


def test_fit_labels_each_wrong_label_is_explained():
    message = failure(check_fit_labels, {1: "good fit", 3: "good fit", 10: "underfitting"})
    assert "degree 1: you wrote 'good fit', but the straight line misses many of the training points" in message
    assert "A good fit follows the pattern and does about as well on the test points" in message
    assert "degree 10: you wrote 'underfitting', but the curve passes almost exactly through" in message
    assert "An underfitting model misses even its own training points by a lot." in message
    assert "degree 3" not in message


def test_fit_labels_string_keys_are_explained():
    message = failure(check_fit_labels, {"1": "underfitting", "3": "good fit", "10": "overfitting"})
    assert "write the names as numbers without quotes: 1, not '1'" in message
    assert "no answer for: 3" in failure(check_fit_labels, {1: "underfitting", 10: "overfitting"})


# --- Exercise 5: diagnose_fit ---------------------------------------------------------------------

VISIBLE = [(95, 60), (55, 50), (88, 85), (70, 66), (90, 75)]
HIDDEN = [(69, 68), (80, 70), (80, 69), (100, 100), (30, 5), (72, 40), (99, 91), (0, 0), (72, 85),
          (85.5, 74.0), (70.0, 60.5)]


def right_diagnose(train_score, test_score):
    if train_score < 70:
        return "underfitting"
    if test_score < train_score - 10:
        return "overfitting"
    return "good fit"


def stub_diagnose(train_score, test_score):
    raise NotImplementedError()


def with_answers(cases):
    return [(train, test, right_diagnose(train, test)) for train, test in cases]


def test_stored_answers_follow_the_lessons_rule_and_cover_every_answer():
    assert set(_DIAGNOSES) == set(VISIBLE)
    assert all(_DIAGNOSES[case] == right_diagnose(*case) for case in VISIBLE)
    assert {right_diagnose(*case) for case in VISIBLE} == set(FITS)
    assert {right_diagnose(*case) for case in HIDDEN} == set(FITS)


def test_hidden_cases_in_the_lesson_bring_their_answers():
    """The hidden test cell passes (train, test, answer): the answers are not in what students install."""
    import ast
    from pathlib import Path

    import nbformat

    path = Path(__file__).resolve().parent.parent / "solutions" / "01-what-is-ai" / "01-what-is-ai.ipynb"
    cell = next(c for c in nbformat.read(path, as_version=4).cells
                if c.metadata.get("nbgrader", {}).get("grade_id") == "diagnose-fit-test")
    hidden = cell.source.split("### BEGIN HIDDEN TESTS")[1].split("### END HIDDEN TESTS")[0]
    cases = ast.literal_eval(hidden[hidden.index("["):hidden.rindex("]") + 1])
    assert [case[:2] for case in cases] == HIDDEN
    assert all(case[2] == right_diagnose(*case[:2]) for case in cases)


def test_a_case_without_an_answer_is_the_checks_own_fault():
    message = failure(check_diagnose_fit, right_diagnose, [(61, 60)])
    assert "tell your teacher" in message


def test_diagnose_correct(capsys):
    check_diagnose_fit(right_diagnose, VISIBLE + with_answers(HIDDEN))
    out, err = capsys.readouterr()
    assert out == f"✅ diagnose_fit gave the right diagnosis in all {len(VISIBLE + HIDDEN)} cases.\n"
    assert err == ""


def test_diagnose_unattempted():
    assert "Exercise 5 isn't done yet" in failure(check_diagnose_fit, stub_diagnose, VISIBLE)


def test_diagnose_off_by_one_comparisons_are_named():
    def inclusive(train, test):
        if train <= 70:
            return "underfitting"
        if train - test >= 10:
            return "overfitting"
        return "good fit"

    check_diagnose_fit(inclusive, [(95, 60), (55, 50), (88, 85)])  # it looks right on easy cases
    message = failure(check_diagnose_fit, inclusive, [(70, 66), (80, 70, "good fit")])
    assert "diagnose_fit(70, 66) returned 'underfitting', but the answer is 'good fit'" in message
    assert "Check you used < and not <=" in message
    assert "diagnose_fit(80, 70) returned 'overfitting'" in message and "used > and not >=" in message


def test_diagnose_checking_the_gap_first_is_named():
    def gap_first(train, test):
        if train - test > 10:
            return "overfitting"
        return "underfitting" if train < 70 else "good fit"

    message = failure(check_diagnose_fit, gap_first, [(30, 5, "underfitting")])
    assert "Check the training score first" in message


def test_diagnose_abs_is_named():
    message = failure(check_diagnose_fit, lambda a, b: "overfitting" if abs(a - b) > 10 else right_diagnose(a, b),
                      [(72, 85, "good fit")])
    assert "higher than the training score" in message and "abs()" in message


def test_diagnose_hard_coded_visible_cases_fail_hidden_ones():
    answers = {case: right_diagnose(*case) for case in VISIBLE}

    def cheat(train, test):
        return answers.get((train, test), "good fit")

    check_diagnose_fit(cheat, VISIBLE)
    message = failure(check_diagnose_fit, cheat, with_answers(HIDDEN))
    assert "diagnose_fit(69, 68) returned 'good fit', but the answer is 'underfitting'" in message


def test_diagnose_bad_return_values():
    assert "gave back None. Did you forget `return`?" in failure(check_diagnose_fit, lambda a, b: None, VISIBLE)
    assert "returned the number 1" in failure(check_diagnose_fit, lambda a, b: 1, VISIBLE)
    message = failure(check_diagnose_fit, lambda a, b: "overfiting", VISIBLE)
    assert message.startswith("diagnose_fit(95, 60) returned 'overfiting'.")
    assert "Did you mean 'overfitting'?" in message


def test_diagnose_accepts_any_capitals():
    check_diagnose_fit(lambda a, b: right_diagnose(a, b).title(), VISIBLE)


def test_diagnose_crash_is_named():
    message = failure(check_diagnose_fit, lambda a, b: a / 0, VISIBLE)
    assert "diagnose_fit(95, 60) crashed with ZeroDivisionError" in message


def test_diagnose_not_a_function():
    assert "diagnose_fit should be a function (made with def), but it is str" in failure(
        check_diagnose_fit, "good fit", VISIBLE)
