"""The tic-tac-toe checkers pass right answers, fail stubs kindly, and name each usual mistake.

The game thresholds (helpers.checks.tictactoe.WIN_RATE, LOSS_RATE) are measured by
benchmarks/thresholds_09.py; the records behind them are in benchmarks/README.md ("Lesson 09").
The thresholds are 80% wins and at most 4% losses; the tests below replay the visible and hidden seeds.
"""

import numpy as np
import pytest

from helpers.checks import CheckFailed
from helpers.checks.tictactoe import check_rule_player_games, check_rule_player_moves, check_three_in_a_row
from helpers.envs.tictactoe import LINES

HIDDEN_SEEDS = range(5000, 5400)


def stub(*args, **kwargs):
    raise NotImplementedError()


# ---------------------------------------------------------------- Exercise 1: three in a row

def three_in_a_row(board, mark):
    return bool((np.asarray(board)[LINES] == mark).all(axis=1).any())


def _rows_only(board, mark):
    return any(board[r] == board[r + 1] == board[r + 2] == mark for r in (0, 3, 6))


def _no_diagonals(board, mark):
    return any(all(board[c] == mark for c in line) for line in LINES[:6])


def _ignores_mark(board, mark):
    return any(board[a] == board[b] == board[c] for a, b, c in LINES)


def _ignores_mark_but_not_empty(board, mark):
    return any(board[a] == board[b] == board[c] != 0 for a, b, c in LINES)


def _two_is_enough(board, mark):
    return any(sum(board[c] == mark for c in line) >= 2 for line in LINES)


def _prints(board, mark):
    print(three_in_a_row(board, mark))


def _returns_number(board, mark):
    return int(three_in_a_row(board, mark))


def _writes_on_board(board, mark):
    board[4] = mark
    return three_in_a_row(board, mark)


WRONG_THREE = {
    "mark 1 fills the left column": _rows_only,
    "fills the diagonal": _no_diagonals,
    "the board is empty": _ignores_mark,
    r"counts a line of the other mark": _ignores_mark_but_not_empty,
    "two out of three is not enough": _two_is_enough,
    "forget `return`": _prints,
    "returned 0; it should return True or False": _returns_number,
    "changed the board it was given": _writes_on_board,
}


def test_three_in_a_row_right_answers_pass(capsys):
    check_three_in_a_row(three_in_a_row)
    check_three_in_a_row(lambda board, mark: any(all(board[c] == mark for c in line) for line in LINES),
                         seed=99, cases=60)
    assert capsys.readouterr().out.count("✅") == 2


@pytest.mark.parametrize("mistake", WRONG_THREE)
def test_three_in_a_row_names_the_mistake(mistake):
    with pytest.raises(CheckFailed, match=mistake):
        check_three_in_a_row(WRONG_THREE[mistake])


def test_three_in_a_row_stub_is_friendly():
    with pytest.raises(CheckFailed, match="Exercise 1 isn't done yet"):
        check_three_in_a_row(stub)


def test_three_in_a_row_shows_the_board():
    with pytest.raises(CheckFailed) as failed:
        check_three_in_a_row(_rows_only)
    assert "mark=1:\n    1  2  2\n    1  0  0\n    1  0  0\n" in str(failed.value)  # the left column


# ---------------------------------------------------------------- Exercise 2: the rule player

ORDER = (4, 0, 2, 6, 8, 1, 3, 5, 7)  # centre, corners, sides


def make_player(win=True, block=True, order=ORDER, block_first=False):
    """A rule player; leaving a rule out or reordering them makes the usual mistakes."""
    def player(board):
        empty = [c for c in range(9) if board[c] == 0]
        marks = [(1, win), (2, block)]
        for mark, use in (marks[::-1] if block_first else marks):
            for c in empty:
                after = list(board)
                after[c] = mark
                if use and three_in_a_row(after, mark):
                    return c
        return next(c for c in order if board[c] == 0)
    return player


rule_player = make_player()


def rule_player_numpy(board):
    """Also right: other code, numpy integers returned, random among equal squares."""
    rng = np.random.default_rng(int(np.sum(board)))
    for mark in (1, 2):
        options = []
        for c in np.flatnonzero(board == 0):
            trial = board.copy()
            trial[c] = mark
            if three_in_a_row(trial, mark):
                options.append(c)
        if options:
            return rng.choice(options)
    for group in ([4], [0, 2, 6, 8], [1, 3, 5, 7]):
        free = [c for c in group if board[c] == 0]
        if free:
            return np.int64(rng.choice(free))


def _forgets_to_undo(board):
    empty = [c for c in range(9) if board[c] == 0]
    for c in empty:
        board[c] = 1
        if three_in_a_row(board, 1):
            return c
    return empty[0]


def _no_side_rule(board):
    for c in (4, 0, 2, 6, 8):
        if board[c] == 0:
            return make_player()(board)
    return None


def _returns_list(board):
    return [rule_player(board)]


WRONG_PLAYERS = {
    "wins at 3, 6 next move|wins at .* next move, but your player played": make_player(block=False),
    "could win at 8": make_player(win=False),
    "blocked at 5, but it could WIN at 2": make_player(block_first=True),
    "the centre .square 4. is free": make_player(order=(0, 2, 6, 8, 4, 1, 3, 5, 7)),
    "a corner .* comes next": make_player(order=(4, 1, 3, 5, 7, 0, 2, 6, 8)),
    "changed the board it was given": _forgets_to_undo,
    "did you forget `return`": _no_side_rule,
    "returned a list, but a move is one whole number": _returns_list,
    "which is taken already": lambda board: 4,
}


@pytest.mark.parametrize("player", [rule_player, rule_player_numpy])
def test_rule_moves_right_answers_pass(player, capsys):
    check_rule_player_moves(player)
    check_rule_player_moves(player, seed=77, cases=80)
    assert capsys.readouterr().out.count("✅") == 2


@pytest.mark.parametrize("mistake", WRONG_PLAYERS)
def test_rule_moves_name_the_mistake(mistake):
    with pytest.raises(CheckFailed, match=mistake):
        check_rule_player_moves(WRONG_PLAYERS[mistake])


def test_rule_moves_stub_and_a_stubbed_exercise_1_are_friendly():
    with pytest.raises(CheckFailed, match="Exercise 2 isn't done yet"):
        check_rule_player_moves(stub)

    def uses_stub(board):  # three_in_a_row not written yet
        return stub(board, 1)

    with pytest.raises(CheckFailed, match="Exercise 2 isn't done yet"):
        check_rule_player_games(uses_stub, seeds=range(3))


def test_rule_moves_crash_names_the_error():
    with pytest.raises(CheckFailed, match="crashed with IndexError"):
        check_rule_player_moves(lambda board: [][0])


def test_the_fixed_cases_are_real_positions_decided_by_the_rule_they_name():
    from judge.lessons.tictactoe import MOVE_CASES, _lines_of, _rule_for

    rules = []
    for description, cells in MOVE_CASES:
        mine, theirs = cells.count(1), cells.count(2)
        assert theirs in (mine, mine + 1), description  # it is "my" turn
        assert not _lines_of(cells, 1) and not _lines_of(cells, 2) and 0 in cells, description
        rule, allowed = _rule_for(cells)
        rules.append(rule)
        never_blocks = make_player(block=False)(cells)
        if rule == "block":
            assert never_blocks not in allowed, description  # each block case catches "never blocks"
        if rule == "win":
            assert make_player(win=False)(cells) not in allowed, description
    assert {"win", "block", "centre", "corner", "side"} == set(rules)


def test_rule_games_right_answers_pass_on_visible_and_hidden_seeds(capsys):
    check_rule_player_games(rule_player)
    check_rule_player_games(rule_player_numpy, seeds=HIDDEN_SEEDS)
    out = capsys.readouterr().out
    assert out.count("✅") == 2 and "won 89.0%, lost 0.0%" in out


@pytest.mark.parametrize("seeds", [range(200), HIDDEN_SEEDS])
def test_rule_games_a_player_that_never_blocks_loses_too_often(seeds):
    with pytest.raises(CheckFailed, match=r"lost [12]\d\.\d%.*missing block"):
        check_rule_player_games(make_player(block=False), seeds=seeds)


@pytest.mark.parametrize("seeds", [range(200), HIDDEN_SEEDS])
def test_rule_games_a_player_that_never_wins_on_purpose_wins_too_little(seeds):
    with pytest.raises(CheckFailed, match=r"should win at least 80%"):
        check_rule_player_games(make_player(win=False), seeds=seeds)


def test_rule_games_random_play_fails_and_an_illegal_move_is_named():
    def random_player(board):
        return int(np.random.default_rng(7).choice(np.flatnonzero(board == 0)))
    with pytest.raises(CheckFailed, match="lost"):
        check_rule_player_games(random_player, seeds=range(50))
    with pytest.raises(CheckFailed, match=r"(?s)In the game with seed 0, .*taken already"):
        check_rule_player_games(lambda board: 0, seeds=range(5))
