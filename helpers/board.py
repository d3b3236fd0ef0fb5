"""A tic-tac-toe board to click on: you play against an opponent of your choice.

:class:`Board` shows nine square buttons, a status line and a **New game** button. Click an empty
square to put your mark there; the opponent (the random player, the perfect one, a function
``policy(board) -> square`` or an agent with ``get_action(state)``) answers at once. A click on a
taken square, or after the game is over, is refused with a message saying what to do instead.

The game underneath is the course's ``TicTacToe-v0`` (:class:`helpers.envs.TicTacToeEnv`), with
you as its agent, so the board, the rules and the opponents are exactly the ones agents train on.

With ``values=`` a small number (or word) is written under the squares: what an agent thinks each
square is worth. By default they are the opponent's values on the board where it last chose a
move, the square it took included: the function gets that board the way the opponent saw it (its
marks 1, yours 2) and returns 9 values; ``None`` leaves a square blank. With ``values_for="you"``
they are for the board in front of you, from your side: what the function would play in your place.

>>> board = Board(opponent=lambda cells: 8 if cells[8] == 0 else 6, seed=0)  # it likes the corners
>>> board.buttons[4].click()  # the centre
>>> board.cells
[0, 0, 0, 0, 1, 0, 0, 0, 2]
>>> board.buttons[4].click()  # taken: refused
>>> board.message
'Square 4 is taken already. Choose an empty square.'
>>> labelled = Board(opponent=lambda cells: 8, first="opponent", values=lambda cells: [float(i) for i in range(9)])
>>> [labelled.labels[i].value for i in (0, 8)]  # on the empty board it chose 8, its largest value
['0', '<b>8</b>']
"""

from __future__ import annotations

import html
import re
from typing import Any, Callable, Sequence

import ipywidgets as widgets
import numpy as np
from PIL import Image

from helpers.demos import not_done_message
from helpers.envs.tictactoe import AGENT_COLOUR, EMPTY, MINE, OPPONENT_COLOUR, SWAP_MARKS, TicTacToeEnv

FIRST = {"you": "agent", "opponent": "opponent", "random": "random"}
VALUE_SIDES = ("opponent", "you")
_CELL = "72px"  # a square button, and its column of the grid
_LABEL = "28px"  # the strip under a square for its value: one line of an HTML widget
# An empty square's text: a button in the browser redraws its text only when the new text is not
# empty, so "" left the last game's marks on the squares after New game.
NO_MARK = "\u00a0"


def _hex(colour: tuple[int, int, int]) -> str:
    return "#{:02x}{:02x}{:02x}".format(*colour)


class Board:
    """Play tic-tac-toe by clicking, against an opponent. Show it by putting it on a cell's last line.

    Args:
        opponent: ``"random"`` (default), ``"perfect"`` (never loses), a function
            ``policy(board) -> square`` or an agent with ``get_action(state)``. It sees the board
            from its own side: its marks as 1, yours as 2, like an agent in ``TicTacToe-v0``.
        first: who moves first (and plays X): ``"you"`` (default), ``"opponent"`` or ``"random"``
            (decided again at every new game).
        values: optional function ``values(board) -> 9 values`` written under the squares that
            were empty (numbers are rounded; the largest one is shown in bold). Called after every move.
        values_for: ``"opponent"`` (default): the values of the board on which the opponent last
            chose a move, from its side (its marks are 1), so they show why it played where it did;
            blank until it has moved. ``"you"``: the values of the board in front of you, from your
            side (your marks are 1).
        seed: seeds the first game (the random opponent's moves), so a demo repeats exactly.
        exercise: named in the message shown while the opponent is an unfinished exercise.

    Attributes:
        buttons: the 9 square buttons, numbered like the actions (0 top left, 8 bottom right).
        labels: the 9 value labels under them (empty when ``values`` is None).
        status: the status line (``ipywidgets.HTML``); ``message`` is its text without markup.
        new_game_button: the **New game** button.
        env: the game underneath (a :class:`helpers.envs.TicTacToeEnv`).
        outcome: None while the game goes on, then ``"win"`` (you won), ``"loss"`` or ``"draw"``.
        error: the exception that stopped the opponent or ``values`` last, if any.
    """

    def __init__(
        self,
        opponent: Any = "random",
        *,
        first: str = "you",
        values: Callable[[np.ndarray], Sequence] | None = None,
        values_for: str = "opponent",
        seed: int | None = None,
        exercise: str = "the exercise above",
    ):
        if first not in FIRST:
            raise ValueError(f'first={first!r} is not a choice: write first="you", first="opponent" '
                             'or first="random".')
        if values is not None and not callable(values):
            raise TypeError("values must be a function that takes the board and gives 9 values, "
                            f"for example values=lambda board: agent.q[board_index(board)], not {values!r}.")
        if values_for not in VALUE_SIDES:
            raise ValueError(f'values_for={values_for!r} is not a choice: write "opponent" or "you".')
        self.env = TicTacToeEnv(opponent=opponent, first_player=FIRST[first], render_mode="rgb_array")
        self.values, self.values_for, self.exercise = values, values_for, exercise
        self._seed = seed
        self.outcome: str | None = None
        self.error: BaseException | None = None
        self._chosen_on: np.ndarray | None = None  # the board (your side) on which the opponent last moved
        self.message = ""
        self._playing = False
        self._stopped = False  # the opponent failed: this game cannot go on

        self.buttons = [
            widgets.Button(description=NO_MARK, tooltip=f"square {i}",
                           layout=widgets.Layout(width=_CELL, height=_CELL, margin="0"),
                           style={"font_size": "28px", "font_weight": "bold"})
            for i in range(9)
        ]
        for square, button in enumerate(self.buttons):
            button.on_click(lambda _button, square=square: self.play(square))
        shown = None if values is not None else "none"  # no empty strip under the squares without values
        # The label is as high as an HTML widget's line (28 px), and each square's box is exactly as wide
        # as its column, with no margin and nothing to scroll: a box narrower or lower than what it holds
        # shows scrollbars, which hide the numbers under the squares.
        self.labels = [widgets.HTML("", layout=widgets.Layout(width=_CELL, height=_LABEL, margin="0", display=shown))
                       for _ in range(9)]
        squares = [widgets.VBox([b, label], layout=widgets.Layout(align_items="center", width=_CELL, margin="0",
                                                                  overflow="visible"))
                   for b, label in zip(self.buttons, self.labels)]
        grid = widgets.GridBox(squares, layout=widgets.Layout(grid_template_columns=f"repeat(3, {_CELL})",
                                                               grid_gap="4px", width="max-content"))
        self.status = widgets.HTML("")
        self.new_game_button = widgets.Button(description="New game", icon="refresh",
                                              tooltip="Clear the board and start again")
        self.new_game_button.on_click(lambda _button: self.new_game())
        self.widget = widgets.VBox([grid, self.status, self.new_game_button])
        self.new_game()

    # -- playing -----------------------------------------------------------------------------------

    def new_game(self) -> None:
        """Clear the board and start a game (the opponent moves first if it is its turn)."""
        seed, self._seed = self._seed, None  # only the first game is seeded: later ones differ
        self.outcome, self.error, self._chosen_on = None, None, None
        self._playing, self._stopped = False, False
        ok = self._opponent_turn(lambda: self.env.reset(seed=seed))
        if ok is None:
            return
        self._playing = True
        _, info = ok
        self._remember_choice(info)
        you = info["agent_mark"]
        started = ("You play X and move first." if you == "X"
                   else f"The opponent (X) started in square {info['opponent_action']}. You play O.")
        if you == "X" and self.values is not None and self.values_for == "opponent":
            started += " The numbers appear when the opponent has moved: its values for each square."
        self._refresh(f"{started} Click an empty square.")

    def play(self, square: int) -> bool:
        """Put your mark on ``square`` (what a click does); the opponent then replies.

        Returns True if the move was made, False if it was refused (the message says why).
        """
        if isinstance(square, bool) or not isinstance(square, (int, np.integer)) or not 0 <= square <= 8:
            raise ValueError(f"A square is a whole number from 0 to 8, not {square!r}.")
        if not self._playing:
            if self._stopped:
                words = ("This game stopped because the opponent could not move. Fix the opponent, run its cell, "
                         "then run this cell again to make a new board.")
            else:
                words = "The game is over. Press <b>New game</b> to play again."
            self._say(words, "#b35900")
            return False
        if self.env._board[square] != EMPTY:
            self._say(f"Square {square} is taken already. Choose an empty square.", "#b35900")
            return False
        result = self._opponent_turn(lambda: self.env.step(square))
        if result is None:
            return False
        _, _, terminated, _, info = result
        replied = info["opponent_action"]
        self._remember_choice(info)
        if terminated:
            self._playing = False
            self.outcome = info["outcome"]
            ending = {"win": "You win! 🎉", "loss": f"The opponent played {replied} and wins.",
                      "draw": "It's a draw: the board is full and nobody has three in a row."}[self.outcome]
            self._refresh(f"{ending} Press <b>New game</b> to play again.")
        else:
            self._refresh(f"You played {square}; the opponent played {replied}. Your turn.")
        return True

    def _remember_choice(self, info: dict) -> None:
        square = info.get("opponent_action")
        if square is not None:  # it moved: the board it chose on is this one without its new mark
            self._chosen_on = self.env._board.copy()
            self._chosen_on[square] = EMPTY

    def _opponent_turn(self, move):
        """Run ``move`` (a reset or a step, in which the opponent may move); show its errors."""
        try:
            return move()
        except NotImplementedError as error:
            self.error = error
            self._playing, self._stopped = False, True
            self._refresh(not_done_message(self.exercise), "#b35900")
        except Exception as error:  # a button's errors are otherwise hidden in a log: show them here
            self.error = error
            self._playing, self._stopped = False, True
            self._refresh(f"⚠️ The opponent stopped with an error: <code>{html.escape(type(error).__name__)}: "
                          f"{html.escape(str(error))}</code>. Fix it, run its cell, then make a new board.",
                          "#b30000")
        return None

    # -- what the board shows ---------------------------------------------------------------------

    @property
    def cells(self) -> list[int]:
        """The board from your side: 0 empty, 1 your mark, 2 the opponent's."""
        return [int(c) for c in self.env._board]

    def picture(self) -> Image.Image:
        """The board as a picture (you in blue, the opponent in red), e.g. for a page without widgets."""
        return Image.fromarray(self.env.render())

    def _marks(self) -> dict[int, str]:
        you_x = self.env._agent_first
        return {MINE: "X" if you_x else "O", EMPTY: NO_MARK} | {2: "O" if you_x else "X"}

    def _refresh(self, text: str, colour: str | None = None) -> None:
        marks = self._marks()
        for square, button in enumerate(self.buttons):
            cell = int(self.env._board[square])
            button.description = marks[cell]
            button.style.text_color = _hex(AGENT_COLOUR if cell == MINE else OPPONENT_COLOUR)
            button.tooltip = f"square {square}" + ("" if cell == EMPTY else " (taken)")
        trouble = self._show_values()
        self._say(text + trouble, colour)

    def _show_values(self) -> str:
        """Write ``values`` under the squares empty on the board they are for (and not yours now);
        return a warning for the status line, or ""."""
        shown, trouble = [""] * 9, ""
        board = self.env._board if self.values_for == "you" else self._chosen_on
        if self.values is not None and board is not None:
            view = board if self.values_for == "you" else SWAP_MARKS[board]
            try:
                given = list(self.values(view.copy()))
                if len(given) != 9:
                    raise ValueError(f"values gave {len(given)} values; it should give 9, one per square.")
            except NotImplementedError as error:
                self.error, given = error, [None] * 9
                trouble = "<br>" + not_done_message(self.exercise)
            except Exception as error:
                self.error, given = error, [None] * 9
                trouble = (f"<br>⚠️ values stopped with <code>{html.escape(type(error).__name__)}: "
                           f"{html.escape(str(error))}</code>")
            numbers = {i: float(v) for i, v in enumerate(given) if board[i] == EMPTY
                       and isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)
                       and np.isfinite(v)}
            # all equal (a board it never learned about: all 0), nothing is "the largest"
            best = max(numbers.values()) if len(set(numbers.values())) > 1 else None
            for i, v in enumerate(given):
                if board[i] != EMPTY or v is None or self.env._board[i] == MINE:
                    continue  # taken then, or yours since (your last move ended the game)
                text = f"{numbers[i]:.3g}" if i in numbers else html.escape(str(v))
                shown[i] = f"<b>{text}</b>" if i in numbers and numbers[i] == best else text
        for label, text in zip(self.labels, shown):
            label.value = text
        return trouble

    def _say(self, text: str, colour: str | None = None) -> None:
        self.message = html.unescape(re.sub(r"<br>", " ", re.sub(r"<(?!br>)[^>]+>", "", text)))
        self.status.value = f'<span style="color:{colour}">{text}</span>' if colour else text

    def _repr_mimebundle_(self, **kwargs):
        return self.widget._repr_mimebundle_(**kwargs)
