"""Tools for the neural-network lesson: record a teacher's games, draw a network, watch it train.

The network itself (its forward pass, its learning) is the student's; these tools only record,
draw and time it. A network's weights are a dict of numpy arrays, for example
``{"hidden": an 8 x 4 array, "output": 8 numbers}``.

>>> import helpers
>>> env = helpers.make("CartPole-v1")
>>> states, actions = record_games(env, lambda state: 0, seeds=[0, 1])  # a "teacher" that always pushes left
>>> states.shape[1], set(actions.tolist())
(4, {0})
>>> fig = plot_weights({"hidden": np.ones((8, 4)), "output": -np.ones(8)})
>>> [ax.get_title() for ax in fig.axes[:2]]
['hidden layer: 8 neurons x 4 inputs', 'output neuron: 8 weights']
"""

from __future__ import annotations

import html
import io
import sys
import time
from typing import Callable, Iterable

import ipywidgets as widgets
import numpy as np
from tqdm import tqdm

from helpers.episodes import run_episode
from helpers.panel import train_controls
from helpers.plots import Figure, moving_average

CARTPOLE_INPUTS = ("cart position", "cart velocity", "pole angle", "angular velocity")


def record_games(env, teacher, seeds: Iterable[int]) -> tuple[np.ndarray, np.ndarray]:
    """Play one game per seed with ``teacher`` and keep every (state, action) it chose.

    Returns ``(states, actions)``: an array with one state per row, and the action chosen in each.
    ``teacher`` is a function ``state -> action`` or an agent with ``get_action``.
    """
    choose = teacher.get_action if hasattr(teacher, "get_action") else teacher
    if not callable(choose):
        raise TypeError(f"teacher must be a function that takes a state and returns an action, not {teacher!r}.")
    states, actions = [], []

    def watch(state):
        action = choose(state)
        states.append(np.array(state, dtype=float))
        actions.append(int(action))
        return action

    seeds = list(seeds)
    if not seeds:
        raise ValueError("record_games needs at least one seed, for example seeds=range(20).")
    for seed in seeds:
        run_episode(env, watch, seed=int(seed))
    return np.array(states), np.array(actions)


def _as_arrays(weights) -> dict[str, np.ndarray]:
    if not isinstance(weights, dict) or not weights:
        raise TypeError("weights must be a dict of numpy arrays, for example "
                        '{"hidden": np.zeros((8, 4)), "output": np.zeros(8)}, '
                        f"not {type(weights).__name__}.")
    return {name: np.atleast_1d(np.asarray(value, dtype=float)) for name, value in weights.items()}


def plot_weights(weights, *, title: str = "The network's weights", inputs: Iterable[str] = CARTPOLE_INPUTS) -> Figure:
    """Draw every weight as a coloured square: red pushes the sum up, blue pulls it down.

    The hidden layer is a grid, one row per neuron and one column per input (named by
    ``inputs``); the output neuron's weights are a column beside it, one per hidden neuron.
    """
    arrays = _as_arrays(weights)
    names = list(arrays)
    biggest = max(float(np.max(np.abs(a))) for a in arrays.values()) or 1.0
    inputs = list(inputs)
    fig = Figure(figsize=(3.2 + 1.3 * len(names), 3.6), layout="constrained")
    axes = fig.subplots(1, len(names), width_ratios=[a.shape[-1] if a.ndim == 2 else 1.4 for a in arrays.values()])
    axes = np.atleast_1d(axes)
    picture = None
    for ax, name in zip(axes, names):
        grid = arrays[name] if arrays[name].ndim == 2 else arrays[name].reshape(-1, 1)
        picture = ax.imshow(grid, cmap="coolwarm", vmin=-biggest, vmax=biggest, aspect="auto")
        rows, cols = grid.shape
        ax.set_yticks(range(rows), [f"neuron {i + 1}" for i in range(rows)] if name == names[0] else [""] * rows,
                      fontsize="small")
        if arrays[name].ndim == 2:
            labels = inputs if len(inputs) == cols else [f"input {i}" for i in range(cols)]
            ax.set_xticks(range(cols), labels, rotation=35, ha="right", fontsize="small")
            ax.set_title(f"{name} layer: {rows} neurons x {cols} inputs", fontsize="small")
        else:
            ax.set_xticks([])
            ax.set_title(f"{name} neuron: {rows} weights", fontsize="small")
        for row in range(rows):
            for col in range(cols):
                ax.text(col, row, f"{grid[row, col]:.1f}", ha="center", va="center", fontsize=7)
    fig.colorbar(picture, ax=list(axes), shrink=0.8, label="weight")
    fig.suptitle(title)
    return fig


def plot_curve(values, *, title: str, ylabel: str, xlabel: str, total: int | None = None,
               goal: float | None = None, best: Iterable[float] | None = None) -> Figure:
    """A learning curve: one value per round (or epoch), with its moving average or the best so far."""
    values = np.asarray(list(values), dtype=float)
    fig = Figure(figsize=(6.5, 3.2), layout="constrained")
    ax = fig.add_subplot()
    x = np.arange(1, len(values) + 1)
    ax.plot(x, values, color="tab:blue", alpha=0.45 if best is not None else 1.0, linewidth=1.2,
            label=ylabel if best is None else "each try")
    if best is not None:
        ax.plot(x, list(best), color="tab:blue", linewidth=2.2, label="best so far")
    elif len(values) > 20:
        ax.plot(x, moving_average(values, max(2, len(values) // 10)), color="tab:purple", linewidth=2,
                label="average of the last few")
    if goal is not None:
        ax.axhline(goal, color="tab:green", linestyle="--", linewidth=1, label=f"goal ({goal:g})")
    ax.set_xlim(0, max(total or 0, len(values)) + 1)
    if not len(values):
        ax.set_ylim(0, goal * 1.05 if goal else 1)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    if len(values) or goal is not None:
        ax.legend(loc="best", fontsize="small")
    return fig


def _plural(word: str) -> str:
    """try -> tries, round -> rounds, epoch -> epochs."""
    return word[:-1] + "ies" if word.endswith("y") and word[-2:-1] not in tuple("aeiou") else word + "s"


def _png(fig) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=72)
    return buffer.getvalue()


class LiveCurve:
    """A learning curve that redraws itself while training runs, under a progress bar.

    Call it once per round with the round's value; ``best=True`` also draws the best value so
    far (hill climbing). The bar writes to stdout, so it is safe in graded cells. Used in a
    ``with`` block, it closes itself at the end, even when training stops with an error.

    >>> curve = LiveCurve(total=3, title="demo", ylabel="score", xlabel="round", show=False)
    >>> for value in (1, 3, 2):
    ...     curve(value)
    >>> curve.close()
    >>> curve.values
    [1.0, 3.0, 2.0]
    """

    def __init__(self, total: int, *, title: str, ylabel: str, xlabel: str = "round", goal: float | None = None,
                 best: bool = False, every_seconds: float = 0.5, show: bool = True):
        self.total, self.title, self.ylabel, self.xlabel, self.goal = total, title, ylabel, xlabel, goal
        self.best = best
        self.values: list[float] = []
        self.every_seconds = every_seconds
        self._next_draw = 0.0
        self._handle = None
        self.bar = tqdm(total=total, desc=title[:30], unit=xlabel, file=sys.stdout, disable=not show,
                        mininterval=0.5, leave=True)
        if show:
            from IPython.display import Image, display

            self._handle = display(Image(_png(self.figure())), display_id=True)

    def figure(self) -> Figure:
        best = np.maximum.accumulate(self.values) if self.best and self.values else ([] if self.best else None)
        return plot_curve(self.values, title=self.title, ylabel=self.ylabel, xlabel=self.xlabel, total=self.total,
                          goal=self.goal, best=best)

    def __call__(self, value) -> None:
        self.values.append(float(value))
        self.bar.update(1)
        if self._handle is not None and time.perf_counter() > self._next_draw:
            self._show()

    def _show(self) -> None:
        from IPython.display import Image

        started = time.perf_counter()
        self._handle.update(Image(_png(self.figure())))
        # Drawing is slow on a busy computer: never spend more than a quarter of the time drawing.
        took = time.perf_counter() - started
        self._next_draw = time.perf_counter() + max(self.every_seconds, 3 * took)

    def close(self) -> None:
        """Draw the finished curve and close the progress bar."""
        self.bar.close()
        if self._handle is not None:
            self._show()

    def __enter__(self) -> "LiveCurve":
        return self

    def __exit__(self, *exc) -> bool:
        self.close()
        return False


# name: (what the slider says, min, max, step, start value, help)
SliderSpec = tuple


class Trainer:
    """Sliders and a Train button wired to a real training run; the curve is redrawn as it trains.

    ``run(report, **values)`` trains with the slider values, calls ``report(value)`` once per
    round (the curve's next point), and returns the trained weights, which are then drawn.
    Display it by putting it on the last line of a cell.

    >>> def run(report, steps):  # a stand-in for real training: it "learns" 1, 2, 3, ...
    ...     for step in range(steps):
    ...         report(step + 1)
    ...     return {"hidden": np.zeros((8, 4)), "output": np.ones(8)}
    >>> trainer = Trainer(run, {"steps": ("steps", 1, 20, 1, 5, "how long to train")}, ylabel="score")
    >>> trainer.button.click()
    >>> trainer.values, trainer.status.value.startswith("Trained")
    ([1.0, 2.0, 3.0, 4.0, 5.0], True)
    >>> bytes(trainer.image.value[:4]), bytes(trainer.weights_image.value[:4])
    (b'\\x89PNG', b'\\x89PNG')
    """

    def __init__(self, run: Callable, sliders: dict[str, SliderSpec], *, ylabel: str, xlabel: str = "round",
                 title: str = "Learning curve", goal: float | None = None, best: bool = False,
                 total: str | int | None = None, exercise: str = "the exercises above"):
        if not callable(run):
            raise TypeError(f"run must be a function that trains and returns the weights, not {run!r}.")
        self.run, self.ylabel, self.xlabel, self.title, self.goal, self.best = run, ylabel, xlabel, title, goal, best
        self.total, self.exercise = total, exercise
        self.values: list[float] = []
        self.weights = None
        self.error: BaseException | None = None
        self.sliders: dict[str, widgets.Widget] = {}
        rows = []
        for name, (label, low, high, step, value, help_text) in sliders.items():
            whole = all(isinstance(v, int) for v in (low, high, step, value))
            kind = widgets.IntSlider if whole else widgets.FloatSlider
            options = {} if kind is widgets.IntSlider else {"readout_format": ".3f" if step < 0.01 else ".2f"}
            slider = kind(value=value, min=low, max=high, step=step, description=label, continuous_update=False,
                          style={"description_width": "120px"}, layout=widgets.Layout(width="420px"), **options)
            self.sliders[name] = slider
            rows.append(widgets.HBox([slider, widgets.HTML(f"<i>{html.escape(help_text)}</i>")]))
        self.button, self.status, (self.image, self.weights_image) = train_controls(
            self.train, "Train a new network with these settings", ("520px", "380px"))
        self.widget = widgets.VBox([*rows, self.button, self.status, widgets.HBox([self.image, self.weights_image])])
        self._draw("The learning curve appears here when you press Train")  # never an empty (broken) picture
        self.weights_image.value = _png(plot_weights({"hidden": np.zeros((8, 4)), "output": np.zeros(8)},
                                                     title="The trained weights appear here"))

    def _planned(self) -> int | None:
        if isinstance(self.total, str):
            return int(self.sliders[self.total].value)
        return self.total

    def _draw(self, title: str | None = None) -> None:
        best = (np.maximum.accumulate(self.values) if self.values else []) if self.best else None
        fig = plot_curve(self.values, title=title or f"{self.title} ({len(self.values)} {_plural(self.xlabel)})",
                         ylabel=self.ylabel, xlabel=self.xlabel, total=self._planned(), goal=self.goal, best=best)
        self.image.value = _png(fig)

    def train(self):
        """Train once with the slider values (what the Train button does); returns the weights or None."""
        values = {name: slider.value for name, slider in self.sliders.items()}
        self.values, self.weights, self.error = [], None, None
        self.button.disabled = True
        started = time.perf_counter()
        next_draw = [started + 0.5]

        def report(value) -> None:
            self.values.append(float(value))
            if time.perf_counter() > next_draw[0]:
                drawing = time.perf_counter()
                self._draw()
                self.status.value = f"Training... {self.xlabel} {len(self.values)}, {self.ylabel} {float(value):.3g}"
                # Drawing is slow on a busy computer: at most a quarter of the time goes to it.
                next_draw[0] = time.perf_counter() + max(0.5, 3 * (time.perf_counter() - drawing))

        try:
            self.status.value = "Training..."
            self.weights = self.run(report, **values)
            self._draw()
            if self.weights is not None:
                self.weights_image.value = _png(plot_weights(self.weights, title="The trained weights"))
            final = f" Last {html.escape(self.ylabel)}: <b>{self.values[-1]:.3g}</b>." if self.values else ""
            if self.best and self.values:
                final = f" Best {html.escape(self.ylabel)}: <b>{max(self.values):.3g}</b>."
            self.status.value = (f"Trained for {len(self.values)} {_plural(self.xlabel)} in "
                                 f"{time.perf_counter() - started:.1f} s.{final}")
        except NotImplementedError as error:
            self.error = error
            self.status.value = (f'<span style="color:#b35900">⚠️ Not finished yet: part of your code still says '
                                 f"<code>raise NotImplementedError()</code>. Finish {html.escape(self.exercise)}, "
                                 "run those cells, then press <b>Train</b> again.</span>")
        except Exception as error:  # a button's errors are otherwise hidden in a log: show them here
            self.error = error
            self.status.value = (f'<span style="color:#b30000">⚠️ Training stopped with an error: <code>'
                                 f"{html.escape(type(error).__name__)}: {html.escape(str(error))}</code>. "
                                 "Fix your code, run its cell, then press <b>Train</b> again.</span>")
        finally:
            self.button.disabled = False
        return self.weights

    def _repr_mimebundle_(self, **kwargs):
        return self.widget._repr_mimebundle_(**kwargs)
