"""What the judge knows: the cases, the expected answers, the games and the scoring of every check.

This package is imported only by the judge process (:mod:`helpers.checks.client`), never by the
student's kernel while it is graded: the student's code runs in the kernel and is only asked
questions ("what does your function return for this input?", "which action in this state?"),
so it cannot read or change what it is compared with.

A task is one kind of check. It is made from the plain parameters a test cell gives (seeds,
cases, the exercise's name) and is handed a :class:`Student`, through which it calls the
student's objects. It returns the praise to print, or raises :class:`Fail` with the message that
names the mistake.
"""

from __future__ import annotations

import math

from helpers.checks.wire import NOT_PLAIN


class Fail(Exception):
    """The answer is wrong; ``str(error)`` is the message the student sees."""


class NotDone(Exception):
    """The exercise is not started: the student's code raised ``NotImplementedError``.

    Raise it with words of its own (``NotDone("Exercise 3 isn't done yet: agent is still None.")``)
    for an exercise that is plainly not started; without words the task's ``not_done`` or the usual
    sentence is shown (:mod:`judge.verdicts`).
    """


class StudentError(Exception):
    """The student's code raised an error: ``kind`` is its class name, ``message`` its text,
    ``where`` the line of the student's code, ``label`` the words for the call that crashed and
    ``hint`` what the lesson adds to the crash sentence (:mod:`judge.verdicts`)."""

    def __init__(self, kind: str, message: str, where: str = "", label: str = "", hint: str = ""):
        super().__init__(f"{kind}: {message}")
        self.kind, self.message = kind, message
        self.where, self.label, self.hint = where, label, hint


class Student:
    """The judge's view of the student's objects (implemented by :mod:`helpers.checks.client`).

    Every value that crosses is plain data: ``None``, ``bool``, ``int``, ``float``, ``str``,
    and lists and dicts (with str keys) of these. numpy scalars and arrays become ints, floats
    and lists; subclasses of ``int``, ``float``, ``str`` (which could bring their own ``==``)
    and other objects cannot cross. A call whose result is not plain data returns a
    :class:`Handle` to it instead, to call or read later.
    """

    def call(self, target, *args, **kwargs):
        """Call the object ``target`` (a name the test cell gave, or a :class:`Handle`)."""
        raise NotImplementedError

    def call_method(self, handle, method: str, *args, **kwargs):
        raise NotImplementedError

    def call_many(self, calls, method: str | None = None, label=None, hint=None) -> list:
        """``call`` (or ``call_method``) for each ``(target, args)`` in ``calls``; a judge may send them at once."""
        if method is None:
            return [self.call(target, *args, label=label, hint=hint) for target, args in calls]
        return [self.call_method(target, method, *args, label=label, hint=hint) for target, args in calls]

    def get_attr(self, handle, name: str, label=None, hint=None):
        raise NotImplementedError

    def set_attr(self, handle, name: str, value, label=None, hint=None) -> None:
        raise NotImplementedError

    # Additions (helpers.checks.client implements them):
    #
    # - ``call``, ``call_method``, ``get_attr`` and ``set_attr`` also take ``label=...``: the words the
    #   student's messages use for the call (``"get_action"``, ``"average_score([1, 2])"``), and
    #   ``hint=...``: what a crash in that call adds to the crash sentence (see :mod:`judge.verdicts`).
    # - Arguments may be numpy arrays (the student's code gets a numpy array back), tuples,
    #   :class:`Handle` s, and :class:`Lent` objects (the judge's own objects: the student's code
    #   gets a stand-in whose listed methods the judge answers, so nested calls work: a game the
    #   judge scores is lent to the student's ``play_game``).
    # - A :class:`Fail` raised inside a lent object's method fails the check even if the student's
    #   code catches what it gets (a ``JudgeStopped``, which ``except Exception`` does not catch).
    # - Student errors carry ``where`` (the line of the student's code), besides kind and message.

    def make_env(self, env_id: str, **kwargs) -> "Handle":
        """A new game made in the student's kernel with ``helpers.make`` (for an agent's ``__init__``).

        The agent gets its own copy, never the game the judge scores it on.
        """
        raise NotImplementedError

    def keep(self, value) -> "Handle":
        """Plain data stored in the student's kernel as a real object, to pass to the student's code.

        With :meth:`value` the judge sees what the student's code did to it: a function that
        empties the list it was given is caught.
        """
        raise NotImplementedError

    def value(self, handle: "Handle"):
        """The object behind ``handle``, as plain data now (see :meth:`keep`)."""
        raise NotImplementedError


class Handle:
    """An object that stays in the student's kernel (an agent, say), known to the judge by number."""

    def __init__(self, number: int, type_name: str):
        self.number, self.type_name = number, type_name

    def __repr__(self):
        return f"<{self.type_name} #{self.number}>"


class Lent:
    """One of the judge's objects lent to the student's code; only ``methods`` can be called.

    >>> Lent(object(), ("reset", "step"), "CartPole game").methods
    ('reset', 'step')
    """

    def __init__(self, obj, methods, type_name: str = "object"):
        self.obj, self.methods, self.type_name = obj, tuple(methods), type_name


def plain_number(value, what: str) -> float:
    """``value`` if it is a number (an int or a float, not True/False), else :class:`Fail`.

    ``what`` names it in the message: ``"average_score([1, 2])"``.
    """
    if type(value) in (int, float):
        return value
    if type(value) is bool:
        raise Fail(f"{what} returned {value}, which is True/False, not a number.")
    if value is None:
        raise Fail(f"{what} gave back None. Did you forget `return`? (print shows a value on the screen, "
                   "but only return hands it back to the code that asked.)")
    if isinstance(value, Handle):
        shown = f"a {value.type_name} object"
    else:
        kind = {str: "a str", list: "a list", dict: "a dict"}.get(type(value), type(value).__name__)
        shown = f"{value!r} ({kind})"
    raise Fail(f"{what} returned {shown}, but it should return a number.")


def close(a, b) -> bool:
    """Both are numbers (ints or floats, not True/False) and equal but for rounding.

    >>> close(0.1 + 0.2, 0.3), close(1, True), close(None, 0)
    (True, False, False)
    """
    try:
        return type(a) in (int, float) and type(b) in (int, float) and math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9)
    except (TypeError, ValueError):
        return False


def shown(value) -> str:
    """A value in a message: a number to 4 digits, what the kernel marked by its kind, anything else as repr.

    The kernel's adapters mark an answer that cannot cross as plain data
    (:func:`helpers.checks.wire.plain_or_named`).

    >>> shown(2 / 3), shown({"__not_plain__": "list"}), shown("left"), shown(None)
    ('0.6667', 'a list', "'left'", 'None')
    """
    if type(value) in (int, float):
        return f"{value:.4g}"
    if isinstance(value, dict) and NOT_PLAIN in value:
        return f"a {value[NOT_PLAIN]}"
    return repr(value)


class Task:
    """One check. Subclasses set ``name`` and implement :meth:`run`.

    A test cell names a task as ``"module.ClassName"`` (the module under ``judge.lessons``).
    The judge sets ``task.exercise`` (``"Exercise 2"``) before calling :meth:`run`. A task never
    catches :class:`StudentError` or :class:`NotDone`: the judge turns them into the crash and
    not-done sentences of :mod:`judge.verdicts`, with ``crash_hint`` added to a crash that carries
    no hint of its own and ``not_done`` (with ``{exercise}``) instead of the usual not-done sentence.
    Any other exception is the check's own fault (the student is told to tell their teacher).
    """

    exercise = "This exercise"

    name = ""
    crash_hint = None  # a string, a dict by error kind, or a function of the error (judge.verdicts.hint_for)
    not_done = ""

    def __init__(self, **params):
        self.params = params

    def run(self, student: Student) -> str:
        """Judge the student's answer; return the praise, or raise :class:`Fail`."""
        raise NotImplementedError
