"""Checkers for the Mountain Car Q-learning lesson: the box number, the update and the agent.

Each checker hands your code to the judge, which asks it about cases whose answers it knows (a
car's position and velocity, a step of a game) and names the usual mistakes. The trained agent is
scored on games the judge plays itself: your agent only says which way to push.

A checker given a stub says the exercise is not started:

>>> def unfinished(observation, boxes):
...     raise NotImplementedError()
>>> check_state_of(unfinished)  # doctest: +NORMALIZE_WHITESPACE
Traceback (most recent call last):
...
helpers.checks.CheckFailed: Exercise 2 isn't done yet: its cell still says `raise NotImplementedError()`.
Replace that line with your code, run the cell, then run this test again.
"""

from __future__ import annotations

import numpy as np

from helpers.checks.client import class_name, judged, run_check
from helpers.checks.qlearning import q_update_adapter
from helpers.checks.wire import plain_or_named
from helpers.episodes import Experience, greedy

# The agent's settings while its parts are checked (the trained agent uses the lesson's own).
PART_SETTINGS = dict(actions=(0, 2), learning_rate=0.5, discount=0.99, epsilon=1.0, epsilon_decay=0.9,
                     epsilon_min=0.0)
# Of 10 greedy games, this many must reach the flag (the lesson's promise: 9 of 10; how often a correct
# answer misses it: benchmarks/README.md, "Lesson 08").
NEEDED = 9


def _plain(value):
    """A number as a Python number; a tuple, list or array as {"sequence": [...]}; else by type."""
    if isinstance(value, (tuple, list, np.ndarray)):
        try:
            return {"sequence": [plain_or_named(v) for v in np.asarray(value).ravel().tolist()]}
        except (TypeError, ValueError):
            return plain_or_named(value)
    return plain_or_named(value)


@judged
def check_state_of(state_of, *, seed: int = 0, exercise: str = "Exercise 2") -> None:
    """Check ``state_of(observation, boxes)``: the number of the box a (position, velocity) falls in."""
    __tracebackhide__ = True

    def run(observation, boxes):
        return _plain(state_of(np.asarray(observation, dtype=np.float32), boxes))

    run_check("mountaincar_q.StateOf", {"seed": int(seed)}, {"state_of": run}, exercise)


@judged
def check_car_update(q_update, *, seed: int = 0, cases: int = 12, exercise: str = "Exercise 3") -> None:
    """Check ``q_update(q, experience, learning_rate, discount)`` on Mountain Car steps.

    The flag ends a game (``terminated``); the 200-step limit only cuts it short, so the update
    must still look ahead there.
    """
    __tracebackhide__ = True
    run_check("mountaincar_q.CarUpdate", {"seed": int(seed), "cases": int(cases)},
              {"q_update": q_update_adapter(q_update)}, exercise)


def _table(agent):
    q = getattr(agent, "q", None)
    if q is None:
        return None
    shape = list(np.shape(q)) if isinstance(q, np.ndarray) else None
    if shape is None or len(shape) != 2:
        return {"type": type(q).__name__, "shape": shape, "rows": None}
    return {"type": "ndarray", "shape": shape, "rows": np.asarray(q, dtype=float).tolist()}


def agent_adapters(agent_class) -> dict:
    """What the judge asks of an agent class beyond its methods: its table, and one step of training."""

    def train_step(agent, experience):
        state, action, next_state, reward, terminated = experience
        agent.train(Experience(np.asarray(state, dtype=np.float32), action,
                               np.asarray(next_state, dtype=np.float32), reward, terminated))

    def act(agent, observation):
        return plain_or_named(agent.get_action(np.asarray(observation, dtype=np.float32)))

    return {"agent_class": agent_class, "table": _table, "train": train_step, "act": act}


def trained_info(agent, agent_class, table, **more) -> dict | None:
    """What the judge reads of a trained agent (None if there is none): whether ``agent_class`` made it,
    ``table(agent)``, its epsilon, and each of ``more`` (a function of the agent)."""
    if agent is None:
        return None
    return {"is_instance": isinstance(agent_class, type) and isinstance(agent, agent_class), "table": table(agent),
            "epsilon": plain_or_named(getattr(agent, "epsilon", None)), **{key: of(agent) for key, of in more.items()}}


def greedy_actor(agent):
    """``act(observation)``: the trained agent's action at epsilon 0, as a plain number."""

    def act(observation):
        observation = np.asarray(observation, dtype=np.float32)
        if hasattr(agent, "epsilon"):
            with greedy(agent):
                return plain_or_named(agent.get_action(observation))
        return plain_or_named(agent.get_action(observation))

    return act


@judged
def check_car_agent(agent_class, *, seed: int = 0, exercise: str = "Exercise 4") -> None:
    """Take a Mountain Car Q-learning agent class apart: its table, train, get_action, epsilon, seed."""
    __tracebackhide__ = True
    run_check("mountaincar_q.CarAgent", {"seed": int(seed), "agent_name": class_name(agent_class)},
              agent_adapters(agent_class), exercise)


@judged
def check_trained_agent(agent, agent_class, *, seeds=range(10), exercise: str = "Exercise 4") -> None:
    """The trained ``agent`` plays one greedy game per seed; it must reach the flag in 9 of 10.

    The judge makes and plays the games; the agent is asked only for its action (with epsilon 0).
    """
    __tracebackhide__ = True

    def actions_of(agent):
        actions = getattr(agent, "actions", None)
        return [plain_or_named(a) for a in actions] if isinstance(actions, (tuple, list)) else _plain(actions)

    def info():
        return trained_info(agent, agent_class, _table, boxes=lambda a: plain_or_named(getattr(a, "boxes", None)),
                            actions=actions_of)

    act = greedy_actor(agent)

    def act_many(observations):
        return [act(observation) for observation in np.asarray(observations, dtype=np.float32)]

    run_check("mountaincar_q.TrainedAgent", {"seeds": [int(s) for s in seeds], "needed": NEEDED},
              {"info": info, "act_many": act_many}, exercise)
