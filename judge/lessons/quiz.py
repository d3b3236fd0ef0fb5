"""Lesson 1's checks as the judge runs them: kinds of learning, the workflow, fits and diagnoses.

The student's kernel gives each answer as plain data: a dictionary as ``[[key, value], ...]``
pairs, a list as a list, anything else by its type name (see :func:`helpers.checks.quiz.as_plain`).
The right answers are stored here, by question and by case; hidden cases come from the hidden
test cell with their right answers.

Words match whatever their capitals, spaces and dashes, with or without "learning":

>>> normalize_answer(" Unsupervised Learning ", ("supervised", "unsupervised"), "the kind of learning")
'unsupervised'
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from typing import Callable

from helpers.checks.wire import NOT_PLAIN
from judge.cases import Case, FunctionCases
from judge.toolkit import Fail, Handle, NotDone, Student, Task

# ---------------------------------------------------------------------------------------------
# Answers as words


def _squash(text: str) -> str:
    """Lower case, letters only: "Good-Fit " and "good fit" both become "goodfit"."""
    return re.sub(r"[^a-z]", "", text.lower())


def type_name(value) -> str:
    if isinstance(value, dict) and NOT_PLAIN in value:
        return str(value[NOT_PLAIN])
    if isinstance(value, Handle):
        return value.type_name
    return {list: "list", dict: "dict", str: "str", int: "int", float: "float", bool: "bool"}.get(
        type(value), type(value).__name__)


def _shown(value) -> str:
    if isinstance(value, dict) and NOT_PLAIN in value:
        return f"a {value[NOT_PLAIN]}"
    return repr(value)


def normalize_answer(answer, allowed, what: str, aliases: dict[str, str] | None = None) -> str:
    """Return the allowed word that ``answer`` means, or fail with a message naming the problem.

    Args:
        allowed: the words a right answer can be.
        what: what the word describes, for messages ("the kind of learning").
        aliases: other spellings that mean an allowed word ({"reinforced": "reinforcement"}).
    """
    choices = ", ".join(allowed)
    if answer is None:
        raise Fail(f"There is still a None where {what} should be. Replace it with one of: {choices}.")
    if isinstance(answer, dict) and NOT_PLAIN in answer:
        raise Fail(f"This answer is a {answer[NOT_PLAIN]}, an object made by your code, but {what} should be a "
                   f"plain word in quotes, one of: {choices}.")
    if type(answer) is not str:
        raise Fail(f"{_shown(answer)} is a {type_name(answer)}, but {what} should be a word in quotes, "
                   f"one of: {choices}.")
    text = answer.strip()
    squashed = {_squash(word): word for word in allowed}
    for other, word in (aliases or {}).items():
        squashed[_squash(other)] = word
    key = _squash(text)
    if key.endswith("learning") and key[: -len("learning")] in squashed:
        key = key[: -len("learning")]
    if key in squashed:
        return squashed[key]
    if not text:
        raise Fail(f"One answer is an empty string ''. Write {what} in it, one of: {choices}.")
    close = difflib.get_close_matches(key, [_squash(w) for w in allowed], n=1, cutoff=0.6)
    hint = f" Did you mean {squashed[close[0]]!r}?" if close else ""
    raise Fail(f"{text!r} is not one of: {choices}.{hint} (Check the spelling of {what}.)")


def _word(answer, allowed, what: str, aliases: dict[str, str], where: str) -> str:
    """:func:`normalize_answer`, with a message that starts by saying which answer it is about."""
    try:
        return normalize_answer(answer, allowed, what, aliases)
    except Fail as problem:
        raise Fail(f"{where}: {problem}") from None


def _answer(student: Student, exercise: str):
    """The answer the kernel describes: ("dict", pairs), ("list", items) or (type name, None)."""
    given = student.call("answer")
    if not isinstance(given, dict) or "kind" not in given:
        raise Fail(f"The answer to {exercise} could not be read. Run its cell again, then this test.")
    return given["kind"], given.get("items")


def _as_dict(student, name: str, keys, allowed, exercise: str) -> dict:
    """The answer: a dict with exactly ``keys``, each answered (not None)."""
    kind, items = _answer(student, exercise)
    if kind == "NoneType":
        raise Fail(f"{name} is None. It should be the dictionary from the exercise cell, "
                   "with an answer next to each name.")
    if kind != "dict":
        raise Fail(f"{name} should be a dictionary like {{{keys[0]!r}: ...}}, but it is a {kind}.")
    answers = {}
    for key, value in items:
        answers[key if type(key) in (str, int) else _shown(key)] = value
    missing = [k for k in keys if k not in answers]
    extra = [k for k in answers if k not in keys]
    quoted = [k for k in missing if not isinstance(k, str) and str(k) in answers]
    if quoted:
        raise Fail(f"In {name}, write the names as numbers without quotes: {quoted[0]!r}, not {str(quoted[0])!r}.")
    if missing:
        raise Fail(f"{name} has no answer for: {', '.join(map(repr, missing))}. "
                   "Keep every name that was in the exercise cell and put an answer next to each.")
    if extra:
        raise Fail(f"{name} has names that aren't questions: {', '.join(map(repr, extra))}. "
                   f"Use only these names: {', '.join(map(repr, keys))}.")
    unanswered = [k for k in keys if answers[k] is None]
    if len(unanswered) == len(keys):
        raise NotDone(f"{exercise} isn't done yet: every answer in {name} is still None. "
                   f"Replace each None with one of: {', '.join(allowed)}.")
    if unanswered:
        raise Fail(f"Still None in {name}: {', '.join(map(repr, unanswered))}. "
                   f"Replace each None with one of: {', '.join(allowed)}.")
    return answers


def _report(mistakes: list[str], total: int, noun: str) -> None:
    if mistakes:
        verb = "needs" if len(mistakes) == 1 else "need"
        raise Fail(f"{len(mistakes)} of the {total} {noun} {verb} another look:\n"
                   + "\n".join(f"• {m}" for m in mistakes))


@dataclass
class Labels:
    """An exercise that gives a word to each question of ``table`` (question -> (right word, clue)).

    ``why_not`` says why a wrong word does not fit; ``odd(question, answer, clue)`` gives the words
    for a known confusion that is none of the allowed words ("deep learning"), else None.
    """

    name: str  # the dictionary's name in the exercise cell
    table: dict
    allowed: tuple
    what: str
    aliases: dict[str, str]
    why_not: dict[str, str]
    question: Callable[[object], str]  # how a message names a question
    noun: str
    odd: Callable[[object, object, str], str | None] = lambda question, answer, clue: None

    def judge(self, student: Student, exercise: str) -> None:
        answers = _as_dict(student, self.name, list(self.table), self.allowed, exercise)
        mistakes = []
        for question, (right, clue) in self.table.items():
            odd = self.odd(question, answers[question], clue)
            if odd:
                mistakes.append(odd)
                continue
            given = _word(answers[question], self.allowed, self.what, self.aliases, f"{self.name}[{question!r}]")
            if given != right:
                mistakes.append(f"{self.question(question)}: you wrote {given!r}, but {clue} {self.why_not[given]}")
        _report(mistakes, len(self.table), self.noun)


# ---------------------------------------------------------------------------------------------
# Exercise 1: which kind of learning?

KINDS = ("supervised", "unsupervised", "reinforcement")
KIND_ALIASES = {"reinforced": "reinforcement", "rl": "reinforcement"}

# Each scenario: its answer, and what about it gives the answer away (a clue, not the answer).
_SCENARIOS = {
    "song_groups": ("unsupervised",
                    "nobody tells the app what the groups are, or which song belongs where: it has to find "
                    "songs that sound alike by itself, from the songs alone."),
    "spam_filter": ("supervised",
                    "every email it learns from comes with the right answer ('spam' or 'not spam'). "
                    "Right answers attached to examples are called labels."),
    "robot_dog": ("reinforcement",
                  "nobody shows the robot the right moves: it tries moves, and a reward for every second "
                  "it stays standing tells it how well it did."),
    "shoppers": ("unsupervised",
                 "no customer comes with a label saying which group they belong to: the groups have to be "
                 "discovered from the shopping data alone."),
    "chess_bot": ("reinforcement",
                  "the program makes moves (actions) in a game (its environment) and finds out from winning "
                  "or losing (rewards) which moves were good."),
    "cat_photos": ("supervised",
                   "each photo comes labelled 'cat' or 'dog', and the network learns to give the right label "
                   "for a photo."),
}

# Why a wrong choice does not fit, added after the clue above.
_WHY_NOT = {
    "supervised": "(Supervised learning would need examples that come with the right answers.)",
    "unsupervised": "(Unsupervised learning would mean no right answers and no rewards: just data to sort.)",
    "reinforcement": "(Reinforcement learning would need an agent that takes actions and gets rewards.)",
}


def _deep_learning(name, answer, why) -> str | None:
    if type(answer) is str and _squash(answer) in ("deep", "deeplearning"):
        return (f"{name!r}: deep learning is a way of building a model (many layers), not one of "
                f"the three answers here. Ask what the network learns from: {why}")
    return None


LEARNING_KINDS = Labels("learning_kinds", _SCENARIOS, KINDS, what="the kind of learning", aliases=KIND_ALIASES,
                        why_not=_WHY_NOT, question=repr, noun="answers", odd=_deep_learning)


class LearningKinds(Task):
    """Exercise 1: the kind of learning of every scenario; each wrong one is explained."""

    name = "quiz.LearningKinds"

    def run(self, student):
        LEARNING_KINDS.judge(student, self.exercise)
        return f"All {len(_SCENARIOS)} scenarios are matched to the right kind of learning."


# ---------------------------------------------------------------------------------------------
# Exercise 3: the five steps in order

STEPS = ("clean", "get data", "improve", "test", "train")  # the words allowed, A to Z (not the answer's order)
STEP_ALIASES = {
    "get the data": "get data", "collect data": "get data", "gather data": "get data", "get": "get data",
    "clean data": "clean", "clean the data": "clean", "prepare": "clean", "clean and prepare": "clean",
    "train the model": "train", "test the model": "test", "improve the model": "improve",
}
_PLACE = {"get data": 0, "clean": 1, "train": 2, "test": 3, "improve": 4}

# Why a step can't come as early (or as late) as the student put it.
_TOO_EARLY = {
    "clean": "you can't clean data you haven't got yet",
    "train": "a model can only learn once the data has been collected and cleaned",
    "test": "you can only test a model that has been trained",
    "improve": "you improve using what the test showed, so it comes after testing (then you go round again)",
}
_TOO_LATE = {
    "get data": "nothing can be cleaned, learned or tested without data, so getting it comes before "
                "everything else",
    "clean": "the data must be cleaned before a model learns from it or is tested on it "
             "(garbage in, garbage out)",
    "train": "the model has to learn before it can be tested or improved",
    "test": "the test shows what needs improving, so it comes before improving",
}


class Workflow(Task):
    """Exercise 3: the five steps are all there, once each, in the right order."""

    name = "quiz.Workflow"

    def run(self, student):
        exercise = self.exercise
        kind, items = _answer(student, exercise)
        if kind == "NoneType":
            raise Fail("workflow is None. Make it a list of the five steps, first to last.")
        if kind != "list":
            raise Fail(f"workflow should be a list like ['get data', ...], but it is a {kind}.")
        if not items:
            raise NotDone(f"{exercise} isn't done yet: workflow is an empty list. Put the five steps in it, "
                       "first to last.")
        steps = [_word(step, STEPS, "a step", STEP_ALIASES, f"Step {i} of workflow")
                 for i, step in enumerate(items, start=1)]
        in_order = sorted(_PLACE, key=_PLACE.get)
        repeated = sorted({s for s in steps if steps.count(s) > 1}, key=_PLACE.get)
        missing = [s for s in in_order if s not in steps]
        problems = [f"{s!r} is in the list {steps.count(s)} times; each step appears once." for s in repeated]
        problems += [f"{s!r} is missing." for s in missing]
        if problems:
            raise Fail("workflow should hold each of the five steps exactly once, but:\n"
                       + "\n".join(f"• {p}" for p in problems))
        mistakes = []
        for place, step in enumerate(steps):
            if place < _PLACE[step]:
                mistakes.append(f"step {place + 1} is {step!r}, which is too early: {_TOO_EARLY[step]}.")
            elif place > _PLACE[step]:
                mistakes.append(f"step {place + 1} is {step!r}, which is too late: {_TOO_LATE[step]}.")
        _report(mistakes, len(in_order), "steps")
        return "The five steps are in the right order: " + " → ".join(in_order) + "."


# ---------------------------------------------------------------------------------------------
# Exercise 4: which curve fits well? (the three curves of the lesson's demo)

FITS = ("underfitting", "good fit", "overfitting")
FIT_ALIASES = {"underfit": "underfitting", "overfit": "overfitting", "good": "good fit",
               "goodfitting": "good fit", "just right": "good fit"}

# What each curve of the demo does (a clue, not the answer).
_CURVES = {
    1: ("underfitting",
        "the straight line misses many of the training points by a lot, and the test points too."),
    3: ("good fit",
        "the curve follows the shape of the dots without chasing each one, and it misses the test points "
        "about as little as the training points."),
    10: ("overfitting",
         "the curve passes almost exactly through every training point, yet misses the test points by much "
         "more, and it swings wildly between the dots."),
}

# What a label would need, so a student sees why theirs doesn't match the curve.
_FIT_NEEDS = {
    "underfitting": "An underfitting model misses even its own training points by a lot.",
    "good fit": "A good fit follows the pattern and does about as well on the test points as on the "
                "training points.",
    "overfitting": "An overfitting model hugs its training points but does much worse on the test points.",
}


FIT_LABELS = Labels("fit_labels", _CURVES, FITS, what="the fit", aliases=FIT_ALIASES, why_not=_FIT_NEEDS,
                    question=lambda degree: f"degree {degree}", noun="labels")


class FitLabels(Task):
    """Exercise 4: the label of each curve in the demo; each wrong one is explained."""

    name = "quiz.FitLabels"

    def run(self, student):
        FIT_LABELS.judge(student, self.exercise)
        return "All three curves are labelled correctly."


# ---------------------------------------------------------------------------------------------
# Exercise 5: diagnose_fit(train_score, test_score)

UNDERFIT_BELOW = 70  # the lesson's rule, for the explanations
OVERFIT_GAP = 10

# The right diagnosis of the visible test's cases (hidden cases bring their own).
_DIAGNOSES = {(95, 60): "overfitting", (55, 50): "underfitting", (88, 85): "good fit", (70, 66): "good fit",
              (90, 75): "overfitting"}


def _why(train: float, test: float, right: str, given: str) -> str:
    gap = train - test
    if right == "underfitting":
        text = (f"the training score {train:g} is below {UNDERFIT_BELOW}, so the model hasn't even learned "
                "its training data: it is underfitting.")
        if given == "overfitting":
            text += " Check the training score first, before looking at the gap."
        return text
    if right == "overfitting":
        return (f"the test score is {gap:g} points below the training score, which is more than "
                f"{OVERFIT_GAP}: the model does much worse on data it hasn't seen, so it is overfitting.")
    if test > train:
        return (f"the test score {test:g} is higher than the training score {train:g}. Overfitting means the "
                "test score is much *lower*; if you used abs(), leave it out.")
    if given == "underfitting" and train == UNDERFIT_BELOW:
        return (f"the training score is exactly {UNDERFIT_BELOW}, which is not *below* {UNDERFIT_BELOW}. "
                "Check you used < and not <=.")
    if given == "overfitting" and gap == OVERFIT_GAP:
        return (f"the test score is exactly {OVERFIT_GAP} points below, which is not *more than* {OVERFIT_GAP}. "
                "Check you used > and not >=.")
    if given == "overfitting" and gap < 0:
        return "the test score isn't lower at all."
    return (f"the training score {train:g} is at least {UNDERFIT_BELOW} and the test score is only {gap:g} "
            f"points lower (not more than {OVERFIT_GAP}), so this is a good fit.")


def _diagnosis(result, case: Case) -> str:
    """The diagnosis ``result`` means, or a Fail for an answer that is not one."""
    call = case.label
    if result is None:
        raise Fail(f"{call} gave back None. Did you forget `return`? Return one of: {', '.join(FITS)}.")
    if type(result) in (int, float, bool):
        raise Fail(f"{call} returned the number {result!r}, but it should return a word in quotes: "
                   f"{', '.join(FITS)}.")
    try:
        return normalize_answer(result, FITS, "a diagnosis", FIT_ALIASES)
    except Fail as problem:
        shown = repr(result) if type(result) is str else f"a {type_name(result)}"
        raise Fail(f"{call} returned {shown}. {problem}") from None


def _wrong_diagnosis(given: str, case: Case) -> str:
    return (f"{case.label} returned {given!r}, but the answer is {case.expected!r}: "
            f"{_why(*case.args, case.expected, given)}")


class DiagnoseFit(Task):
    """Exercise 5: ``diagnose_fit(train_score, test_score)`` on each case; every wrong diagnosis explained.

    ``cases`` are ``(train, test)`` pairs with a stored right answer, or ``(train, test, answer)``.
    """

    name = "quiz.DiagnoseFit"

    def run(self, student):
        cases = []
        for case in self.params["cases"]:
            train, test, *right = case
            right = right[0] if right else _DIAGNOSES.get((train, test))
            if right not in FITS:
                raise ValueError(f"the case {case!r} has no right answer: give it as (train, test, answer)")
            cases.append(Case((train, test), right, label=f"diagnose_fit({train:g}, {test:g})"))
        FunctionCases("diagnose_fit", read=_diagnosis, wrong=_wrong_diagnosis,
                      report=lambda mistakes: _report(mistakes, len(cases), "cases")).run(student, cases)
        return f"diagnose_fit gave the right diagnosis in all {len(cases)} cases."
