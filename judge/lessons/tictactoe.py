"""Lesson 9's checks as the judge runs them: reading a board, and the rule-based player.

Boards are 9 numbers seen by the player to move: 0 empty, 1 mine, 2 theirs. The judge keeps the
cases and the squares each rule allows; the games the rule player is scored on are played here,
against the random player, and the student's function is only asked for its moves (through the
small adapter of :mod:`helpers.checks.tictactoe`, which also reports a board it changed).
"""

from __future__ import annotations

import numpy as np

from helpers.checks.tictactoe import LOSS_RATE, WIN_RATE
from helpers.checks.wire import NOT_PLAIN
from helpers.envs.tictactoe import LINES, TicTacToeEnv
from judge.cases import Case, FunctionCases
from judge.toolkit import Fail, Task

CENTRE, CORNERS, SIDES = 4, (0, 2, 6, 8), (1, 3, 5, 7)
_LINE_NAMES = ["the top row", "the middle row", "the bottom row", "the left column", "the middle column",
               "the right column", "the diagonal from top left", "the diagonal from top right"]


# --------------------------------------------------------------------------------------------
# Boards
# --------------------------------------------------------------------------------------------

def _lines_of(cells, mark) -> list[int]:
    """The numbers (0-7) of the lines ``mark`` fills."""
    return [n for n, line in enumerate(LINES) if all(cells[c] == mark for c in line)]


def _completing(cells, mark) -> list[int]:
    """The empty squares where ``mark`` would make three in a row."""
    return [c for c in range(9) if cells[c] == 0 and _lines_of(cells[:c] + [mark] + cells[c + 1:], mark)]


def _picture(cells) -> str:
    """The board as three rows of numbers, for a message."""
    return "\n".join("    " + "  ".join(str(cells[r * 3 + c]) for c in range(3)) for r in range(3))


def _line_words(n: int) -> str:
    a, b, c = (int(x) for x in LINES[n])
    return f"{_LINE_NAMES[n]} (squares {a}, {b}, {c})"


def _random_positions(rng, count: int, finished: bool):
    """Positions from random games, seen by the player to move; with ``finished`` games may be over."""
    out = []
    while len(out) < count:
        board, turn = [0] * 9, 1  # 1 is X here; turned into "mine/theirs" below
        stop = int(rng.integers(0, 10))
        for _ in range(stop):
            if _lines_of(board, 1) or _lines_of(board, 2) or 0 not in board:
                break
            empty = [c for c in range(9) if board[c] == 0]
            board[empty[int(rng.integers(len(empty)))]] = turn
            turn = 3 - turn
        over = bool(_lines_of(board, 1) or _lines_of(board, 2) or 0 not in board)
        if over and not finished:
            continue
        # the player to move is `turn`: their marks become 1
        out.append([0 if c == 0 else 1 if c == turn else 2 for c in board])
    return out


def _shown(value) -> str:
    if isinstance(value, dict) and NOT_PLAIN in value:
        return f"a {value[NOT_PLAIN]}"
    if type(value) is str:
        return "a str"
    return repr(value)


# --------------------------------------------------------------------------------------------
# Exercise 1: three in a row
# --------------------------------------------------------------------------------------------

def _fixed_line_cases():
    """(board, mark, expected) cases: every line for both marks, near misses, a full board."""
    cases = [([0] * 9, 1, False), ([0] * 9, 2, False)]
    for n, line in enumerate(LINES):
        for mark in (1, 2):
            other = 3 - mark
            cells = [0] * 9
            for c in line:
                cells[c] = mark
            spare = [c for c in range(9) if cells[c] == 0]
            for c in spare[:2]:  # two of the other marks elsewhere: a real-looking board
                cells[c] = other
            if _lines_of(cells, other):
                cells[spare[0]] = 0
            cases.append((cells, mark, True))
            cases.append((cells, other, False))
    draw = [1, 2, 1, 1, 2, 2, 2, 1, 1]  # X O X / X O O / O X X: a full board, no line
    cases += [(draw, 1, False), (draw, 2, False)]
    two_and_other = [1, 1, 2, 0, 2, 0, 0, 0, 0]  # two in a row, then the other mark
    cases += [(two_and_other, 1, False), (two_and_other, 2, False)]
    return cases


def _where(case: Case) -> str:
    cells, mark = case.args
    return f"For this board and mark={mark}:\n{_picture(cells)}\n"


def _line_answer(reply, case: Case) -> bool:
    """True or False from the adapter's reply ``{"answer": ..., "changed": [...]}``, else a Fail."""
    answer = reply["answer"]
    if reply["changed"]:
        raise Fail(f"{_where(case)}three_in_a_row changed the board it was given (square {reply['changed'][0]}). "
                   "It should only look at the squares, never write into them.")
    if type(answer) is not bool:
        hint = " Did you forget `return`?" if answer is None else ""
        raise Fail(f"{_where(case)}three_in_a_row returned {_shown(answer)}; it should return True or False.{hint}")
    return answer


class ThreeInARow(Task):
    """Exercise 1: ``three_in_a_row(board, mark)`` is True when ``mark`` fills a row, column or diagonal.

    Params: ``seed`` and ``cases`` (random positions after the fixed cases).
    """

    name = "tictactoe.ThreeInARow"

    def run(self, student):
        rng = np.random.default_rng(int(self.params.get("seed", 0)))
        cases = _fixed_line_cases()
        for cells in _random_positions(rng, int(self.params.get("cases", 30)), finished=True):
            for mark in (1, 2):
                cases.append((cells, mark, bool(_lines_of(cells, mark))))
        FunctionCases("three_in_a_row", read=_line_answer,
                      wrong=lambda answer, case: _where(case) + self._diagnose(student, *case.args, case.expected)
                      ).run(student, [Case((cells, mark), expected, label=f"three_in_a_row(board, {mark})")
                                      for cells, mark, expected in cases])
        return f"three_in_a_row is right on all {len(cases)} boards: every row, column and diagonal, for both marks."

    def _diagnose(self, student, cells, mark, expected) -> str:
        if expected:
            n = _lines_of(cells, mark)[0]
            return (f"Your function said False, but mark {mark} fills {_line_words(n)}. Check all 8 lines: "
                    "3 rows, 3 columns and 2 diagonals (the list LINES has them all).")
        if cells == [0] * 9:
            return ("Your function said True, but the board is empty. Three empty squares in a line are the same "
                    "as each other, but they are not three of `mark`: check that each square equals mark.")
        other = 3 - mark

        def says_true(board) -> bool:
            return student.call("three_in_a_row", board, mark, label=f"three_in_a_row(board, {mark})")["answer"] is True

        if says_true([other, other, other, mark, 0, 0, 0, 0, mark]):  # only the other mark has a line
            return (f"Your function said True, but no line is filled with {mark}: it counts a line of the other "
                    f"mark ({other}) too. Check that the three squares hold `mark`, not just the same number.")
        if says_true([mark, mark, 0, other, 0, 0, 0, 0, 0]):  # two of mark, and nothing more
            return (f"Your function said True, but no line is filled with {mark}: three squares in a line must "
                    "ALL hold mark (two out of three is not enough).")
        return f"Your function said True, but no row, column or diagonal is filled with {mark}."


# --------------------------------------------------------------------------------------------
# Exercise 2: the rule player
# --------------------------------------------------------------------------------------------

def _rule_for(cells):
    """(which rule decides, the squares it allows) for a position that is not over."""
    wins = _completing(cells, 1)
    if wins:
        return "win", wins
    blocks = _completing(cells, 2)
    if blocks:
        return "block", blocks
    if cells[CENTRE] == 0:
        return "centre", [CENTRE]
    corners = [c for c in CORNERS if cells[c] == 0]
    if corners:
        return "corner", corners
    return "side", [c for c in SIDES if cells[c] == 0]


def _positions(table: str) -> list[tuple[str, list[int]]]:
    """(description, board) pairs from lines of a board's three rows, then its description."""
    out = []
    for line in table.strip().splitlines():
        top, middle, bottom, description = line.split(maxsplit=3)
        out.append((description, [int(c) for c in top + middle + bottom]))
    return out


# The exact cases, in the order they are asked (the board's rows, top first; 1 you, 2 the opponent);
# each is checked against _rule_for by the tests.
MOVE_CASES = _positions("""
    000 000 000  an empty board (you move first)
    200 000 000  the opponent took a corner first
    000 020 000  the opponent took the centre first
    120 012 000  you can win on the diagonal
    122 100 000  you can win on a column
    200 010 200  the opponent threatens the left column
    002 012 000  the opponent threatens the right column
    000 010 220  the opponent threatens the bottom row
    110 220 000  you can win, and the opponent could win too
    210 200 010  you can win down the middle, and the opponent could win too
    100 020 002  nothing to win or block, the centre is taken
    212 020 121  only sides are left
""")


def _move_problem(answer, cells) -> str | None:
    if answer is None:
        return "returned None: did you forget `return`? Every path through your function must return a square."
    if type(answer) is not int:
        return f"returned {_shown(answer)}, but a move is one whole number from 0 to 8 (the square to play)."
    if not 0 <= answer <= 8:
        return f"returned {answer}, but the squares are numbered 0 to 8."
    if cells[answer] != 0:
        return f"chose square {answer}, which is taken already. Only play on an empty square (a 0)."
    return None


def _wrong_move(rule, allowed, move, cells) -> str:
    squares = " or ".join(str(s) for s in allowed)
    if rule == "win":
        if move in _completing(cells, 2):
            return (f"Your player blocked at {move}, but it could WIN at {squares}. Look for your own winning "
                    "square first: winning ends the game, so there is nothing left to block.")
        return (f"Your player could win at {squares} (three of your marks, 1, in a row) but played {move}. "
                "First try each empty square with your mark (1): if three_in_a_row says True, play there.")
    if rule == "block":
        return (f"The opponent has two in a row and wins at {squares} next move, but your player played {move}. "
                "When you cannot win, try each empty square with the OPPONENT's mark (2): if that would give "
                "them three in a row, play there to block it.")
    if rule == "centre":
        return (f"Nothing to win or block here and the centre (square 4) is free, but your player played {move}. "
                "After winning and blocking comes the centre.")
    if rule == "corner":
        return (f"Nothing to win or block and the centre is taken, so a corner ({squares}) comes next, but your "
                f"player played the side square {move}. Try the corners 0, 2, 6, 8 before the sides.")
    return f"Your player played {move}, but here it should play {squares}."


RULE_PLAYER = "Your rule_player"


def _position(case: Case) -> str:
    return f"In this position ({case.about}; 1 is you, 2 the opponent, 0 empty):\n{_picture(case.args[0])}\n"


def _move(reply, case: Case) -> int:
    """The square from the adapter's reply, else a Fail that names what is wrong with it."""
    if reply["changed"]:
        square = reply["changed"][0]
        raise Fail(f"{_position(case)}Your rule_player changed the board it was given (square {square}). To try "
                   "a move, put the mark on a copy (board.copy()), or put the 0 back afterwards.")
    problem = _move_problem(reply["answer"], case.args[0])
    if problem:
        raise Fail(f"{_position(case)}Your rule_player {problem}")
    return reply["answer"]


def _wrong_rule(move, case: Case) -> str:
    cells = case.args[0]
    rule, allowed = _rule_for(cells)
    return _position(case) + _wrong_move(rule, allowed, move, cells)


RULE_MOVES = FunctionCases("rule_player", read=_move, same=lambda move, allowed: move in allowed, wrong=_wrong_rule)


class RuleMoves(Task):
    """Exercise 2: in each position the rule player's move is one its rules allow.

    Win if you can; else block the opponent's win; else the centre; else a corner; else a side.
    Params: ``seed`` and ``cases`` (random positions after :data:`MOVE_CASES`).
    """

    name = "tictactoe.RuleMoves"

    def run(self, student):
        rng = np.random.default_rng(int(self.params.get("seed", 0)))
        cases = list(MOVE_CASES)
        cases += [("a position from a random game", cells)
                  for cells in _random_positions(rng, int(self.params.get("cases", 40)), finished=False)]
        RULE_MOVES.run(student, [Case((cells,), _rule_for(cells)[1], label=RULE_PLAYER, about=description)
                                 for description, cells in cases])
        return (f"Your rule player follows its rules in all {len(cases)} positions: it wins when it can, blocks "
                "when it must, then takes the centre, a corner or a side.")


class RuleGames(Task):
    """Exercise 2: one game per seed against the random player (who starts is decided by the seed).

    The player must win at least WIN_RATE and lose at most LOSS_RATE of them. Params: ``seeds``.
    """

    name = "tictactoe.RuleGames"

    def run(self, student):
        seeds = [int(s) for s in self.params.get("seeds", range(200))]
        if not seeds:
            raise Fail("Give at least one seed, for example seeds=range(200).")
        env = TicTacToeEnv(opponent="random", first_player="random")
        counts = {"win": 0, "loss": 0, "draw": 0}
        for seed in seeds:
            state, info = env.reset(seed=seed)
            done = False
            while not done:
                cells = [int(c) for c in state]
                reply = student.call("rule_player", cells, label=RULE_PLAYER)
                problem = _move_problem(reply["answer"], cells)
                if problem:
                    raise Fail(f"In the game with seed {seed}, in this position (1 is you, 2 the opponent):\n"
                               f"{_picture(cells)}\nyour rule_player {problem}")
                state, _, done, _, info = env.step(reply["answer"])
            counts[info["outcome"]] += 1
        games = len(seeds)
        wins, losses, draws = (counts[k] / games for k in ("win", "loss", "draw"))
        tally = (f"Against the random player your rule player won {wins:.1%}, lost {losses:.1%} and drew "
                 f"{draws:.1%} of {games} games")
        if losses > LOSS_RATE:
            raise Fail(f"{tally}. It may lose at most {LOSS_RATE:.0%}. Losing to a random player usually means a "
                       "missing block: when the opponent has two in a row, your player must play the third square.")
        if wins < WIN_RATE:
            raise Fail(f"{tally}. It should win at least {WIN_RATE:.0%}. Does it take a winning square as soon as it "
                       "has one, before anything else? And the centre, then the corners, when nothing is urgent?")
        return f"{tally} (it needs {WIN_RATE:.0%} wins and at most {LOSS_RATE:.0%} losses)."
