"""Plain words for what stopped a cell, in the output a student reads in the feedback.

A cell that ran out of time, ended Python, used too much memory or printed too much gets one of
these messages in place of the traceback; a failure only the hidden tests found says so.
"""

from __future__ import annotations

import ast
import re

from nbformat.notebooknode import NotebookNode, from_dict


def error_output(ename: str, message: str) -> NotebookNode:
    """An error output that shows only its name and message (no traceback of code)."""
    return from_dict({"output_type": "error", "ename": ename, "evalue": message,
                      "traceback": [f"\x1b[0;31m{ename}\x1b[0m: {message}"]})


_ANSI = re.compile(r"\x1b\[[0-9;]*m")
_CELL_FRAME = re.compile(r"Cell In\[(\d+)\], line \d+(?:, in ([\w.<>]+))?")
_POINTS = re.compile(r"\s*\(\s*\d+(?:\.\d+)?\s+points?\s*\)\s*$")


def hung_functions(traceback: list[str]) -> list[str]:
    r"""The functions of the notebook's cells that were running when a cell was interrupted.

    Read from IPython's traceback of the interrupt, outermost first (``"A.get_action"`` for a
    method).

    >>> hung_functions(["Cell In[2], line 1\n----> 1 play(A())", "Cell In[1], line 6, in play(a)",
    ...                 "Cell In[1], line 3, in A.get_action(self, s)", "KeyboardInterrupt: "])
    ['play', 'A.get_action']
    """
    found = []
    for line in traceback:
        for match in _CELL_FRAME.finditer(_ANSI.sub("", line)):
            if match.group(2) and not match.group(2).startswith("<"):
                found.append(match.group(2))
    return found


def cell_names(source: str) -> tuple[set[str], dict[str, set[str]]]:
    """(names the cell reads, {name it defines at top level: names its body reads or defines})."""
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return set(), {}
    reads = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)}
    reads |= {n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)}
    defined = {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            inner = {n.id for n in ast.walk(node) if isinstance(n, ast.Name)}
            inner |= {n.attr for n in ast.walk(node) if isinstance(n, ast.Attribute)}
            inner |= {n.name for n in ast.walk(node)
                      if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)) and n is not node}
            defined[node.name] = inner
    return reads, defined


def exercise_of(nb, name: str) -> str | None:
    """The heading of the exercise whose cell defines ``name`` ("Exercise 2: play one game")."""
    top = name.split(".")[0]
    heading = None
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            for line in cell.source.splitlines():
                if line.startswith("#") and "exercise" in line.lower():
                    heading = _POINTS.sub("", line.lstrip("#").strip())
        elif cell.cell_type == "code" and top in cell_names(cell.source)[1]:
            return heading
    return None


def timeout_message(limit: int, busy: str | None, exercise: str | None, *, again: bool = False,
                    restarted: bool = False) -> str:
    """What a student reads when a cell of theirs was still running at the limit.

    >>> print(timeout_message(120, "play_game", "Exercise 2: play one game"))  # doctest: +NORMALIZE_WHITESPACE
    Your code was still running after 120 s, so the grader stopped it and this cell scores 0. It was
    busy in play_game (Exercise 2: play one game): look there for a loop that never ends.
    """
    where = f"{busy} ({exercise})" if busy and exercise else busy
    text = f"Your code was still running after {limit} s, so the grader stopped it and this cell scores 0."
    if restarted:
        text += " It would not stop when asked, so the grader started Python again for the cells after it."
    if again and where:
        text += (f" It uses {where}, which had already run out of time in an earlier cell, so it was given "
                 f"only {limit} s: fix the loop there and this test can pass.")
    elif where:
        text += f" It was busy in {where}: look there for a loop that never ends."
    else:
        text += " Look in this cell for a loop that never ends."
    return text


def dead_kernel_message(memory_mb: int | None = None) -> str:
    """What a student reads when a cell of theirs ended Python (``memory_mb``: it used too much memory).

    >>> print(dead_kernel_message(2048))  # doctest: +NORMALIZE_WHITESPACE
    Your code used more than 2048 MB of memory, so the grader stopped it and this cell scores 0. The
    grader started Python again for the cells after it. Look for a list, table or array that keeps
    growing, or one made far too big.
    """
    if memory_mb:
        return (f"Your code used more than {memory_mb} MB of memory, so the grader stopped it and this cell "
                "scores 0. The grader started Python again for the cells after it. Look for a list, table or "
                "array that keeps growing, or one made far too big.")
    return ("Your code stopped Python itself (it crashed, or called exit(), quit() or os._exit()), so this cell "
            "scores 0. The grader started Python again for the cells after it. Take out any exit(), quit() or "
            "os._exit() from your code.")


def memory_error_message(limit_mb: int) -> str:
    """What a student reads when their code asked for more memory than grading allows (Python's MemoryError)."""
    return (f"Your code asked for more memory than the grader allows ({limit_mb} MB), so Python stopped it with "
            "a MemoryError and this cell scores 0. Look for a list, table or array that keeps growing, or one "
            "made far too big.")


def output_cut_message(limit_kb: int) -> str:
    return (f"\n[This cell printed more than {limit_kb} kB, so the grader kept only the start. It costs no "
            "points, but printing less (not at every step of a game) makes your notebook faster.]\n")


HIDDEN_FOUND = ("Your answer passed the tests you could see. The teacher's extra tests (other seeds and cases) "
                "then found this problem: ")
