"""Tic-tac-toe as a Gymnasium environment: one agent against a built-in opponent.

The board is 9 numbers seen from the player whose turn it is: 0 empty, 1 mine, 2 theirs. Cells
are numbered like a phone keypad read from the top left::

    0 | 1 | 2
    3 | 4 | 5
    6 | 7 | 8

Besides :class:`TicTacToeEnv`, this module has a perfect player (:func:`perfect_policy`, it never
loses) and :func:`board_index`, which turns a board into one whole number for a q-table.

>>> board = [1, 1, 0,
...          2, 2, 0,
...          0, 0, 0]
>>> perfect_policy(board)  # it completes its own row rather than block the other one
2
>>> board_index(board)
220
"""

from __future__ import annotations

import difflib
import functools
from typing import Any, Callable

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from PIL import Image, ImageDraw, ImageFont

from helpers.spaces import action_problem
from helpers.wrappers import InvalidActionError

EMPTY, MINE, THEIRS = 0, 1, 2

# The 8 ways to make three in a row: 3 rows, 3 columns, 2 diagonals.
LINES = np.array(
    [[0, 1, 2], [3, 4, 5], [6, 7, 8], [0, 3, 6], [1, 4, 7], [2, 5, 8], [0, 4, 8], [2, 4, 6]]
)
_LINE_TUPLES = tuple(tuple(int(c) for c in line) for line in LINES)

# Indexing this with a board swaps the two players' marks (0 stays 0, 1 <-> 2).
SWAP_MARKS = np.array([EMPTY, THEIRS, MINE])

OPPONENT_NAMES = ("random", "perfect")
FIRST_PLAYERS = ("agent", "opponent", "random")
OUTCOMES = ("win", "loss", "draw", "illegal")


# ----------------------------------------------------------------------------------------------
# Board helpers and the perfect player
# ----------------------------------------------------------------------------------------------


def board_index(board) -> int:
    """Number a board from 0 to 3**9 - 1 (19682), so a q-table can be a numpy array.

    Each cell is one digit of a number in base 3, cell 0 being the lowest digit.

    >>> board_index([0, 0, 0, 0, 0, 0, 0, 0, 0])
    0
    >>> board_index([2, 2, 2, 2, 2, 2, 2, 2, 2])
    19682
    """
    cells = np.asarray(board).reshape(-1)
    if cells.shape != (9,) or not np.isin(cells, (EMPTY, MINE, THEIRS)).all():
        raise ValueError(
            f"board_index needs a board of 9 cells, each 0 (empty), 1 or 2; got {_short(board)}."
        )
    return int(cells.astype(np.int64) @ (3 ** np.arange(9, dtype=np.int64)))


def _line_of(board: tuple, mark: int) -> tuple | None:
    for line in _LINE_TUPLES:
        if board[line[0]] == board[line[1]] == board[line[2]] == mark:
            return line
    return None


@functools.lru_cache(maxsize=None)
def _move_scores(board: tuple) -> tuple:
    """How good each empty cell is for the player to move (1 = mine), playing perfectly after.

    A win scores 1 + the number of cells still empty (so quicker wins score more), a loss the
    negative of that, a draw 0. Occupied cells get None. About 4,500 boards, each worked out once.
    """
    scores = []
    for cell in range(9):
        if board[cell] != EMPTY:
            scores.append(None)
            continue
        after = board[:cell] + (MINE,) + board[cell + 1:]
        empty_left = after.count(EMPTY)
        if _line_of(after, MINE) is not None:
            scores.append(1 + empty_left)
        elif empty_left == 0:
            scores.append(0)
        else:
            # The other player moves next: their best is our worst.
            swapped = tuple(THEIRS if c == MINE else MINE if c == THEIRS else EMPTY for c in after)
            scores.append(-max(s for s in _move_scores(swapped) if s is not None))
    return tuple(scores)


def best_moves(board) -> list[int]:
    """All the cells a perfect player could choose (board seen by the player to move, 1 = mine).

    >>> best_moves([0] * 9)  # on an empty board every cell is as good: all lead to a draw
    [0, 1, 2, 3, 4, 5, 6, 7, 8]
    >>> best_moves([2, 2, 0,
    ...             0, 1, 0,
    ...             0, 0, 0])  # only cell 2 stops the other player's row
    [2]
    """
    cells = tuple(int(c) for c in np.asarray(board).reshape(-1))
    if len(cells) != 9 or any(c not in (EMPTY, MINE, THEIRS) for c in cells):
        raise ValueError(f"A board has 9 cells, each 0 (empty), 1 or 2; got {_short(board)}.")
    if EMPTY not in cells or _line_of(cells, MINE) or _line_of(cells, THEIRS):
        raise ValueError(f"This game is already over, so there is no move to choose: {_short(board)}.")
    scores = _move_scores(cells)
    top = max(s for s in scores if s is not None)
    return [cell for cell, s in enumerate(scores) if s == top]


def perfect_policy(state) -> int:
    """A player that never loses: the first of :func:`best_moves` (the same move every time).

    Use it as an agent (``helpers.evaluate(env, perfect_policy, seeds=...)``) or as an opponent.
    """
    return best_moves(state)[0]


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


# ----------------------------------------------------------------------------------------------
# Drawing
# ----------------------------------------------------------------------------------------------

SIZE = 360  # the board is SIZE x SIZE pixels, with a caption strip below it
STRIP = 72
BACKGROUND = (250, 250, 247)
INK = (45, 45, 45)  # grid, winning line and captions
FAINT = (185, 185, 185)  # the numbers of empty cells
AGENT_COLOUR = (31, 110, 200)  # blue
OPPONENT_COLOUR = (214, 58, 44)  # red


@functools.lru_cache(maxsize=None)
def _font(size: int) -> ImageFont.FreeTypeFont:
    return ImageFont.load_default(size=size)  # shipped inside Pillow: nothing to download


# ----------------------------------------------------------------------------------------------
# The environment
# ----------------------------------------------------------------------------------------------


class TicTacToeEnv(gym.Env):
    """Tic-tac-toe (noughts and crosses) against a built-in opponent.

    ## Description
    Two players take turns to put their mark, X or O, in an empty cell of a 3 x 3 grid. The first
    to get three of their marks in a row (across, down or diagonally) wins; a full grid with no
    row is a draw. X always moves first. Your agent plays one side; the environment plays the
    other side for you (the *opponent*), right after your agent's move, inside ``step``.

    The opponent can be a random player (the default), a perfect player that never loses, any
    function ``policy(board) -> cell``, or another agent (an object with ``get_action(state)``),
    so an agent can practise against itself. The opponent sees the board from its own side
    (its marks as 1, yours as 2), exactly as your agent sees it, so one trained agent can
    play either side.

    ## Action Space
    ``Discrete(9)``: the cell to put your mark in, numbered from the top left::

        0 | 1 | 2
        3 | 4 | 5
        6 | 7 | 8

    Every number from 0 to 8 is accepted, but a cell that is already taken is an illegal move
    (see Rewards). ``info["action_mask"]`` has a 1 for every empty cell.

    ## Observation Space
    ``MultiDiscrete([3] * 9)``: the 9 cells in the order above, seen from your agent's side:
    0 empty, 1 your agent's mark, 2 the opponent's mark. It is always your agent's turn when it
    sees a board. (Whether your agent is X or O is in ``info["agent_mark"]``.)

    ## Rewards
    +20 for a win, -20 for a loss, +10 for a draw, 0 for a move that does not end the game,
    and -20 for an illegal move (putting a mark on a taken cell), which ends the game.
    Each of these can be changed with the arguments below.

    ## Episode End
    The episode terminates when someone gets three in a row, when the grid is full (a draw), or
    when your agent makes an illegal move. It is never truncated: a game lasts at most 5 steps.

    On the final step ``info["outcome"]`` says how the game ended: ``"win"``, ``"loss"``,
    ``"draw"`` or ``"illegal"`` (it is None before that). ``info["illegal_move"]`` is True only
    after an illegal move.

    ## Arguments
    - ``opponent``: ``"random"`` (a random empty cell), ``"perfect"`` (never loses; it picks at
      random between equally good moves), a function ``policy(board) -> cell`` or an agent with
      ``get_action(state)``. If a function or agent picks a taken cell, a random empty cell is
      played instead and ``info["opponent_illegal_move"]`` is True.
    - ``first_player``: ``"agent"`` (default), ``"opponent"``, or ``"random"`` (decided again at
      every reset). Whoever moves first plays X.
    - ``win_reward``, ``loss_reward``, ``draw_reward``, ``illegal_reward``: the rewards above.
    - ``render_mode``: ``"ansi"`` (the board as text) or ``"rgb_array"`` (a picture: your agent
      in blue, the opponent in red).

    Random choices (the random opponent, a random first player, the perfect opponent choosing
    between equal moves) use ``self.np_random``, so ``reset(seed=...)`` replays the same games.

    ## Example
    >>> import helpers
    >>> env = helpers.make("TicTacToe-v0", render_mode="ansi")
    >>> state, info = env.reset(seed=3)
    >>> state, reward, terminated, truncated, info = env.step(4)  # the centre
    >>> print(env.render())
     0 | 1 | 2
    ---+---+---
     3 | X | 5
    ---+---+---
     6 | O | 8
    <BLANKLINE>
    Agent X, opponent O. Agent's turn.
    >>> state
    array([0, 0, 0, 0, 1, 0, 0, 2, 0])
    >>> info["action_mask"]
    array([1, 1, 1, 1, 0, 1, 1, 0, 1], dtype=int8)
    """

    metadata = {"render_modes": ["ansi", "rgb_array"], "render_fps": 2}

    def __init__(
        self,
        render_mode: str | None = None,
        opponent: Any = "random",
        first_player: str = "agent",
        win_reward: float = 20.0,
        loss_reward: float = -20.0,
        draw_reward: float = 10.0,
        illegal_reward: float = -20.0,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"TicTacToe-v0 cannot draw itself with render_mode={render_mode!r}. "
                'Use render_mode="ansi" (text) or render_mode="rgb_array" (a picture), or leave it out.'
            )
        self.render_mode = render_mode
        self.opponent = opponent
        self._opponent_move = _opponent_chooser(opponent)
        self.first_player = _check_first_player(first_player)
        self.rewards = {
            "win": _check_reward("win_reward", win_reward),
            "loss": _check_reward("loss_reward", loss_reward),
            "draw": _check_reward("draw_reward", draw_reward),
            "illegal": _check_reward("illegal_reward", illegal_reward),
        }
        self.action_space = spaces.Discrete(9)
        self.observation_space = spaces.MultiDiscrete([3] * 9)
        self._board = np.zeros(9, dtype=np.int64)  # 1 the agent, 2 the opponent
        self._agent_first = True
        self._outcome: str | None = None
        self._illegal_cell: int | None = None
        self._started = False

    # -- the game ------------------------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._board = np.zeros(9, dtype=np.int64)
        self._outcome, self._illegal_cell, self._started = None, None, True
        if self.first_player == "random":
            self._agent_first = bool(self.np_random.integers(2) == 0)
        else:
            self._agent_first = self.first_player == "agent"
        opponent_cell, opponent_illegal = None, False
        if not self._agent_first:
            opponent_cell, opponent_illegal = self._play_opponent()
        return self._board.copy(), self._info(opponent_cell, opponent_illegal)

    def step(self, action):
        if not self._started:
            raise RuntimeError("Call env.reset() to start a game before calling env.step().")
        if self._outcome is not None:
            raise RuntimeError("This game is over. Call env.reset() to start a new one.")
        problem = action_problem(action, self.action_space)
        if problem is not None:
            raise InvalidActionError(f"TicTacToe-v0: {problem}")
        cell = int(action)
        opponent_cell, opponent_illegal = None, False
        if self._board[cell] != EMPTY:
            self._illegal_cell = cell
            self._outcome = "illegal"
        else:
            self._board[cell] = MINE
            self._outcome = self._result_after(MINE)
            if self._outcome is None:
                opponent_cell, opponent_illegal = self._play_opponent()
                self._outcome = self._result_after(THEIRS)
        reward = self.rewards[self._outcome] if self._outcome is not None else 0.0
        terminated = self._outcome is not None
        return self._board.copy(), reward, terminated, False, self._info(opponent_cell, opponent_illegal)

    def _play_opponent(self) -> tuple[int, bool]:
        legal = np.flatnonzero(self._board == EMPTY)
        their_view = SWAP_MARKS[self._board]  # the opponent's own marks as 1, like the agent's
        cell = self._opponent_move(their_view, self.np_random)
        illegal = self._board[cell] != EMPTY
        if illegal:
            cell = int(legal[self.np_random.integers(len(legal))])
        self._board[cell] = THEIRS
        return cell, bool(illegal)

    def _result_after(self, mark: int) -> str | None:
        if (self._board[LINES] == mark).all(axis=1).any():
            return "win" if mark == MINE else "loss"
        if not (self._board == EMPTY).any():
            return "draw"
        return None

    def _info(self, opponent_cell: int | None, opponent_illegal: bool) -> dict:
        return {
            "action_mask": (self._board == EMPTY).astype(np.int8),
            "agent_mark": "X" if self._agent_first else "O",
            "opponent_action": opponent_cell,
            "opponent_illegal_move": opponent_illegal,
            "illegal_move": self._outcome == "illegal",
            "outcome": self._outcome,
        }

    # -- drawing -------------------------------------------------------------------------------

    def render(self):
        if self.render_mode == "ansi":
            return self._render_text()
        if self.render_mode == "rgb_array":
            return self._render_image()
        return None

    def _marks(self) -> tuple[str, str]:
        return ("X", "O") if self._agent_first else ("O", "X")

    def _status(self) -> str:
        if self._outcome == "illegal":
            return f"Illegal move: cell {self._illegal_cell} was taken."
        words = {None: "Agent's turn.", "win": "Agent wins!", "loss": "Opponent wins.", "draw": "Draw."}
        return words[self._outcome]

    def _render_text(self) -> str:
        mine, theirs = self._marks()
        shown = [str(i) if c == EMPTY else mine if c == MINE else theirs for i, c in enumerate(self._board)]
        rows = [" " + " | ".join(shown[r * 3:r * 3 + 3]) for r in range(3)]
        legend = f"Agent {mine}, opponent {theirs}. {self._status()}"
        return "\n---+---+---\n".join(rows) + "\n\n" + legend

    def _render_image(self) -> np.ndarray:
        image = Image.new("RGB", (SIZE, SIZE + STRIP), BACKGROUND)
        draw = ImageDraw.Draw(image)
        cell, pad = SIZE // 3, SIZE // 24
        for k in (1, 2):
            draw.line([(k * cell, pad), (k * cell, SIZE - pad)], fill=INK, width=8)
            draw.line([(pad, k * cell), (SIZE - pad, k * cell)], fill=INK, width=8)
        mine, theirs = self._marks()
        letter = {MINE: mine, THEIRS: theirs}
        inset = cell // 4
        for i, value in enumerate(self._board):
            x0, y0 = (i % 3) * cell, (i // 3) * cell
            box = (x0 + inset, y0 + inset, x0 + cell - inset, y0 + cell - inset)
            if value == EMPTY:
                draw.text((x0 + 12, y0 + 8), str(i), fill=FAINT, font=_font(20))
                continue
            colour = AGENT_COLOUR if value == MINE else OPPONENT_COLOUR
            if letter[value] == "X":
                draw.line([box[:2], box[2:]], fill=colour, width=14)
                draw.line([(box[0], box[3]), (box[2], box[1])], fill=colour, width=14)
            else:
                draw.ellipse(box, outline=colour, width=13)
        if self._outcome in ("win", "loss"):
            line = _line_of(tuple(self._board), MINE if self._outcome == "win" else THEIRS)
            centre = [((c % 3) * cell + cell // 2, (c // 3) * cell + cell // 2) for c in (line[0], line[2])]
            draw.line(centre, fill=INK, width=10)
        if self._illegal_cell is not None:
            x0, y0 = (self._illegal_cell % 3) * cell, (self._illegal_cell // 3) * cell
            draw.rectangle((x0 + 10, y0 + 10, x0 + cell - 10, y0 + cell - 10), outline=AGENT_COLOUR, width=8)
        # The legend says whose colour is whose; it also puts both colours in every frame.
        font = _font(24)
        draw.text((SIZE // 4, SIZE + 20), f"Agent {mine}", fill=AGENT_COLOUR, font=font, anchor="mm")
        draw.text((3 * SIZE // 4, SIZE + 20), f"Opponent {theirs}",
                  fill=OPPONENT_COLOUR, font=font, anchor="mm")
        draw.text((SIZE // 2, SIZE + 52), self._status(), fill=INK, font=font, anchor="mm")
        return np.asarray(image, dtype=np.uint8).copy()


# ----------------------------------------------------------------------------------------------
# Checking the arguments
# ----------------------------------------------------------------------------------------------


def _opponent_chooser(opponent) -> Callable[[np.ndarray, np.random.Generator], int]:
    """Turn the ``opponent`` argument into a function (their_board, rng) -> cell."""
    if isinstance(opponent, str):
        if opponent == "random":
            return _random_move
        if opponent == "perfect":
            return _perfect_move
        close = difflib.get_close_matches(opponent.lower(), OPPONENT_NAMES, n=1)
        hint = f' Did you mean "{close[0]}"?' if close else ""
        raise ValueError(
            f'There is no opponent called "{opponent}".{hint} Write opponent="random" '
            'or opponent="perfect", or give a function or an agent to play against.'
        )
    if hasattr(opponent, "get_action"):
        return _checked(opponent.get_action, f"the opponent agent ({type(opponent).__name__}.get_action)")
    if callable(opponent):
        return _checked(opponent, f"the opponent function ({getattr(opponent, '__name__', 'policy')})")
    raise TypeError(
        f"opponent={_short(opponent)} cannot play: give \"random\", \"perfect\", a function that takes "
        "the board and returns a cell from 0 to 8, or an agent with a get_action(state) method."
    )


def _random_move(board: np.ndarray, rng: np.random.Generator) -> int:
    legal = np.flatnonzero(board == EMPTY)
    return int(legal[rng.integers(len(legal))])


def _perfect_move(board: np.ndarray, rng: np.random.Generator) -> int:
    moves = best_moves(board)
    return moves[int(rng.integers(len(moves)))]


def _checked(choose: Callable[[np.ndarray], Any], who: str):
    def move(board: np.ndarray, rng: np.random.Generator) -> int:
        cell = choose(board.copy())
        if isinstance(cell, np.ndarray) and cell.shape == ():
            cell = cell.item()
        whole = isinstance(cell, (int, np.integer)) and not isinstance(cell, (bool, np.bool_))
        if not whole or not 0 <= cell <= 8:
            raise InvalidActionError(
                f"TicTacToe-v0: {who} returned {_short(cell)}, but a move is one whole number "
                "from 0 to 8 (the cell to play). Fix the opponent you gave to the environment."
            )
        return int(cell)

    return move


def _check_first_player(first_player) -> str:
    if first_player not in FIRST_PLAYERS:
        raise ValueError(
            f"first_player={_short(first_player)} is not a choice: write first_player=\"agent\" "
            '(your agent starts), "opponent" (the opponent starts) or "random" (decided each game).'
        )
    return first_player


def _check_reward(name: str, value) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a number, like {name}=20, not {_short(value)}.")
    if not np.isfinite(value):
        raise ValueError(f"{name} must be an ordinary number, not {value}.")
    return float(value)
