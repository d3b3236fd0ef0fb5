"""The sentences a check ends on when the student's code is not done or crashed, written once.

A lesson never catches :class:`judge.toolkit.NotDone` or :class:`judge.toolkit.StudentError`:
:func:`judge.session.judge_session` turns both into the verdict, in these words. A crash reads
the same in every lesson: which call crashed (the ``label`` of the ask), the error, the line of
the student's code, and what to do next. A lesson that knows what a crash usually means adds a
hint to that one sentence, on the ask or for the whole task::

    student.call("agent_class", env, label="BetterAgent(env)",
                 hint={"TypeError": "Its __init__ should take one argument besides self: the environment."})

    class Update(Task):
        crash_hint = "Check the shape of the table you index."          # any crash in this task
        not_done = "{exercise} isn't done yet: your agent still says `raise NotImplementedError()`."

A hint is a string, a dict from the error's kind (``"TypeError"``) to a string, or a function of
the :class:`~judge.toolkit.StudentError` that returns a string ("" for none). An exercise that is
plainly not started without raising (``agent`` is still None) raises ``NotDone("its words")``.

>>> from judge.toolkit import StudentError
>>> error = StudentError("ZeroDivisionError", "division by zero", where="line 3, in f: `1 / 0`", label="f(2)")
>>> print(crash_message(error).replace(". ", ".\\n"))
f(2) crashed with ZeroDivisionError: division by zero (line 3, in f: `1 / 0`).
Fix that error, run your cell again, then run this test again.
>>> error = StudentError("TypeError", "takes 1 argument", label="Agent(env)")
>>> print(crash_message(error, hint={"TypeError": "Its __init__ should take the environment."}).replace(". ", ".\\n"))
Agent(env) crashed with TypeError: takes 1 argument.
Its __init__ should take the environment.
Fix that error, run your cell again, then run this test again.
"""

from __future__ import annotations

from helpers.checks import not_done_message

FIX_AND_RERUN = "Fix that error, run your cell again, then run this test again."


def hint_for(hint, error) -> str:
    """The words ``hint`` (a string, a dict by error kind, or a function of the error) adds for ``error``."""
    if hint is None:
        return ""
    if isinstance(hint, str):
        return hint
    if isinstance(hint, dict):
        return hint.get(error.kind, "")
    return hint(error) or ""


def crash_message(error, hint=None) -> str:
    """The one sentence for a crash in the student's code; ``hint`` is used if the error carries none."""
    label = getattr(error, "label", "") or "Your code"
    where = getattr(error, "where", "")
    extra = getattr(error, "hint", "") or hint_for(hint, error)
    said = f"{label} crashed with {error.kind}: {error.message}" + (f" ({where})" if where else "")
    return said + ("" if said.endswith((".", "!", "?")) else ".") + (f" {extra}" if extra else "") + f" {FIX_AND_RERUN}"


def unfinished_message(error, exercise: str, template: str = "") -> str:
    """The sentence for an exercise that is not done: the error's own words, the task's, or the usual one."""
    if str(error):
        return str(error)
    return template.format(exercise=exercise) if template else not_done_message(exercise)


__all__ = ["FIX_AND_RERUN", "crash_message", "hint_for", "unfinished_message"]
