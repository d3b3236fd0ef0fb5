"""Exact-case exercises declared as data: the cases, the right answers, and the words for a wrong one.

In the style of Kaggle learntools' ``FunctionProblem`` (``_test_cases = [(args, expected), ...]``):
a lesson lists its :class:`Case` s, and one :class:`FunctionCases` asks the student's function for
each, reads the answer, compares it with the right one and fails with the lesson's words for the
first that is wrong (or, with ``report``, lists every wrong one). A stub and a crash are not caught
here: the judge session turns them into its one "not done" or "crashed" sentence, to which a
case's ``hint`` (or the exercise's) is added (:mod:`judge.verdicts`).

>>> from judge.session import LocalStudent
>>> double = FunctionCases("double", wrong=lambda got, case: f"{case.label} gave {got}, not {case.expected}.")
>>> cases = [Case((2,), 4, label="double(2)"), Case((5,), 10, label="double(5)")]
>>> double.run(LocalStudent({"double": lambda x: x + x}), cases)
[4, 10]
>>> double.run(LocalStudent({"double": lambda x: x * x}), cases)
Traceback (most recent call last):
...
judge.toolkit.Fail: double(5) gave 25, not 10.

A case's ``expected`` may instead be a test of the answer (any even number will do here):

>>> double.run(LocalStudent({"double": lambda x: 4 * x}), [Case((3,), lambda got: got % 2 == 0)])
[12]
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from judge.toolkit import Fail, Student


@dataclass(frozen=True)
class Case:
    """One question: the student's function called with ``args``.

    ``expected`` is the right answer, or a function of the answer that says whether it is right.
    ``label`` names the call in messages (``"average_score([1, 2])"``); ``hint`` is added to the
    crash sentence if the call crashes (see :func:`judge.verdicts.hint_for`); ``about`` holds
    anything else the lesson's words need (how a position came about, say).
    """

    args: tuple
    expected: Any = None
    label: str | None = None
    hint: Any = None
    about: Any = None


def _as_given(answer, case: Case):
    return answer


def _equal(answer, expected) -> bool:
    return answer == expected


@dataclass
class FunctionCases:
    """How one exercise asks its cases and judges the answers.

    * ``function``: the name the test cell gave the student's function.
    * ``wrong(answer, case)``: the words for a wrong answer.
    * ``same(answer, expected)``: when an answer is right (``==`` unless given).
    * ``read(answer, case)``: the answer as ``same`` compares it; raises :class:`Fail` for an answer
      of the wrong kind (None, a word where a number belongs...). Read as soon as it is given.
    * ``hint``: added to the crash sentence of a case that has no ``hint`` of its own.
    * ``ask(student, case)``: how to ask, when a plain call is not enough (to hand over a list
      and look at it afterwards, say).
    * ``ask_all_first``: ask every case before judging any, so ``mistakes`` can be named from all.
    * ``mistakes``: the words for a usual mistake -> what it gives for a case's ``args`` (None
      where it gives nothing); the first mistake that gives every answer the student gave is
      named with ``named(mistake, answer, case)`` instead of ``wrong``.
    * ``report(messages)``: judge every case, then fail with all the wrong ones at once.
    """

    function: str
    wrong: Callable[[Any, Case], str]
    same: Callable[[Any, Any], bool] = _equal
    read: Callable[[Any, Case], Any] = _as_given
    hint: Any = None
    ask: Callable[[Student, Case], Any] | None = None
    ask_all_first: bool = False
    mistakes: dict[str, Callable] = field(default_factory=dict)
    named: Callable[[str, Any, Case], str] | None = None
    report: Callable[[list[str]], None] | None = None

    def answer(self, student: Student, case: Case):
        """The student's answer to one case, read."""
        if self.ask is not None:
            given = self.ask(student, case)
        else:
            given = student.call(self.function, *case.args, label=case.label, hint=self.hint_of(case))
        return self.read(given, case)

    def hint_of(self, case: Case):
        return self.hint if case.hint is None else case.hint

    def right(self, answer, case: Case) -> bool:
        expected = case.expected
        return bool(expected(answer)) if callable(expected) else self.same(answer, expected)

    def run(self, student: Student, cases) -> list:
        """Ask every case; return the answers, or raise :class:`Fail` for a wrong one."""
        cases, answers, messages = list(cases), [], []
        for case in cases:
            answers.append(self.answer(student, case))
            if not self.ask_all_first:
                self._judge(answers[-1], case, messages, cases, answers)
        if self.ask_all_first:
            for case, answer in zip(cases, answers):
                self._judge(answer, case, messages, cases, answers)
        if messages:
            self.report(messages)
        return answers

    def _judge(self, answer, case: Case, messages: list[str], cases, answers) -> None:
        if self.right(answer, case):
            return
        mistake = which_mistake(list(zip(cases, answers)), self.mistakes, self.same) if self.mistakes else None
        message = self.named(mistake, answer, case) if mistake else self.wrong(answer, case)
        if self.report is None:
            raise Fail(message)
        messages.append(message)


def which_mistake(asked, mistakes: dict[str, Callable], same=_equal) -> str | None:
    """The first of ``mistakes`` that gives the student's answer in every case it gives one for.

    ``asked`` are ``(case, answer)`` pairs. A mistake that gives nothing (None) for every case is
    never named.

    >>> asked = [(Case((2,), 4), 4.0), (Case((3,), 6), 9.0)]
    >>> which_mistake(asked, {"added one": lambda x: x + 1, "squared": lambda x: x * x})
    'squared'
    """
    for words, formula in mistakes.items():
        matched = 0
        for case, answer in asked:
            value = formula(*case.args)
            if value is None:
                continue
            if not same(answer, value):
                break
            matched += 1
        else:
            if matched:
                return words
    return None
