"""Checkers for the Lunar Lander lesson: the pilot, the Q update, the agent and the trained agent.

The games are played by the judge: your pilot or agent is only asked which engine to fire in each
state it is shown, so it never touches the games it is scored on. A pilot that crashes gets its
average and the tier it missed:

>>> class FreeFall:
...     def __init__(self, env): self.env = env
...     def get_action(self, state): return 0
>>> check_pilot(FreeFall)  # doctest: +NORMALIZE_WHITESPACE
Traceback (most recent call last):
...
helpers.checks.CheckFailed: Your pilot averaged -139.2 over 10 games (worst -215.2, best -107.5); it needs
-120 or more (a random pilot averages about -190). Look at how it crashes: is it falling too fast (state[3]),
or tipping over (state[4] and state[5])?
"""

from __future__ import annotations

import contextlib
import sys

import numpy as np

from helpers.checks import CheckFailed
from helpers.checks.client import class_name, judged, run_agent_check, run_check
from helpers.checks.mountaincar import check_to_box
from helpers.checks.mountaincar_q import agent_adapters, greedy_actor, trained_info
from helpers.checks.qlearning import q_update_adapter
from helpers.checks.wire import plain_or_named

ENV_ID = "LunarLander-v3"
SOLVED = 200  # LunarLander's official "solved" average score
# The tiers (how the reference, random and wrong pilots score: benchmarks/README.md, "Lesson 12").
BETTER_THAN_RANDOM = -120
POSITIVE = 0
# The trained Q-learning agent's greedy MEDIAN game score must reach this (the median, as a few
# games that fly off the screen can cost 500 each and swing an average of 20 games by 100; how often
# a correct answer misses it: benchmarks/README.md, "Lesson 12").
TRAINED_TARGET = -100
# The agent's settings while its parts are checked (the trained agent uses the lesson's own).
PART_SETTINGS = dict(learning_rate=0.5, discount=0.99, epsilon=1.0, epsilon_decay=0.9, epsilon_min=0.0)


class HeuristicNotAllowed(Exception):
    """Raised when a pilot asks Gymnasium's heuristic while its tiers are checked."""


@contextlib.contextmanager
def _heuristic_refuses(agent_class):
    """While a pilot is checked, Gymnasium's heuristic (wherever the notebook keeps it) refuses to fly.

    Exercise 1 asks for rules of the student's own; a pilot that hands its states to ``heuristic``
    (directly, or through the lesson's ``built_in_pilot``) would otherwise score its 260 points.
    """
    from gymnasium.envs.box2d import lunar_lander

    real = lunar_lander.heuristic

    def refuses(*args, **kwargs):
        raise HeuristicNotAllowed("the check does not let Gymnasium's heuristic fly your lander")

    namespaces = [vars(lunar_lander), vars(sys.modules["__main__"])]
    home = sys.modules.get(getattr(agent_class, "__module__", None) or "")
    if home is not None:
        namespaces.append(vars(home))  # where the pilot was written
    with contextlib.suppress(Exception):
        from IPython import get_ipython  # the notebook's namespace, when the check runs in one

        namespaces.append(get_ipython().user_ns)
    namespaces = list({id(space): space for space in namespaces}.values())  # each dict once (by identity)
    patched = [(space, name) for space in namespaces for name, value in list(space.items()) if value is real]
    for space, name in patched:
        space[name] = refuses
    try:
        yield
    finally:
        for space, name in patched:
            space[name] = real


def _pilot(task, agent_class, seeds, exercise):
    with _heuristic_refuses(agent_class):
        run_agent_check(task, agent_class, {"seeds": [int(s) for s in seeds]}, exercise)


@judged
def check_pilot(agent_class, *, seeds=range(10), exercise: str = "Exercise 1") -> None:
    """First tier: the pilot's average over the seeded games is clearly better than random (-120 or more)."""
    __tracebackhide__ = True
    _pilot("lunar.BetterThanRandom", agent_class, seeds, exercise)


@judged
def check_pilot_positive(agent_class, *, seeds=range(10), exercise: str = "Exercise 1") -> None:
    """Second tier: the pilot's average score is above 0."""
    __tracebackhide__ = True
    _pilot("lunar.Positive", agent_class, seeds, exercise)


@judged
def check_pilot_solved(agent_class, *, seeds=range(10), exercise: str = "Exercise 1") -> None:
    """The stretch goal: an average of 200 or more, the score at which LunarLander counts as solved."""
    __tracebackhide__ = True
    _pilot("lunar.Solved", agent_class, seeds, exercise)


@judged
def check_lander_update(q_update, *, seed: int = 0, cases: int = 12, exercise: str = "Exercise 2") -> None:
    """Check ``q_update(q, experience, learning_rate, discount)`` on Lunar Lander steps.

    A crash or a landing ends the game (``terminated``); the 1000-step limit only cuts it short.
    """
    __tracebackhide__ = True
    run_check("lunar.LanderUpdate", {"seed": int(seed), "cases": int(cases)},
              {"q_update": q_update_adapter(q_update)}, exercise)


# A table with more rows than this is far more than a lesson's games can fill; the checks say so
# without reading it (100 million rows of zeros cost no memory until something reads them all).
MAX_ROWS = 100_000


def _lander_table(agent):
    """What the judge needs of ``agent.q``: its shape and its nonzero cells (the first 50), never all of it."""
    q = getattr(agent, "q", None)
    if q is None:
        return None
    if not isinstance(q, np.ndarray) or q.ndim != 2:
        return {"type": type(q).__name__, "shape": list(q.shape) if isinstance(q, np.ndarray) else None}
    seen = {"type": "ndarray", "shape": list(q.shape)}
    if q.shape[0] > MAX_ROWS:
        return seen
    try:
        cells = np.argwhere(q != 0)
        seen["nonzero"] = int(len(cells))
        seen["cells"] = [[int(r), int(c), float(q[r, c])] for r, c in cells[:50]]
    except (TypeError, ValueError):  # numbers that are not numbers: the judge says what q should hold
        seen["nonzero"] = None
    return seen


def _lander_row(agent, row):
    return [float(v) for v in np.asarray(agent.q[int(row)], dtype=float)]


def _chosen(chosen):
    """CHOSEN as plain numbers for the judge, or a description of what it is when it is not a list of 4."""
    try:
        return [[int(index), float(low), float(high), int(boxes)] for index, low, high, boxes in chosen]
    except (TypeError, ValueError):
        return repr(chosen)[:200]


def _state_adapter(state_of):
    def run(observation):
        return plain_or_named(state_of(np.asarray(observation, dtype=np.float32)))

    return run


@judged
def check_lander_agent(agent_class, state_of, to_box=None, chosen=None, *, seed: int = 0,
                       exercise: str = "Exercise 3") -> None:
    """Take the agent apart: ``to_box`` (Lesson 8's check), then the table, ``state_of`` on real states and
    on one state in each combination of the ``chosen`` boxes, train, get_action, epsilon and seed."""
    __tracebackhide__ = True
    if to_box is not None:
        check_to_box(to_box, seed=seed, exercise=exercise)
    if chosen is None and to_box is not None:
        raise CheckFailed(f"{exercise} isn't done yet: CHOSEN is still None. Make it your list of (index, low, "
                          "high, boxes) and ROWS the product of your numbers of boxes, run their cell, then run "
                          "this test again.", exercise, not_done=True)
    params = {"seed": int(seed), "chosen": None if chosen is None else _chosen(chosen),
              "agent_name": class_name(agent_class)}
    run_check("lunar.LanderAgent", params,
              {**agent_adapters(agent_class), "table": _lander_table, "row": _lander_row,
               "state_of": _state_adapter(state_of)}, exercise)


@judged
def check_trained_lander(agent, agent_class, *, seeds=range(20), exercise: str = "Exercise 3") -> None:
    """The trained ``agent`` plays one greedy game per seed; its median score must reach -100.

    The judge makes and plays the games; the agent is asked only for its action (with epsilon 0).
    """
    __tracebackhide__ = True

    run_check("lunar.TrainedLander", {"seeds": [int(s) for s in seeds], "target": TRAINED_TARGET},
              {"info": lambda: trained_info(agent, agent_class, _lander_table), "act": greedy_actor(agent)}, exercise)
