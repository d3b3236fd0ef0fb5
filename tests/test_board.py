"""The clickable board: whole games by simulated clicks, refused clicks, replies, values, errors."""

import doctest

import ipywidgets as widgets
import numpy as np
import pytest
from PIL import Image

import helpers.board
from helpers.board import NO_MARK, Board
from helpers.envs.tictactoe import LINES


def scripted(*squares):
    """An opponent that plays the given squares in order (it sees its own marks as 1)."""
    moves = iter(squares)
    return lambda board: next(moves)


def first_empty(cells):
    return next(i for i, c in enumerate(cells) if c == 0)


def click_until_over(board, choose=first_empty, limit=9):
    clicks = 0
    while board.outcome is None and clicks < limit:
        board.buttons[choose(board.cells)].click()
        clicks += 1
    return clicks


def test_doctests():
    assert doctest.testmod(helpers.board).failed == 0


def test_it_is_a_widget_with_nine_squares_a_status_line_and_a_new_game_button():
    board = Board()
    assert isinstance(board.widget, widgets.VBox)
    assert len(board.buttons) == 9 and all(isinstance(b, widgets.Button) for b in board.buttons)
    assert board.status in board.widget.children and board.new_game_button in board.widget.children
    assert "application/vnd.jupyter.widget-view+json" in board._repr_mimebundle_()
    assert board.cells == [0] * 9 and board.outcome is None
    assert "Click an empty square" in board.message
    assert [b.description for b in board.buttons] == [NO_MARK] * 9
    assert all(label.layout.display == "none" for label in board.labels)  # no values: no label strip


def test_a_whole_game_won_by_clicking():
    board = Board(opponent=scripted(3, 4))
    for square in (0, 1):
        board.buttons[square].click()
        assert board.outcome is None and "Your turn" in board.message
    assert board.cells == [1, 1, 0, 2, 2, 0, 0, 0, 0]
    assert [b.description for b in board.buttons[:5]] == ["X", "X", NO_MARK, "O", "O"]
    board.buttons[2].click()
    assert board.outcome == "win" and "You win" in board.message


def test_a_whole_game_lost_says_where_the_opponent_won():
    board = Board(opponent=scripted(3, 4, 5))
    for square in (0, 1, 8):
        board.buttons[square].click()
    assert board.outcome == "loss"
    assert board.message.startswith("The opponent played 5 and wins.")
    assert board.cells == [1, 1, 0, 2, 2, 2, 0, 0, 1]


def test_a_draw():
    board = Board(opponent=scripted(1, 4, 5, 6))
    for square in (0, 2, 3, 7, 8):
        board.buttons[square].click()
    assert board.outcome == "draw" and "draw" in board.message


def test_the_opponent_replies_to_every_click():
    board = Board(seed=0)
    board.buttons[4].click()
    assert board.cells.count(1) == 1 and board.cells.count(2) == 1
    replied = board.cells.index(2)
    assert f"the opponent played {replied}" in board.message


def test_a_taken_square_is_refused_with_a_message_and_nothing_changes():
    board = Board(opponent=scripted(8, 7))
    board.buttons[4].click()
    before = board.cells
    for square in (4, 8):  # yours, then the opponent's
        assert board.play(square) is False
        assert board.message == f"Square {square} is taken already. Choose an empty square."
        assert board.cells == before and board.outcome is None
    assert board.play(0) is True  # the game goes on


def test_a_click_after_the_game_is_refused_until_new_game():
    board = Board(opponent=scripted(3, 4, 5))
    for square in (0, 1, 2):
        board.buttons[square].click()
    assert board.outcome == "win"
    board.buttons[8].click()
    assert "The game is over" in board.message and "New game" in board.message
    assert board.cells[8] == 0
    board.new_game_button.click()
    assert board.cells == [0] * 9 and board.outcome is None
    # a button in the browser redraws only a text that is not empty: "" would leave the old marks on screen
    assert all(b.description == NO_MARK and NO_MARK.strip() == "" for b in board.buttons)
    assert board.play(8) is True


def test_whole_games_against_random_and_perfect_end_properly():
    outcomes = {"random": set(), "perfect": set()}
    for opponent in outcomes:
        board = Board(opponent=opponent, first="random", seed=1)
        for _ in range(20):
            clicks = click_until_over(board)
            assert board.outcome in ("win", "loss", "draw") and clicks <= 5
            cells = np.array(board.cells)
            if board.outcome == "win":
                assert (cells[LINES] == 1).all(axis=1).any()
            outcomes[opponent].add(board.outcome)
            board.new_game_button.click()
    assert "loss" in outcomes["perfect"] and "win" not in outcomes["perfect"]  # it never loses
    assert "win" in outcomes["random"]


def test_the_opponent_can_start_and_plays_x():
    board = Board(opponent=scripted(4, 0), first="opponent")
    assert board.cells == [0, 0, 0, 0, 2, 0, 0, 0, 0]
    assert board.buttons[4].description == "X" and "You play O" in board.message
    board.buttons[8].click()
    assert board.buttons[8].description == "O" and board.cells[0] == 2


def test_the_seed_repeats_the_first_game():
    def game(seed):
        board = Board(seed=seed)
        click_until_over(board)
        return board.cells
    assert game(3) == game(3)
    assert len({tuple(game(s)) for s in range(6)}) > 1


def test_an_agent_can_be_the_opponent():
    class Corners:
        def get_action(self, state):
            return next(i for i in (0, 2, 6, 8, 1, 3, 5, 7, 4) if state[i] == 0)

    board = Board(opponent=Corners())
    board.buttons[4].click()
    assert board.cells[0] == 2


def test_values_are_the_opponents_on_the_board_where_it_chose():
    seen = []

    def values(board):
        seen.append(board.tolist())
        return [i / 10 for i in range(9)]

    board = Board(opponent=scripted(8, 7), values=values)
    assert all(label.layout.display is None for label in board.labels)
    assert [label.value for label in board.labels] == [""] * 9 and seen == []  # it has not moved yet
    assert "numbers appear when the opponent has moved" in board.message
    board.buttons[0].click()
    assert seen[-1] == [2, 0, 0, 0, 0, 0, 0, 0, 0]  # what it saw before its reply; its marks are 1
    assert board.labels[0].value == ""  # taken on that board
    assert board.labels[8].value == "<b>0.8</b>"  # the square it took: its largest value, bold
    assert board.labels[7].value == "0.7"
    board.buttons[1].click()
    assert seen[-1] == [2, 2, 0, 0, 0, 0, 0, 0, 1]
    assert board.labels[8].value == "" and board.labels[7].value == "<b>0.7</b>"


def test_values_of_an_agent_that_moves_first_show_its_choice():
    def centre_then_first_empty(b):
        return 4 if b[4] == 0 else first_empty(b)

    board = Board(opponent=centre_then_first_empty, first="opponent",
                  values=lambda b: [float(b.sum())] * 4 + [9.0] + [0.0] * 4)
    assert board.cells[4] == 2 and board.labels[4].value == "<b>9</b>"  # chosen on the empty board
    board.buttons[8].click()  # it answers in square 0, on a board with its 4 (1) and your 8 (2)
    assert board.labels[0].value == "<b>3</b>" and board.labels[4].value == "" and board.labels[8].value == ""
    board.new_game()
    assert board.labels[4].value == "<b>9</b>" and board.labels[0].value == "0"  # a new game, a new choice


def test_values_for_you_and_blanks_and_words():
    board = Board(opponent=scripted(8), values=lambda b: [None, "win!", b[0]] + [0] * 6, values_for="you")
    board.buttons[0].click()
    assert board.labels[0].value == "" and board.labels[1].value == "win!"
    assert board.labels[2].value == "<b>1</b>" and board.labels[3].value == "0"  # b[0] is your mark: 1


def test_equal_values_are_not_bold_and_your_winning_square_has_none():
    board = Board(opponent=scripted(8, 7), values=lambda b: [0.0] * 9)  # a board it never learned: all 0
    board.buttons[0].click()
    assert [label.value for label in board.labels if label.value] == ["0"] * 8  # nothing is the largest
    board = Board(opponent=scripted(3, 4), values=lambda b: [9.0 if i == 4 else float(i) for i in range(9)])
    for square in (0, 1, 2):  # your third click wins: the numbers stay those of its last choice (square 4)
        board.buttons[square].click()
    assert board.outcome == "win" and board.labels[4].value == "<b>9</b>"
    assert board.labels[2].value == ""  # empty when it chose, but yours now


def test_values_that_fail_are_reported_but_the_game_goes_on():
    board = Board(opponent=scripted(8, 7), values=lambda b: [1, 2])
    assert board.play(0) is True and board.cells[8] == 2
    assert "should give 9" in board.message
    assert board.play(1) is True and board.cells[7] == 2


def test_an_unfinished_opponent_is_waited_for_politely():
    def unfinished(board):
        raise NotImplementedError()

    board = Board(opponent=unfinished, exercise="Exercise 2")
    board.buttons[4].click()
    assert "waiting for Exercise 2" in board.message
    assert isinstance(board.error, NotImplementedError)
    board.buttons[0].click()
    assert "opponent could not move" in board.message and board.cells[0] == 0  # no more moves in a broken game


def test_an_opponent_that_crashes_is_shown_not_raised():
    board = Board(opponent=lambda board: "centre")
    board.buttons[0].click()
    assert "stopped with an error" in board.message and "whole number from 0 to 8" in board.message


def test_a_picture_of_the_board():
    board = Board(opponent=scripted(8))
    board.buttons[4].click()
    picture = board.picture()
    assert isinstance(picture, Image.Image) and picture.size[0] >= 300
    assert len(set(map(tuple, np.asarray(picture).reshape(-1, 3).tolist()[::97]))) > 2  # more than a blank page


def test_play_needs_a_square_number():
    with pytest.raises(ValueError, match="whole number from 0 to 8"):
        Board().play(9)


@pytest.mark.parametrize("kwargs, words", [
    ({"first": "me"}, 'first="you"'),
    ({"values": [1] * 9}, "values must be a function"),
    ({"values_for": "agent"}, '"opponent" or "you"'),
    ({"opponent": "perfekt"}, 'Did you mean "perfect"'),
])
def test_bad_arguments_say_how_to_fix_them(kwargs, words):
    with pytest.raises((ValueError, TypeError), match=words):
        Board(**kwargs)


def _px(size) -> float:
    return float(str(size).removesuffix("px")) if size else 0.0


def test_each_square_fits_in_its_column_with_nothing_to_scroll():
    # Measured in JupyterLab (headless Chromium): a square's box 4 px narrower than its 72 px button
    # (a 2 px margin in a 72 px column) and a 20 px strip for a 28 px line of text made every square
    # scroll, and the scrollbars hid the numbers under the squares.
    board = Board(values=lambda cells: [0.5] * 9)
    grid = board.widget.children[0]
    column = _px(grid.layout.grid_template_columns.removeprefix("repeat(3,").removesuffix(")").strip())
    for square, box in enumerate(grid.children):
        button, label = box.children
        margin = _px((box.layout.margin or "0").split()[0])
        assert box.layout.overflow == "visible", f"square {square}'s box would show scrollbars"
        assert _px(box.layout.width) + 2 * margin <= column, f"square {square}'s box is wider than its column"
        assert _px(button.layout.width) <= _px(box.layout.width), f"square {square}'s button is wider than its box"
        assert _px(label.layout.height) >= 28, f"the number under square {square} is cut: a line of text is 28 px"
