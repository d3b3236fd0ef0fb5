"""Sliders wired to real training, so a student can feel what each hyperparameter does.

:class:`Explorer` shows a slider for each of epsilon, epsilon decay, learning rate, discount and the
number of games, and a Train button. Pressing Train makes a fresh agent from the student's own class
with exactly the slider values, trains it with :func:`helpers.train`, and redraws the learning curve
every few games while it trains (a PNG in an ``ipywidgets.Image``, so it needs no extra plotting
extension). A status line then says how training went; for a grid world such as FrozenLake it also
draws what the agent learned (its q-table, with :func:`helpers.plots.plot_q_table`) and says on
how many squares it has learned a favourite move.

>>> import helpers
>>> class StubbornAgent:  # always walks right and learns nothing, but follows the protocol
...     def __init__(self, epsilon, epsilon_decay, learning_rate, discount):
...         self.epsilon = epsilon
...     def get_action(self, state):
...         return 2
...     def train(self, experience):
...         pass
...     def reduce_greediness(self):
...         pass
>>> explorer = Explorer(lambda: helpers.make("FrozenLake-v1", is_slippery=False), StubbornAgent, games=20)
>>> explorer.sliders["epsilon"].value = 0.3
>>> explorer.button.click()
>>> explorer.agent.epsilon, len(explorer.scores)
(0.3, 20)
>>> bytes(explorer.image.value[:4])
b'\\x89PNG'
>>> explorer.table_image in explorer.widget.children[-1].children  # FrozenLake: its q-table is drawn too
True
"""

from __future__ import annotations

import copy
import html
import inspect
import io
import time
from typing import Callable

import ipywidgets as widgets
import numpy as np

from helpers.episodes import greedy, run_episode, train
from helpers.panel import train_controls
from helpers.plots import plot_learning_curve, plot_q_table

# name: (what the slider says, min, max, step, value when the agent class has no default, help)
SLIDERS = {
    "epsilon": ("epsilon", 0.0, 1.0, 0.01, 1.0, "chance of a random move at the start"),
    "epsilon_decay": ("epsilon decay", 0.8, 1.0, 0.001, 0.99, "epsilon is multiplied by this after every game"),
    "learning_rate": ("learning rate", 0.0, 1.0, 0.01, 0.5, "how far one update moves the table"),
    "discount": ("discount", 0.0, 1.0, 0.01, 0.95, "how much a reward one step later is worth"),
}
GAMES = ("games", 10, 3000, 10, 500, "how many games to train for")


class Explorer:
    """Train the student's agent class with slider settings, and watch it learn.

    Display it by putting it on the last line of a cell.

    Args:
        make_env: a function that makes the game, e.g. ``lambda: helpers.make("FrozenLake-v1")``.
        agent_class: the agent's class. It is called as ``agent_class(epsilon=..., epsilon_decay=...,
            learning_rate=..., discount=..., **agent_kwargs)`` with exactly the slider values.
        epsilon, epsilon_decay, learning_rate, discount, games: where the sliders start. By default
            the agent class's own default values (or the course's usual ones if it has none).
        agent_kwargs: more keyword arguments for every agent, e.g. ``{"epsilon_min": 0.05}``.
        seed: seeds the first game of every training run, so the same settings give the same run.
        goal: a score that counts as success (1 in FrozenLake); the status line gives the share of
            games that reached it, and the plot draws it as a dashed line.
        refresh_every: redraw the learning curve after this many games (default: 10 times a run).
        exercise: named in the message shown while the agent class still raises NotImplementedError.
        more_sliders: more settings of the agent class, each ``name: (what the slider says, min, max,
            step, help)``; whole-number steps make a whole-number slider. It starts at the class's default.
        picture: ``picture(agent)`` gives a Figure of what the trained agent learned, drawn beside the
            curve after each run (for games without a map, where no q-table map is drawn).
        max_games: the most games the games slider offers (default 3000).
        goal_words: what the status line calls the games that reached ``goal``, as in "Games that
            {goal_words}: 80% overall" (default "reached the goal"; "were won" for a game with an opponent).
        report: ``report(agent)`` gives a line of text added to the status line after each run (for
            example how the trained agent does in test games).
        score_range: ``(lowest, highest)`` score of a game, for the empty plot before the first run
            (default 0 to the goal, or 0 to 1).

    Attributes:
        sliders: the sliders by name (``"epsilon"``, ..., ``"games"``).
        button, image, status: the Train button, the learning-curve picture and the status line.
        table_image: the picture of the trained agent's q-table (shown for grid worlds such as FrozenLake).
        agent, scores: the agent of the last run and its score in every game.
        error: the exception that stopped the last run, if any (its message is in the status line).
    """

    def __init__(
        self,
        make_env: Callable[[], object],
        agent_class: type,
        *,
        epsilon: float | None = None,
        epsilon_decay: float | None = None,
        learning_rate: float | None = None,
        discount: float | None = None,
        games: int | None = None,
        agent_kwargs: dict | None = None,
        seed: int | None = 0,
        goal: float | None = None,
        refresh_every: int | None = None,
        exercise: str = "the exercises above",
        more_sliders: dict | None = None,
        picture: Callable[[object], object] | None = None,
        max_games: int | None = None,
        goal_words: str = "reached the goal",
        report: Callable[[object], str] | None = None,
        score_range: tuple[float, float] | None = None,
    ):
        if not callable(make_env) or hasattr(make_env, "step"):
            raise TypeError(
                "make_env must be a function that makes the game, not the game itself: "
                'for example make_env=lambda: helpers.make("FrozenLake-v1", is_slippery=False).'
            )
        if not isinstance(agent_class, type) and hasattr(agent_class, "get_action"):
            raise TypeError("agent_class must be the class itself (QLearningAgent), not an agent made from it: "
                            "leave out the brackets.")
        if not callable(agent_class):
            raise TypeError(
                f"agent_class must be your agent's class (for example QLearningAgent), not {agent_class!r}."
            )
        if max_games is not None and (isinstance(max_games, bool) or not isinstance(max_games, int)
                                      or max_games < GAMES[1]):
            raise ValueError(f"max_games must be a whole number of games, at least {GAMES[1]}, not {max_games!r}.")
        if report is not None and not callable(report):
            raise TypeError("report must be a function that takes the trained agent and gives a line of text.")
        if score_range is not None and not (len(score_range) == 2 and score_range[0] < score_range[1]):
            raise ValueError(f"score_range must be (lowest, highest) with lowest below highest, not {score_range!r}.")
        if refresh_every is not None and refresh_every < 1:
            raise ValueError(f"refresh_every must be at least 1 game, not {refresh_every}.")
        self.make_env = make_env
        self.agent_class = agent_class
        self.agent_kwargs = dict(agent_kwargs or {})
        self.seed = seed
        self.goal = goal
        self.refresh_every = refresh_every
        self.exercise = exercise
        self.picture = picture
        self.goal_words = goal_words
        self.report = report
        self.score_range = score_range
        self.agent = None
        self.scores: list[float] = []
        self.error: BaseException | None = None

        chosen = {"epsilon": epsilon, "epsilon_decay": epsilon_decay, "learning_rate": learning_rate,
                  "discount": discount}
        defaults = _class_defaults(agent_class)
        self.sliders: dict[str, widgets.Widget] = {}
        rows = []
        for name, (label, low, high, step, fallback, help_text) in SLIDERS.items():
            value = _start_value(name, chosen[name], defaults.get(name), fallback, low, high)
            slider = widgets.FloatSlider(value=value, min=low, max=high, step=step, description=label,
                                         readout_format=".3f" if step < 0.01 else ".2f", continuous_update=False,
                                         style={"description_width": "110px"},
                                         layout=widgets.Layout(width="420px"))
            self.sliders[name] = slider
            rows.append(widgets.HBox([slider, widgets.HTML(f"<i>{help_text}</i>")]))
        label, low, high, step, fallback, help_text = GAMES
        high = max_games or high
        self.sliders["games"] = widgets.IntSlider(
            value=int(_start_value("games", games, None, fallback, low, high)), min=low, max=high, step=step,
            description=label, continuous_update=False, style={"description_width": "110px"},
            layout=widgets.Layout(width="420px"))
        rows.append(widgets.HBox([self.sliders["games"], widgets.HTML(f"<i>{help_text}</i>")]))
        for name, (label, low, high, step, help_text) in (more_sliders or {}).items():
            value = _start_value(name, None, defaults.get(name), low, low, high)
            whole = all(isinstance(x, int) for x in (low, high, step))
            kind = widgets.IntSlider if whole else widgets.FloatSlider
            self.sliders[name] = kind(value=int(value) if whole else value, min=low, max=high, step=step,
                                      description=label, continuous_update=False,
                                      style={"description_width": "110px"}, layout=widgets.Layout(width="420px"))
            rows.append(widgets.HBox([self.sliders[name], widgets.HTML(f"<i>{help_text}</i>")]))

        self.button, self.status, (self.image, self.table_image) = train_controls(
            self.train, "Make a new agent with these settings and train it", ("560px", "330px"))
        self.grid = _grid_squares(make_env)  # squares of a grid world (FrozenLake), else None
        pictures = [self.image, self.table_image] if self.grid or picture else [self.image]
        if picture and not self.grid:  # nothing to show before the first run
            self.table_image.layout = widgets.Layout(width="560px", display="none")
        # side by side where there is room, else the second picture goes under the first
        self.widget = widgets.VBox([*rows, self.button, self.status,
                                    widgets.HBox(pictures, layout=widgets.Layout(flex_flow="row wrap"))])
        # Pictures from the start: an empty Image widget shows as a broken picture.
        self._draw(self.sliders["games"].value, title="The learning curve appears here when you press Train")
        self._draw_table(None)

    def values(self) -> dict:
        """The slider values by name, exactly as they will be given to the agent class."""
        return {name: slider.value for name, slider in self.sliders.items()}

    def train(self) -> list[float]:
        """Make a fresh agent with the slider values and train it (what the Train button does).

        Returns the score of every game ([] when training could not run; see the status line).
        """
        settings = self.values()
        games = settings.pop("games")
        self.agent, self.scores, self.error = None, [], None
        self._draw_table(None)  # the last agent's table is not this one's
        self.button.disabled = True
        every = self.refresh_every or max(1, games // 10)
        started = time.perf_counter()
        try:
            env = self.make_env()
            self._say("Making a new agent...")
            self.agent = self.agent_class(**settings, **self.agent_kwargs)

            def after_game(index: int, score: float) -> None:
                self.scores.append(score)
                if (index + 1) % every == 0 and index + 1 < games:
                    self._draw(games)
                    self._say(f"Training... game {index + 1} of {games}{self._epsilon_now()}.")

            train(env, self.agent, games, seed=self.seed, progress=False, on_game=after_game)
            self._draw(games)
            self._draw_table(getattr(self.agent, "q", None))
            self._draw_picture()
            self._say(self._summary(env, games, time.perf_counter() - started))
        except NotImplementedError as error:
            self.error = error
            self._say(
                f"⚠️ Your agent isn't finished yet: part of it still says <code>raise NotImplementedError()</code>. "
                f"Finish {html.escape(self.exercise)}, run those cells, then press <b>Train</b> again.",
                colour="#b35900")
        except Exception as error:  # a button's errors are otherwise hidden in a log: show them here
            self.error = error
            self._say(
                f"⚠️ Training stopped with an error: <code>{html.escape(type(error).__name__)}: "
                f"{html.escape(str(error))}</code>. Fix your agent, run its cell, then press <b>Train</b> again.",
                colour="#b30000")
        finally:
            self.button.disabled = False
        return list(self.scores)

    def _draw(self, games: int, title: str | None = None) -> None:
        fig = plot_learning_curve(self.scores, window=max(1, games // 20), goal=self.goal,
                                  title=title or f"Learning curve ({len(self.scores)} of {games} games)")
        fig.axes[0].set_xlim(0, games + 1)  # the curve grows from left to right while it trains
        if not self.scores and self.score_range is not None:  # before the first Train: the game's scores
            low, high = self.score_range
            fig.axes[0].set_ylim(low, high)
        elif not self.scores:  # before the first Train: empty axes, not a broken picture
            fig.axes[0].set_ylim(-0.05, 1.05 if self.goal is None else max(1.05, self.goal * 1.05))
        self.image.value = _png(fig)

    def _draw_table(self, table) -> None:
        """Draw the trained agent's q-table (or, with None, an empty one to fill) in a grid world."""
        if not self.grid:
            return
        env, squares = self.grid
        title = "What the agent learned"
        if table is None:
            table, title = np.zeros((squares, 4)), "Its q-table appears here after training"
        try:
            fig = plot_q_table(table, env, title=title)
        except (ValueError, TypeError):  # a table that does not fit the map: the curve is enough
            return
        self.table_image.value = _png(fig)

    def _draw_picture(self) -> None:
        if self.picture is None or self.grid:
            return
        self.table_image.value = _png(self.picture(self.agent))
        self.table_image.layout.display = None

    def _say(self, text: str, colour: str | None = None) -> None:
        self.status.value = f'<span style="color:{colour}">{text}</span>' if colour else text

    def _epsilon_now(self) -> str:
        epsilon = getattr(self.agent, "epsilon", None)
        return f" (epsilon is now {epsilon:.3f})" if isinstance(epsilon, (int, float)) else ""

    def _summary(self, env, games: int, seconds: float) -> str:
        scores = np.asarray(self.scores)
        last = max(1, games // 10)
        recent = "the last game" if last == 1 else f"the last {last} games"
        parts = [f"Trained {_count(games, 'game')} in {seconds:.1f} s.",
                 f"Average score of {recent}: <b>{scores[-last:].mean():.2f}</b>."]
        if self.goal is not None:
            parts.append(f"Games that {html.escape(self.goal_words)}: {np.mean(scores >= self.goal):.0%} overall, "
                         f"{np.mean(scores[-last:] >= self.goal):.0%} in {recent}.")
        if hasattr(self.agent, "epsilon"):
            with greedy(self.agent):
                result = run_episode(env, self.agent, seed=self.seed)
            parts.append(f"Playing greedily (epsilon 0), it scores <b>{result.total_reward:g}</b> "
                         f"in {_count(result.steps, 'step')}.")
        if self.report is not None:
            parts.append(html.escape(str(self.report(self.agent))))
        favourites = squares_with_a_favourite(env, getattr(self.agent, "q", None))
        if favourites is not None:
            learned, squares = favourites
            parts.append(f"It has a favourite move (an arrow in the picture) on <b>{learned}</b> of the "
                         f"{squares} squares it can stand on.")
        return " ".join(parts)

    def _repr_mimebundle_(self, **kwargs):
        return self.widget._repr_mimebundle_(**kwargs)


def _grid_squares(make_env):
    """(a game, its number of squares) when make_env makes a grid world with a map, else None."""
    try:
        env = make_env()
        desc = getattr(getattr(env, "unwrapped", env), "desc", None)
    except Exception:  # training will report it; the explorer still shows its sliders
        return None
    return None if desc is None else (env, int(np.asarray(desc).size))


def squares_with_a_favourite(env, q) -> tuple[int, int] | None:
    """(squares where the q-table prefers a move, squares the agent can stand on) in a grid world.

    A square counts when its moves do not all have the same value: :func:`helpers.plots.plot_q_table`
    draws an arrow there instead of a dot. Holes and the goal do not count. None for a game
    without a map or a table that does not fit it.

    >>> import helpers
    >>> q = np.zeros((16, 4))
    >>> q[14, 2] = 1.0
    >>> squares_with_a_favourite(helpers.make("FrozenLake-v1", is_slippery=False), q)
    (1, 11)
    """
    desc = getattr(getattr(env, "unwrapped", env), "desc", None)
    if desc is None or q is None:
        return None
    tiles = [t.decode() if isinstance(t, bytes) else str(t) for t in np.asarray(desc).ravel()]
    q = np.asarray(q, dtype=float)
    if q.ndim != 2 or len(q) != len(tiles):
        return None
    squares = [i for i, tile in enumerate(tiles) if tile not in "HG"]
    return sum(not np.all(q[i] == q[i][0]) for i in squares), len(squares)


def squares_that_reach_goal(env, agent, *, goal: float = 1, max_steps: int = 100) -> dict[int, bool]:
    """For a grid world (FrozenLake): from which squares does the agent, playing greedily, reach the goal?

    Returns ``{square: reached}`` for every square that is neither a hole nor the goal, or ``{}``
    for a game without a map. Plays on a copy of the agent, so the agent itself is unchanged.

    >>> import helpers
    >>> class Right:  # always walks right
    ...     epsilon = 0
    ...     def get_action(self, state):
    ...         return 2
    >>> reach = squares_that_reach_goal(helpers.make("FrozenLake-v1", is_slippery=False), Right())
    >>> len(reach), [square for square, reached in reach.items() if reached]
    (11, [13, 14])
    """
    game = getattr(env, "unwrapped", env)
    desc = getattr(game, "desc", None)
    if desc is None:
        return {}
    env.reset(seed=0)
    if not hasattr(game, "s"):  # a map, but not FrozenLake's way of keeping the agent's square
        return {}
    tiles = [t.decode() if isinstance(t, bytes) else str(t) for t in np.asarray(desc).ravel()]
    player = copy.deepcopy(agent)  # its random numbers (ties) must not change the agent's next run
    reached = {}
    for square, tile in enumerate(tiles):
        if tile in "HG":
            continue
        env.reset(seed=0)
        game.s = square  # start the game on this square
        state, total = square, 0.0
        with greedy(player) if hasattr(player, "epsilon") else _nothing():
            for _ in range(max_steps):
                state, reward, terminated, truncated, _info = env.step(player.get_action(state))
                total += float(reward)
                if terminated or truncated:
                    break
        reached[square] = total >= goal
    env.reset(seed=0)
    return reached


class _nothing:
    def __enter__(self):
        return None

    def __exit__(self, *exc):
        return False


def _count(number: int, word: str) -> str:
    return f"{number} {word}" if number == 1 else f"{number} {word}s"


def _png(fig) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=80)
    return buffer.getvalue()


def _class_defaults(agent_class) -> dict:
    try:
        parameters = inspect.signature(agent_class).parameters.values()
    except (TypeError, ValueError):
        return {}
    return {p.name: p.default for p in parameters if p.default is not inspect.Parameter.empty}


def _start_value(name, chosen, default, fallback, low, high):
    """Where a slider starts: the value asked for, else the agent's default, else the usual one."""
    if chosen is not None:
        if isinstance(chosen, bool) or not isinstance(chosen, (int, float)) or not low <= chosen <= high:
            raise ValueError(f"{name}={chosen!r} is outside what the {name} slider can show. "
                             f"Choose a number from {low} to {high}.")
        return chosen
    if isinstance(default, (int, float)) and not isinstance(default, bool):
        return min(max(default, low), high)  # the closest value the slider can show
    return fallback
