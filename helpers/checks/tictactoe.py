"""Checkers for the tic-tac-toe lesson: reading a board, and a player that follows rules.

Each checker hands your function to the judge, which asks it about boards of its own: exact
cases, random positions made from ``seed``, and whole games against the random player played
by the judge (your function is only asked for its moves). A board is 9 numbers, 0 empty, 1 the
player to move ("mine"), 2 the other player, numbered like the actions::

    0 | 1 | 2
    3 | 4 | 5
    6 | 7 | 8

A wrong answer is shown the first board it got wrong, and what that board has:

>>> def rows_only(board, mark):
...     return any(all(board[r * 3 + c] == mark for c in range(3)) for r in range(3))
>>> check_three_in_a_row(rows_only)  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
helpers.checks.CheckFailed: For this board and mark=1:
    1  2  2
    1  0  0
    1  0  0
Your function said False, but mark 1 fills the left column (squares 0, 3, 6). Check all 8 lines: ...
"""

from __future__ import annotations

import numpy as np

from helpers.checks.client import judged, run_check
from helpers.checks.wire import plain_or_named

# The rule player must win at least WIN_RATE and lose at most LOSS_RATE of its games against the
# random player, one game per seed, who starts decided by the seed. The records behind them:
# benchmarks/README.md, "Lesson 09".
WIN_RATE = 0.80
LOSS_RATE = 0.04


def _asker(function):
    """``function(board)`` on a fresh numpy board; what it returned, and which squares it changed."""

    def ask(cells, *args):
        board = np.array(cells, dtype=np.int64)
        answer = function(board, *args)
        try:
            changed = [i for i in range(9) if int(board.reshape(-1)[i]) != cells[i]]
        except Exception:  # reshaped or emptied: every square counts as changed
            changed = list(range(9))
        return {"answer": plain_or_named(answer), "changed": changed}

    return ask


@judged
def check_three_in_a_row(three_in_a_row, *, seed: int = 0, cases: int = 30, exercise: str = "Exercise 1") -> None:
    """Check ``three_in_a_row(board, mark)``: True when ``mark`` fills a row, a column or a diagonal."""
    __tracebackhide__ = True
    run_check("tictactoe.ThreeInARow", {"seed": int(seed), "cases": int(cases)},
              {"three_in_a_row": _asker(three_in_a_row)}, exercise)


@judged
def check_rule_player_moves(rule_player, *, seed: int = 0, cases: int = 40, exercise: str = "Exercise 2") -> None:
    """Check the moves of ``rule_player(board)``: win, else block, else centre, else a corner, else a side."""
    __tracebackhide__ = True
    run_check("tictactoe.RuleMoves", {"seed": int(seed), "cases": int(cases)},
              {"rule_player": _asker(rule_player)}, exercise)


@judged
def check_rule_player_games(rule_player, *, seeds=range(200), exercise: str = "Exercise 2") -> None:
    """Play one game per seed against the random player; ``rule_player`` must win and not lose.

    It must win at least :data:`WIN_RATE` of the games and lose at most :data:`LOSS_RATE`.
    """
    __tracebackhide__ = True
    run_check("tictactoe.RuleGames", {"seeds": [int(s) for s in seeds]},
              {"rule_player": _asker(rule_player)}, exercise)
