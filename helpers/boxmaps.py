"""Pictures of what an agent learned on a game whose state is two numbers sorted into boxes.

Mountain Car's state is the car's position and velocity. Sorted into a grid of boxes (``boxes``
for each number), one row of the q-table belongs to each box, numbered ``position_box * boxes +
velocity_box`` (the order of Gymnasium's ``DiscretizeObservation``). :func:`plot_box_values`
draws that table as two maps over (position, velocity): the value of the best action in each box,
and which action that is, with the path of a game on top.

>>> q = np.zeros((4 * 4, 3))
>>> q[5] = [-3.0, -1.0, -2.0]  # position box 1, velocity box 1: "no push" looks best
>>> fig = plot_box_values(q, low=[0.0, -1.0], high=[1.0, 1.0])
>>> [ax.get_xlabel() for ax in fig.axes[:2]]
['position', 'position']
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from helpers.plots import Figure

CAR_ACTIONS = ("push left", "no push", "push right")
ACTION_COLOURS = {"push left": "#d95f02", "no push": "#bdbdbd", "push right": "#1b9e77"}
OTHER_COLOURS = ("#d95f02", "#bdbdbd", "#1b9e77", "#7570b3", "#e7298a")


def _grid(q, low, high):
    q = np.asarray(q.q if hasattr(q, "q") and not isinstance(q, np.ndarray) else q, dtype=float)
    if q.ndim != 2:
        raise ValueError(f"A q-table has one row per box and one column per action, but this one has shape {q.shape}.")
    boxes = int(round(np.sqrt(len(q))))
    if boxes * boxes != len(q):
        raise ValueError(f"The q-table has {len(q)} rows, which is not boxes x boxes for any number of boxes: "
                         "make it with np.zeros((boxes * boxes, actions)).")
    low, high = np.asarray(low, dtype=float), np.asarray(high, dtype=float)
    if low.shape != (2,) or high.shape != (2,) or np.any(high <= low):
        raise ValueError("low and high are the two numbers' smallest and largest values, e.g. "
                         "env.observation_space.low and env.observation_space.high.")
    return q, boxes, low, high


def plot_box_values(q, low, high, *, path: Sequence[Sequence[float]] | None = None,
                    actions: Sequence[str] = CAR_ACTIONS, names: Sequence[str] = ("position", "velocity"),
                    title: str = "What the agent learned") -> Figure:
    """Two maps of a q-table over boxes of two numbers: the best value, and the best action.

    Args:
        q: the q-table (``boxes * boxes`` rows, one column per action), or an agent with ``q``.
        low, high: the smallest and largest value of each number (the grid's edges).
        path: the states of one game, ``[(position, velocity), ...]``, drawn as a line on both maps.
        actions: the actions' names, in the order of the table's columns.
        names: the two numbers' names, for the axes.

    Boxes never visited (every action still 0) are left white on both maps.
    """
    q, boxes, low, high = _grid(q, low, high)
    if q.shape[1] != len(actions):
        actions = [f"action {a}" for a in range(q.shape[1])]
    rows = q.reshape(boxes, boxes, -1)              # [position box, velocity box, action]
    unvisited = np.all(rows == 0, axis=2)
    best = np.ma.masked_array(rows.max(axis=2), unvisited).T   # y: velocity, x: position
    choice = np.ma.masked_array(rows.argmax(axis=2), unvisited).T
    extent = (low[0], high[0], low[1], high[1])
    fig = Figure(figsize=(11, 4), layout="constrained")
    value_ax, action_ax = fig.subplots(1, 2)
    image = value_ax.imshow(best, origin="lower", extent=extent, aspect="auto", cmap="viridis")
    fig.colorbar(image, ax=value_ax, label="value of the best action")
    value_ax.set_title("Value of each box")
    from matplotlib.colors import ListedColormap

    # Mountain Car's pushes keep their colours whichever of them the table has (grey is "no push").
    colours = ListedColormap([ACTION_COLOURS.get(name, OTHER_COLOURS[i]) for i, name in enumerate(actions)]
                             ) if len(actions) <= len(OTHER_COLOURS) else "tab10"
    picture = action_ax.imshow(choice, origin="lower", extent=extent, aspect="auto", cmap=colours,
                               vmin=-0.5, vmax=len(actions) - 0.5, interpolation="nearest")
    bar = fig.colorbar(picture, ax=action_ax, ticks=range(len(actions)))
    bar.ax.set_yticklabels(list(actions))
    action_ax.set_title("Best action in each box")
    for ax in (value_ax, action_ax):
        ax.set_xlabel(names[0])
        ax.set_ylabel(names[1])
        if path is not None and len(path):
            states = np.asarray(path, dtype=float)
            ax.plot(states[:, 0], states[:, 1], color="white" if ax is value_ax else "black", linewidth=1.5)
            ax.plot(*states[0, :2], "o", color="red", markersize=6, label="start")
            ax.legend(loc="upper left", fontsize="small")
    fig.suptitle(title)
    return fig


def greedy_path(env, agent, *, seed: int | None = None) -> list[tuple[float, float]]:
    """The states of one game played by ``agent`` with epsilon 0 (its best-known action every move).

    >>> import helpers
    >>> path = greedy_path(helpers.make("MountainCar-v0"), lambda state: 1, seed=0)  # never pushes
    >>> len(path)   # the start and 200 moves: the car rocks in the valley until time runs out
    201
    """
    from helpers.episodes import greedy, run_episode

    states: list[tuple[float, float]] = []

    def remember(game):
        states.append(tuple(float(x) for x in game.unwrapped.state[:2]))

    if hasattr(agent, "epsilon"):
        with greedy(agent):
            run_episode(env, agent, seed=seed, on_step=remember)
    else:
        run_episode(env, agent, seed=seed, on_step=remember)
    return states
