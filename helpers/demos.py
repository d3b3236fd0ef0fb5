"""Demo cells that use a student's answer should wait politely until it is written.

>>> def unfinished():
...     raise NotImplementedError()
>>> with needs("Exercise 1"):
...     unfinished()
⏳ This cell is waiting for Exercise 1: finish it, run its cell, then run this cell again.
"""

from __future__ import annotations

import contextlib
import linecache
import traceback


def not_done_message(exercise: str = "the exercise above") -> str:
    return f"⏳ This cell is waiting for {exercise}: finish it, run its cell, then run this cell again."


def _is_cell(filename: str) -> bool:
    """Whether code comes from a notebook cell (ipykernel's cell files, or plain IPython's)."""
    return "ipykernel_" in filename or filename.startswith(("<ipython-input", "<cell"))


def _answer_frame(error: BaseException):
    """(function, line, code) of the innermost frame from another cell than the demo's own: the answer."""
    cells = [(frame, line) for frame, line in traceback.walk_tb(error.__traceback__)
             if _is_cell(frame.f_code.co_filename)]
    answer = [(frame, line) for frame, line in cells if frame.f_code.co_filename != cells[0][0].f_code.co_filename]
    if not answer:
        return None
    frame, line = answer[-1]
    code = linecache.getline(frame.f_code.co_filename, line).strip()
    return frame.f_code.co_name, line, code


def stopped_message(error: BaseException, exercise: str | None = None) -> str | None:
    """What a demo says when a student's answer stops it, or None when the error is not the answer's."""
    from helpers.wrappers import InvalidActionError

    what = str(error) if isinstance(error, InvalidActionError) else f"{type(error).__name__}: {error}"
    found = _answer_frame(error)
    if found is not None:
        function, line, code = found
        where = "in your cell" if function == "<module>" else f"in {function}"
        what += f"\n   line {line} {where}: {code}" if code else ""
    elif not isinstance(error, InvalidActionError):
        return None
    if exercise:
        whose, where = f"your {exercise} answer", f"the {exercise} cell"
    else:
        whose, where = "your answer above", "its cell"
    return (f"❌ This cell stopped because of {whose}: {what}\n"
            f"→ Fix it in {where} (its check says more), run that cell, then run this one again.")


@contextlib.contextmanager
def needs(exercise: str):
    """Run a demo; if it reaches an unfinished exercise, say so instead of showing a traceback.

    If the student's answer raises an error (or chooses an action the game refuses), the demo says
    so in two lines, where in the answer and what to do, instead of a traceback through the course's code.
    """
    try:
        yield
    except NotImplementedError:
        print(not_done_message(exercise))
    except Exception as error:
        message = stopped_message(error, exercise)
        if message is None:
            raise
        print(message)
