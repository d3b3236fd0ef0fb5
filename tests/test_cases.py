"""judge.cases: declared cases are asked in order, judged by the exercise's rules, and failed in its words."""

import doctest

import pytest

import judge.cases
from judge.cases import Case, FunctionCases, which_mistake
from judge.session import LocalStudent, judge_session
from judge.toolkit import Fail, Task

DOUBLE = FunctionCases("double", wrong=lambda got, case: f"{case.label} gave {got}, not {case.expected}.")
CASES = [Case((2,), 4, label="double(2)"), Case((5,), 10, label="double(5)"), Case((0,), 0, label="double(0)")]


def verdict(cases_or_exercise, function, cases=CASES):
    exercise = cases_or_exercise

    class Check(Task):
        def run(self, student):
            exercise.run(student, cases)
            return "all right"

    return judge_session(Check(), LocalStudent({"double": function}), "Exercise 1")


def test_doctests():
    assert doctest.testmod(judge.cases).failed == 0


def test_right_answers_are_returned_in_order():
    assert DOUBLE.run(LocalStudent({"double": lambda x: 2 * x}), CASES) == [4, 10, 0]


def test_the_first_wrong_answer_fails_and_later_cases_are_not_asked():
    asked = []

    def double(x):
        asked.append(x)
        return x * x

    with pytest.raises(Fail, match=r"^double\(5\) gave 25, not 10\.$"):
        DOUBLE.run(LocalStudent({"double": double}), CASES)
    assert asked == [2, 5]


def test_read_fails_for_an_answer_of_the_wrong_kind_before_it_is_compared():
    def number(got, case):
        if type(got) is not int:
            raise Fail(f"{case.label} returned {got!r}, not a whole number.")
        return got

    exercise = FunctionCases("double", read=number, wrong=lambda got, case: "never said")
    assert verdict(exercise, lambda x: str(2 * x))["message"] == "double(2) returned '4', not a whole number."


def test_a_predicate_and_same_decide_what_is_right():
    even = [Case((3,), lambda got: got % 2 == 0, label="double(3)")]
    assert DOUBLE.run(LocalStudent({"double": lambda x: 4 * x}), even) == [12]
    close = FunctionCases("double", same=lambda got, want: abs(got - want) < 0.01, wrong=lambda got, case: "far")
    assert close.run(LocalStudent({"double": lambda x: 2 * x + 0.001}), CASES) == [4.001, 10.001, 0.001]


def test_report_lists_every_wrong_answer():
    def report(messages):
        raise Fail(" / ".join(messages))

    every = FunctionCases("double", report=report, wrong=lambda got, case: f"{case.label} gave {got}")
    assert verdict(every, lambda x: x * x)["message"] == "double(5) gave 25"
    assert verdict(every, lambda x: x + 1)["message"] == "double(2) gave 3 / double(5) gave 6 / double(0) gave 1"


def test_a_usual_mistake_is_named_when_it_gives_every_answer():
    exercise = FunctionCases("double", ask_all_first=True, mistakes={"added one": lambda x: x + 1,
                                                                     "squared": lambda x: x * x},
                             named=lambda mistake, got, case: f"You {mistake}: {case.label} gave {got}.",
                             wrong=lambda got, case: f"{case.label} gave {got}.")
    assert verdict(exercise, lambda x: x * x)["message"] == "You squared: double(5) gave 25."
    assert verdict(exercise, lambda x: x + 1)["message"] == "You added one: double(2) gave 3."
    assert verdict(exercise, lambda x: 3 * x)["message"] == "double(2) gave 6."  # no mistake gives 6, 15, 0


def test_which_mistake_skips_cases_a_mistake_gives_nothing_for():
    asked = [(Case((0,)), 7), (Case((3,)), 1.0)]
    assert which_mistake(asked, {"divided": lambda x: 3 / x if x else None}) == "divided"
    assert which_mistake(asked[:1], {"divided": lambda x: 3 / x if x else None}) is None


def test_a_stub_and_a_crash_are_the_sessions_sentences_with_the_case_hint():
    def stub(x):
        raise NotImplementedError()

    reply = verdict(DOUBLE, stub)
    assert reply["verdict"] == "notdone" and reply["message"].startswith("Exercise 1 isn't done yet")
    hinted = [Case((0,), 0, label="double(0)", hint={"ZeroDivisionError": "Zero has no half."})]
    message = verdict(DOUBLE, lambda x: 1 / x, hinted)["message"]
    assert message.startswith("double(0) crashed with ZeroDivisionError: division by zero (line")
    assert message.endswith("Zero has no half. Fix that error, run your cell again, then run this test again.")


def test_an_exercise_hint_serves_cases_without_their_own():
    exercise = FunctionCases("double", hint="Double means times two.", wrong=lambda got, case: "")
    assert "). Double means times two. Fix that error" in verdict(exercise, lambda x: x.double())["message"]


def test_each_usual_mistake_is_tried_on_every_case():
    # The first mistake agrees with the first two answers only; the second gives all three.
    exercise = FunctionCases("double", ask_all_first=True, mistakes={"squared": lambda x: x * x if x < 5 else -1,
                                                                     "cubed": lambda x: x ** 3 if x else 0},
                             named=lambda mistake, got, case: mistake, wrong=lambda got, case: "none")
    cases = [Case((0,), 0), Case((1,), 2), Case((5,), 10)]
    assert verdict(exercise, lambda x: x ** 3, cases)["message"] == "cubed"
