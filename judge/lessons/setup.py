"""Lesson 0's warm-up as the judge runs it: ``average_score(scores)`` on lists of scores.

Each list goes to the student's function as a real list in their kernel; the judge then reads it
back, so a function that empties or sorts the caller's list is caught. The right answers are
worked out here, in the judge.
"""

from __future__ import annotations

import math

from judge.cases import Case, FunctionCases
from judge.toolkit import Fail, Task, plain_number


def _mean(scores: list) -> float:
    return math.fsum(scores) / len(scores) if scores else 0.0


def _diagnose(call: str, result: float, scores: list) -> str:
    """What the likely mistake is, for a wrong ``result``."""
    right, total, count = _mean(scores), math.fsum(scores), len(scores)
    if not scores:
        return f"{call} returned {result:g}, but with no scores at all the average should be 0."
    if count > 1 and math.isclose(result, total):
        return (f"{call} returned {result:g}, which is the total, not the average. "
                f"Divide the total by how many scores there are ({count}).")
    if result in (math.floor(right), round(right)):
        return (f"{call} returned {result:g}, but the average is {right:g}. Your answer was rounded "
                "down: `//` throws away the part after the decimal point; use `/` instead.")
    if (count > 1 and math.isclose(result, total / (count - 1))) or math.isclose(result, total / (count + 1)):
        return (f"{call} returned {result:g}, but the average is {right:g}: you divided by the "
                f"wrong number. There are {count} scores, so divide the total by {count} (len(scores)).")
    if math.isclose(result, scores[0]) or math.isclose(result, scores[-1]):
        return (f"{call} returned {result:g}, which is just one of the scores. The average uses "
                f"all of them: add them all up ({total:g}), then divide by {count}.")
    return (f"{call} returned {result:g}, but the average is {total:g} ÷ {count} = {right:g}. "
            "Check your working, and remember it must work for any list, not only the ones in this test.")


def _shown(scores: list) -> str:
    text = repr(scores)
    return text if len(text) <= 60 else text[:40] + ", ...]"


# A crash on the empty list is nearly always a division by its length (or statistics.mean).
EMPTY_LIST_HINT = ("An empty list has no scores to divide by: the task says to return 0 for an empty list, "
                   "so check for that first, for example with `if len(scores) == 0:`.")


def _ask(student, case: Case):
    """``average_score`` on the list of one case, handed over as a real list that must not change."""
    scores = case.args[0]
    given = student.keep(list(scores))
    result = student.call("average_score", given, label=case.label, hint=case.hint)
    after = student.value(given)
    if after != scores:
        emptied = "emptied" if after == [] else f"changed (it became {_shown(after)})"
        raise Fail(f"{case.label} {emptied} the list it was given. A function that works out an answer "
                   "should leave its input as it was: the code that called it still needs the scores. "
                   "Work on a copy (list(scores)) or just read the list without changing it.")
    return result


AVERAGE_SCORE = FunctionCases(
    "average_score", ask=_ask,
    read=lambda result, case: plain_number(result, case.label),
    same=lambda result, right: math.isclose(result, right, rel_tol=1e-9, abs_tol=1e-9),
    wrong=lambda result, case: _diagnose(case.label, result, case.args[0]))


class AverageScore(Task):
    """``average_score(scores)`` on every list in ``cases``; the first mistake is named."""

    name = "setup.AverageScore"

    def run(self, student):
        cases = [list(case) for case in self.params.get("cases", [])]
        if not cases:
            raise Fail("This check needs at least one list of scores.")
        AVERAGE_SCORE.run(student, [Case((scores,), _mean(scores), label=f"average_score({_shown(scores)})",
                                         hint=None if scores else EMPTY_LIST_HINT) for scores in cases])
        return f"average_score gave the right answer for all {len(cases)} lists of scores."
