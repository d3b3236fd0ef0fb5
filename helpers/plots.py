"""Plots the lessons share.

Each function returns a matplotlib ``Figure`` (made without pyplot, so nothing piles up in memory
during long training runs). Put the call on the last line of a cell and Jupyter shows it.

>>> fig = plot_learning_curve([0, 1, 2, 3, 4, 5], window=3)
>>> fig.axes[0].get_xlabel()
'Game'
"""

from __future__ import annotations

import io
from typing import Sequence

import numpy as np
from matplotlib.figure import Figure as _MatplotlibFigure


class Figure(_MatplotlibFigure):
    """A matplotlib Figure that Jupyter can always show, even before pyplot has been used.

    (Jupyter's own picture of a Figure is only set up once pyplot draws its first plot; this one
    knows how to draw itself as a PNG.)
    """

    def _repr_png_(self) -> bytes:
        buffer = io.BytesIO()
        self.savefig(buffer, format="png", bbox_inches="tight")
        return buffer.getvalue()


def moving_average(values: Sequence[float], window: int) -> np.ndarray:
    """The average of each value and the ``window - 1`` values before it.

    The first values average over what there is so far, so the result is as long as the input.

    >>> moving_average([2, 4, 6, 8], window=2).tolist()
    [2.0, 3.0, 5.0, 7.0]
    """
    if window < 1:
        raise ValueError(f"window must be at least 1, not {window}.")
    values = np.asarray(values, dtype=float)
    sums = np.cumsum(np.insert(values, 0, 0.0))
    ends = np.arange(1, len(values) + 1)
    starts = np.maximum(0, ends - window)
    return (sums[ends] - sums[starts]) / (ends - starts)


def plot_learning_curve(
    scores: Sequence[float],
    *,
    window: int | None = None,
    title: str = "Learning curve",
    goal: float | None = None,
    ax=None,
) -> Figure:
    """Plot the score of every game, and its moving average, against the game number.

    Args:
        window: games in the moving average (default: about a tenth of the games, at least 1).
        goal: draw a dashed line at this score (for example CartPole's 475).
        ax: draw into this matplotlib Axes instead of a new figure.
    """
    scores = np.asarray(scores, dtype=float)
    if window is None:
        window = max(1, len(scores) // 10)
    if ax is None:
        fig = Figure(figsize=(7, 3.5), layout="constrained")
        ax = fig.add_subplot()
    else:
        fig = ax.figure
    games = np.arange(1, len(scores) + 1)
    ax.plot(games, scores, color="tab:blue", alpha=0.3, linewidth=1, label="score")
    if len(scores):
        ax.plot(games, moving_average(scores, window), color="tab:blue", linewidth=2,
                label=f"average of last {window}")
    if goal is not None:
        ax.axhline(goal, color="tab:green", linestyle="--", linewidth=1, label=f"goal ({goal:g})")
    ax.set_xlabel("Game")
    ax.set_ylabel("Score")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    return fig


# FrozenLake's actions, in order: 0 left, 1 down, 2 right, 3 up.
ARROWS = ("←", "↓", "→", "↑")
_CELL_NAMES = {"S": "start", "H": "hole", "G": "goal"}


def _grid_desc(q: np.ndarray, env, desc) -> list[str]:
    """The map as a list of row strings ("SFFF", ...), from ``desc``, the env, or a plain square."""
    if desc is None and env is not None:
        desc = getattr(env.unwrapped, "desc", None)
        if desc is None:
            raise ValueError(
                f"{type(env.unwrapped).__name__} is not a grid world with a map (env.unwrapped.desc). "
                "plot_q_table draws grid games such as FrozenLake."
            )
    if desc is None:
        side = int(round(np.sqrt(len(q))))
        if side * side != len(q):
            raise ValueError(
                f"The q-table has {len(q)} rows, which is not a square grid. Pass the game too, "
                "for example plot_q_table(agent.q, env)."
            )
        return ["F" * side] * side
    rows = []
    for row in desc:
        if isinstance(row, bytes):
            row = row.decode()
        rows.append(row if isinstance(row, str) else "".join(
            c.decode() if isinstance(c, bytes) else str(c) for c in row))
    if len({len(r) for r in rows}) != 1:
        raise ValueError(f"Every row of the map must be equally long, but got {rows}.")
    return rows


def plot_q_table(q, env=None, *, desc=None, title: str = "What the agent learned",
                 show_values: bool = True, ax=None) -> Figure:
    """Draw a grid world's q-table as a map: each square coloured by its best q-value,
    with an arrow for the move the agent would choose there.

    Start, holes and goal come from the game's map (``env.unwrapped.desc`` in FrozenLake). A dot
    means every move in that square still has the same value: the agent has no favourite yet.
    When two or more moves tie for best, all their arrows are shown.

    Args:
        q: the q-table, one row per square and one column per action (FrozenLake's order:
            left, down, right, up); or an agent with a ``q`` attribute.
        env: the game, to read its map from. Or pass ``desc`` (rows such as ``["SFFF", ...]``).
        show_values: write the best value in each square.
        ax: draw into this matplotlib Axes instead of a new figure.

    >>> import helpers
    >>> env = helpers.make("FrozenLake-v1", is_slippery=False)
    >>> q = np.zeros((16, 4))
    >>> q[14, 2] = 1.0                       # from the square left of the goal, go right
    >>> fig = plot_q_table(q, env)
    >>> [t.get_text() for t in fig.axes[0].texts if t.get_text() in ARROWS]
    ['→']
    """
    if not isinstance(q, np.ndarray) and hasattr(q, "q"):
        q = q.q
    q = np.asarray(q, dtype=float)
    if q.ndim != 2 or q.shape[1] != len(ARROWS):
        raise ValueError(
            f"A q-table here has one row per square and {len(ARROWS)} columns (left, down, right, up), "
            f"but this one has shape {q.shape}. Make it with np.zeros((number_of_squares, 4))."
        )
    rows = _grid_desc(q, env, desc)
    nrow, ncol = len(rows), len(rows[0])
    if nrow * ncol != len(q):
        raise ValueError(
            f"The map has {nrow} x {ncol} = {nrow * ncol} squares, but the q-table has {len(q)} rows. "
            "Use a q-table made for this map: one row per square."
        )
    best = q.max(axis=1).reshape(nrow, ncol)
    if ax is None:
        fig = Figure(figsize=(1.3 * ncol + 1.5, 1.3 * nrow), layout="constrained")
        ax = fig.add_subplot()
    else:
        fig = ax.figure
    low = min(0.0, best.min())
    high = best.max() if best.max() > low else low + 1.0  # an all-zero table still gets a scale
    image = ax.imshow(best, cmap="Blues", vmin=low, vmax=high)
    fig.colorbar(image, ax=ax, label="best q-value in the square", shrink=0.8)
    cmap = image.get_cmap()
    for r in range(nrow):
        for c in range(ncol):
            kind = rows[r][c]
            if kind in "HG":  # the game ends here: nothing to choose, no value to learn
                _draw_end_square(ax, r, c, kind)
                continue
            red, green, blue, _ = cmap((best[r, c] - low) / (high - low))
            ink = "white" if 0.299 * red + 0.587 * green + 0.114 * blue < 0.5 else "black"
            _draw_choice_square(ax, r, c, kind, q[r * ncol + c], ink, show_values)
    for x in np.arange(0.5, ncol - 1, 1):
        ax.axvline(x, color="#b0b0b0", linewidth=1.5, zorder=2)
    for y in np.arange(0.5, nrow - 1, 1):
        ax.axhline(y, color="#b0b0b0", linewidth=1.5, zorder=2)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title)
    return fig


def _draw_end_square(ax, r: int, c: int, kind: str) -> None:
    """A hole or the goal: a dark or gold square with its name."""
    colour = "#404040" if kind == "H" else "#f2c14e"
    ax.add_patch(_square(r, c, colour))
    ax.text(c, r, _CELL_NAMES[kind], ha="center", va="center", fontsize=10,
            color="white" if kind == "H" else "black", fontweight="bold")


def _draw_choice_square(ax, r: int, c: int, kind: str, values, ink: str, show_values: bool) -> None:
    """A square where the agent chooses: the arrow of its best move (a dot if it has none yet)."""
    if np.all(values == values[0]):
        arrow = "·"
    else:
        arrow = "".join(ARROWS[a] for a in np.flatnonzero(values == values.max()))
    ax.text(c, r - (0.08 if show_values else 0), arrow, ha="center", va="center",
            fontsize=20 if len(arrow) == 1 else 13, color=ink)
    if show_values:
        ax.text(c, r + 0.3, f"{values.max():.2f}", ha="center", va="center", fontsize=8, color=ink)
    if kind == "S":
        ax.text(c - 0.44, r - 0.44, "start", ha="left", va="top", fontsize=8, color=ink,
                fontweight="bold")


def _square(row: int, col: int, colour: str):
    from matplotlib.patches import Rectangle

    return Rectangle((col - 0.5, row - 0.5), 1, 1, facecolor=colour, edgecolor="none", zorder=1)
