"""Checkers that visible and hidden tests call.

A checker either prints one short line of praise, or raises :class:`CheckFailed` (an
``AssertionError``, so nbgrader scores the cell 0) whose message names the mistake and hints at
the fix. In Jupyter a failed check shows one short block, not a traceback: which exercise, what
was wrong, what to try, wrapped to fit the page.

>>> def stub():
...     raise NotImplementedError()
>>> attempt(stub, exercise="Exercise 1")  # doctest: +NORMALIZE_WHITESPACE
Traceback (most recent call last):
...
helpers.checks.CheckFailed: Exercise 1 isn't done yet: its cell still says `raise NotImplementedError()`.
Replace that line with your code, run the cell, then run this test again.
>>> print(render_failure("your agent pushed left.", "Exercise 2"))
❌ Exercise 2 is not right yet (CheckFailed)
your agent pushed left.
→ Change your answer in the Exercise 2 cell, run that cell, then run this test again.
"""

from __future__ import annotations

import ast
import functools
import inspect
import re
import textwrap

WIDTH = 100  # characters per line of a failure: JupyterLab and the feedback pages do not wrap


class CheckFailed(AssertionError):
    """A student's answer is not right yet; the message says why.

    ``exercise`` (say "Exercise 2") names the exercise in the block Jupyter shows; ``not_done``
    says the exercise is not started (⏳ instead of ❌), as the judge's verdict or :func:`attempt` found.
    """

    def __init__(self, message: str = "", exercise: str | None = None, not_done: bool = False):
        super().__init__(message)
        self.exercise, self.not_done = exercise, not_done

    def _render_traceback_(self) -> list[str]:
        # IPython shows these lines instead of a traceback; the error output keeps ename CheckFailed.
        return render_failure(str(self), self.exercise, not_done=self.not_done).split("\n")


def render_failure(message: str, exercise: str | None = None, width: int = WIDTH, not_done: bool = False) -> str:
    """The block a student sees for a failed check, every line at most ``width`` characters.

    ``not_done`` (the exercise is not started) heads it with ⏳ and adds no "change your answer" line.
    """
    done = not not_done
    if exercise:
        title = (f"❌ {exercise} is not right yet (CheckFailed)" if done
                 else f"⏳ {exercise} is not done yet (CheckFailed)")
    else:
        title = "❌ Not right yet (CheckFailed)" if done else "⏳ Not done yet (CheckFailed)"
    lines = [title]
    for paragraph in message.strip().split("\n"):
        bullet = paragraph[:2] if paragraph.startswith(("• ", "- ")) else ""
        lines += textwrap.wrap(paragraph, width, subsequent_indent=" " * len(bullet),
                               break_long_words=True, break_on_hyphens=False) or [""]
    if done and "run this test again" not in message and "tell your teacher" not in message:
        where = f"in the {exercise} cell" if exercise else "above"
        lines += textwrap.wrap(f"→ Change your answer {where}, run that cell, then run this test again.", width)
    return "\n".join(lines)


def _shell():
    """IPython's shell when the check runs in a notebook, else None."""
    try:
        from IPython import get_ipython
    except ImportError:
        return None
    return get_ipython()


def _defined(source: str) -> dict[str, int]:
    """The top-level names a cell defines (def, class, name = ...), with the line of each definition."""
    try:
        tree = ast.parse(source)
    except SyntaxError:  # the cell never ran: every name it would define keeps its old value
        return {m.group(1) or m.group(2): source.count("\n", 0, m.start()) + 1
                for m in re.finditer(r"^(?:(?:def|class)\s+(\w+)|(\w+)\s*(?::[^=]*)?=(?!=))", source, re.MULTILINE)}
    names = {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names[node.name] = node.lineno
        elif isinstance(node, (ast.Assign, ast.AnnAssign, ast.AugAssign)):
            for target in getattr(node, "targets", None) or [node.target]:
                for name in ast.walk(target):
                    if isinstance(name, ast.Name):
                        names[name.id] = node.lineno
    return names


def _error_line(error: BaseException) -> int | None:
    """The line of the failing cell where ``error`` stopped it (the cell's own frame in the traceback)."""
    if isinstance(error, SyntaxError):
        return error.lineno
    frame, line = error.__traceback__, None
    while frame is not None:
        if frame.tb_frame.f_code.co_name == "<module>":
            line = frame.tb_lineno
            break
        frame = frame.tb_next
    return line


def stale_answer_note(shell=None) -> str:
    """A warning when the cell run just before this check stopped with an error before it (re)defined
    names the check's cell uses: the check then tests what those names held before. Else ""."""
    shell = shell if shell is not None else _shell()
    result = getattr(shell, "last_execution_result", None)
    if result is None or result.success or result.info is None:
        return ""
    error = result.error_before_exec or result.error_in_exec
    history = shell.user_ns.get("_ih") or [""]
    used = set(re.findall(r"[A-Za-z_]\w*", history[-1]))
    stopped = None if isinstance(error, SyntaxError) else _error_line(error)
    stale = sorted(name for name, line in _defined(result.info.raw_cell or "").items()
                   if name in used and name in shell.user_ns and (stopped is None or line > stopped))
    if not stale:
        return ""
    where = f" (line {error.lineno})" if isinstance(error, SyntaxError) and error.lineno else ""
    names = ", ".join(f"`{name}`" for name in stale)
    return (f"⚠️ The cell you ran just before this one stopped with {type(error).__name__}{where} before it "
            f"defined {names}, so this check tested what {names} held from an earlier run. Fix that cell, "
            "run it, then run this check again.")


_depth = 0  # checkers that call other checkers: only the outermost adds the note


def checker(function):
    """Mark a checker that test cells call: a failure it raises names the checker's exercise.

    Jupyter shows a :class:`CheckFailed` as one short block (see :func:`render_failure`), headed
    by the checker's ``exercise`` argument; elsewhere (a plain Python traceback, pytest) the inner
    frames of the checker are dropped, so the message stands out.
    """
    signature = inspect.signature(function)

    @functools.wraps(function)
    def run_check(*args, **kwargs):
        __tracebackhide__ = True
        global _depth
        if _depth == 0:  # said first, so the verdict below is read with it in mind
            note = stale_answer_note()
            if note:
                print(note)
        _depth += 1
        try:
            result = function(*args, **kwargs)
        except CheckFailed as failure:
            if failure.exercise is None:
                try:
                    bound = signature.bind(*args, **kwargs)
                    bound.apply_defaults()
                    failure.exercise = bound.arguments.get("exercise")
                except TypeError:
                    pass
            raise failure.with_traceback(None) from None
        finally:
            _depth -= 1
        return result

    return run_check


def passed(message: str) -> None:
    """Tell the student a check passed (stdout only: stderr would cost them the points)."""
    print(f"✅ {message}")


def check(condition: bool, message: str) -> None:
    """Fail with ``message`` unless ``condition`` holds."""
    __tracebackhide__ = True
    if not condition:
        raise CheckFailed(message)


def not_done_message(exercise: str) -> str:
    return (f"{exercise} isn't done yet: its cell still says `raise NotImplementedError()`. "
            "Replace that line with your code, run the cell, then run this test again.")


def attempt(function, *args, exercise: str = "This exercise", **kwargs):
    """Call the student's ``function``; turn the untouched stub into a friendly failure."""
    __tracebackhide__ = True
    try:
        return function(*args, **kwargs)
    except NotImplementedError:
        raise CheckFailed(not_done_message(exercise), exercise, not_done=True) from None
