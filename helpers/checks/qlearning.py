"""Checkers for the Q-learning lesson: the update, epsilon-greedy, epsilon decay and the agent.

Each checker hands your code to the judge, which runs it on exact cases (plus random ones made
from ``seed``, so hidden tests can use cases the visible ones do not) and, when an answer is
wrong, tries the usual mistakes to say which one was made. The small adapters here only turn
tables, experiences and random generators into plain data and back.

A checker given a stub says the exercise is not started:

>>> def unfinished(epsilon, epsilon_decay, epsilon_min):
...     raise NotImplementedError()
>>> check_decay_epsilon(unfinished)  # doctest: +NORMALIZE_WHITESPACE
Traceback (most recent call last):
...
helpers.checks.CheckFailed: Exercise 3 isn't done yet: its cell still says `raise NotImplementedError()`.
Replace that line with your code, run the cell, then run this test again.
"""

from __future__ import annotations

import numpy as np

from helpers.checks.client import class_name, judged, run_check
from helpers.checks.wire import plain_or_named
from helpers.episodes import Experience

# The settings the agent is graded with (the lesson's defaults), and how many games it trains
# (chosen by measurement: benchmarks/README.md, "Lesson 07").
GRADING_SETTINGS = dict(learning_rate=0.5, discount=0.95, epsilon=1.0, epsilon_decay=0.99, epsilon_min=0.05)
GRADING_GAMES = 1000
AGENT_PARAMETERS = ("learning_rate", "discount", "epsilon", "epsilon_decay", "epsilon_min", "seed")

def _returned(value):
    if isinstance(value, np.ndarray):
        return {"array_shape": list(value.shape)}
    return plain_or_named(value)


def q_update_adapter(q_update):
    """``q_update`` called with a numpy table and an Experience made from plain data."""

    def run(table, experience, learning_rate, discount):
        q = np.array(table, dtype=float)
        returned = q_update(q, Experience(*experience), learning_rate, discount)
        return {"table": np.asarray(q, dtype=float).tolist(), "returned": _returned(returned)}

    return run


@judged
def check_q_update(q_update, *, seed: int = 0, cases: int = 20, exercise: str = "Exercise 1") -> None:
    """Check ``q_update(q, experience, learning_rate, discount)`` on fixed and random cases.

    It should change ``q[state, action]`` in place, the way the lesson explains, and nothing else.
    """
    __tracebackhide__ = True
    run_check("qlearning.QUpdate", {"seed": int(seed), "cases": int(cases)},
              {"q_update": q_update_adapter(q_update)}, exercise)


def chooser_adapters(epsilon_greedy) -> dict:
    """``new_rng(seed)`` gives a generator's number; ``choose`` calls ``epsilon_greedy`` ``times`` times."""
    generators = []

    def new_rng(seed):
        generators.append(np.random.default_rng(seed))
        return len(generators) - 1

    def choose(q_values, epsilon, rng, times):
        values = np.array(q_values, dtype=float)
        before = values.copy()
        actions = []
        for _ in range(times):
            actions.append(plain_or_named(epsilon_greedy(values, epsilon, generators[rng])))
            if not np.array_equal(values, before):
                return {"actions": actions, "changed_to": np.round(values, 3).tolist()}
        return {"actions": actions, "changed_to": None}

    return {"new_rng": new_rng, "choose": choose}


@judged
def check_epsilon_greedy(epsilon_greedy, *, seed: int = 0, exercise: str = "Exercise 2") -> None:
    """Check ``epsilon_greedy(q_values, epsilon, rng)``: how often it explores, what it picks, ties, seeds."""
    __tracebackhide__ = True
    run_check("qlearning.EpsilonGreedy", {"seed": int(seed)}, chooser_adapters(epsilon_greedy), exercise)


@judged
def check_decay_epsilon(decay_epsilon, *, seed: int = 0, exercise: str = "Exercise 3") -> None:
    """Check ``decay_epsilon(epsilon, epsilon_decay, epsilon_min)`` on fixed and random cases, and over many games."""
    __tracebackhide__ = True
    run_check("qlearning.DecayEpsilon", {"seed": int(seed)},
              {"decay_epsilon": lambda *args: plain_or_named(decay_epsilon(*args))}, exercise)


def _table(agent):
    """The agent's q-table as rows of plain numbers (any table whose ``q[state]`` holds the values)."""
    q = getattr(agent, "q", None)
    if q is None:
        return None
    seen = {"type": type(q).__name__, "shape": list(q.shape) if isinstance(q, np.ndarray) else None,
            "length": len(q) if hasattr(q, "__len__") else None, "rows": None}
    try:
        rows = [list(q[state]) for state in range(16)]
    except Exception:  # not 16 rows: the judge says what the table should be
        return seen
    seen["rows"] = [[v if type(v) in (int, float) else plain_or_named(v) if isinstance(v, np.number) else None
                     for v in row] for row in rows]
    return seen


def agent_adapters(agent_class) -> dict:
    """What the judge asks of an agent class beyond calling its methods: its table, and training it."""
    import helpers
    from helpers.episodes import train

    def train_step(agent, experience):
        agent.train(Experience(*experience))

    def train_games(agent, games, seed):
        epsilons = []
        env = helpers.make("FrozenLake-v1", is_slippery=False)
        train(env, agent, games, seed=seed, progress=False,
              on_game=lambda game, score: epsilons.append(plain_or_named(getattr(agent, "epsilon", None))))
        return {"epsilons": epsilons}

    return {"agent_class": agent_class, "table": _table, "train": train_step, "train_games": train_games}


@judged
def check_q_learning_agent(agent_class, *, seeds=range(3), games: int = GRADING_GAMES,
                           exercise: str = "Exercise 4") -> None:
    """Check a Q-learning agent class for FrozenLake 4x4 (``is_slippery=False``).

    The judge takes the agent apart first (its table, train, get_action, reduce_greediness, its
    seed), then trains one agent per seed for ``games`` games with :data:`GRADING_SETTINGS` and
    plays one greedy game with it, which must reach the goal.
    """
    __tracebackhide__ = True
    params = {"seeds": [int(s) for s in seeds], "games": int(games), "agent_name": class_name(agent_class)}
    run_check("qlearning.QLearningAgent", params, agent_adapters(agent_class), exercise)
