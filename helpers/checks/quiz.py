"""Checks for lesson 1's questions: kinds of learning, the five-step workflow, and fitting.

Each check hands your answer, as plain data, to the judge, which knows the right answers and
says what to fix. Answers are words: capitals, spaces, dashes and a trailing "learning" don't
matter, and a typo gets a message that lists the words allowed. Each check lists every wrong
answer, with why it is wrong, rather than stopping at the first:

>>> check_workflow([])  # doctest: +NORMALIZE_WHITESPACE
Traceback (most recent call last):
...
helpers.checks.CheckFailed: Exercise 3 isn't done yet: workflow is an empty list. Put the five steps in it,
first to last.
"""

from __future__ import annotations

from helpers.checks import check
from helpers.checks.client import judged, run_check
from helpers.checks.wire import plain_or_named


def as_plain(answer) -> dict:
    """``answer`` as the judge reads it: a dict as [key, value] pairs, a list or tuple as a list.

    >>> as_plain({"a": 1, 2: None})
    {'kind': 'dict', 'items': [['a', 1], [2, None]]}
    >>> as_plain(("x", "y")), as_plain(None)
    ({'kind': 'list', 'items': ['x', 'y']}, {'kind': 'NoneType', 'items': None})
    """
    if isinstance(answer, dict):
        items = [[plain_or_named(k), plain_or_named(v)] for k, v in dict.items(answer)]
        return {"kind": "dict", "items": items}
    if isinstance(answer, (list, tuple)):
        return {"kind": "list", "items": [plain_or_named(v) for v in list(answer)]}
    return {"kind": type(answer).__name__, "items": None}


def _check_answer(task: str, answer, exercise: str) -> None:
    __tracebackhide__ = True
    plain = as_plain(answer)
    run_check(task, {}, {"answer": lambda: plain}, exercise)


@judged
def check_learning_kinds(learning_kinds, *, exercise: str = "Exercise 1") -> None:
    """Check the kind of learning given for every scenario; explain each one that is wrong."""
    __tracebackhide__ = True
    _check_answer("quiz.LearningKinds", learning_kinds, exercise)


@judged
def check_workflow(workflow, *, exercise: str = "Exercise 3") -> None:
    """Check the five steps are all there, once each, in the right order."""
    __tracebackhide__ = True
    _check_answer("quiz.Workflow", workflow, exercise)


@judged
def check_fit_labels(fit_labels, *, exercise: str = "Exercise 4") -> None:
    """Check the label of each curve in the demo; explain each one that is wrong."""
    __tracebackhide__ = True
    _check_answer("quiz.FitLabels", fit_labels, exercise)


@judged
def check_diagnose_fit(diagnose_fit, cases, *, exercise: str = "Exercise 5") -> None:
    """Call ``diagnose_fit(train_score, test_score)`` on each case; explain every wrong diagnosis.

    ``cases`` are ``(train_score, test_score)`` pairs (or, in hidden tests, ``(train, test, answer)``).
    """
    __tracebackhide__ = True
    check(callable(diagnose_fit),
          f"diagnose_fit should be a function (made with def), but it is {type(diagnose_fit).__name__}.")
    plain_cases = [[float(v) if type(v) is not int else v for v in case[:2]] + list(case[2:]) for case in cases]
    run_check("quiz.DiagnoseFit", {"cases": plain_cases}, {"diagnose_fit": diagnose_fit}, exercise)
