"""Checkers for the tic-tac-toe Q-learning lesson: the board's row number, the legal moves, the agent.

Each checker hands your code to the judge, which asks it about exact boards (plus random ones
made from ``seed``, so hidden tests can use boards the visible ones do not) and, when an answer
is wrong, says which usual mistake was made. The trained agent is scored on games the judge
plays itself, against the random player. The adapters here only turn boards and tables into
plain data and back.

A checker given a stub says the exercise is not started:

>>> def unfinished(board):
...     raise NotImplementedError()
>>> check_board_key(unfinished)  # doctest: +NORMALIZE_WHITESPACE
Traceback (most recent call last):
...
helpers.checks.CheckFailed: Exercise 1 isn't done yet: its cell still says `raise NotImplementedError()`.
Replace that line with your code, run the cell, then run this test again.
"""

from __future__ import annotations

import numpy as np

from helpers.checks import CheckFailed
from helpers.checks.client import class_name, judged, run_check
from helpers.checks.wire import NOT_PLAIN, plain_or_named
from helpers.episodes import Experience, greedy

# The settings the agent class is made with in Exercise 3 (the lesson's defaults).
AGENT_SETTINGS = dict(learning_rate=0.5, discount=0.9, epsilon=1.0, epsilon_decay=0.999, epsilon_min=0.05)
ROWS = 3 ** 9  # one row of the q-table for every board

def _board(cells) -> np.ndarray:
    return np.array(cells, dtype=np.int64)


@judged
def check_board_key(board_key, *, seed: int = 0, cases: int = 20, exercise: str = "Exercise 1") -> None:
    """Check ``board_key(board)``: the board as a number in base 3, cell 0 the lowest digit."""
    __tracebackhide__ = True
    run_check("tictactoe_q.BoardKey", {"seed": int(seed), "cases": int(cases)},
              {"board_key": lambda cells: plain_or_named(board_key(_board(cells)))}, exercise)


def _listed(value):
    """What ``legal_actions`` returned, as a list of plain values (or the type's name)."""
    if isinstance(value, (list, tuple, np.ndarray)):
        return [plain_or_named(v) for v in np.asarray(value, dtype=object).reshape(-1)]
    return plain_or_named(value)


@judged
def check_legal_actions(legal_actions, *, seed: int = 0, exercise: str = "Exercise 2") -> None:
    """Check ``legal_actions(mask)``: the numbers of the empty squares, smallest first."""
    __tracebackhide__ = True

    def run(mask):
        mask = np.array(mask, dtype=np.int8)
        before = mask.copy()
        got = _listed(legal_actions(mask))
        return {"actions": got, "changed": not np.array_equal(mask, before)}

    run_check("tictactoe_q.LegalActions", {"seed": int(seed)}, {"legal_actions": run}, exercise)


def agent_adapters(agent_class) -> dict:
    """What the judge asks of an agent class: make one, read and write rows of its table, use it."""

    def table_shape(agent):
        q = getattr(agent, "q", None)
        return list(q.shape) if isinstance(q, np.ndarray) else {NOT_PLAIN: type(q).__name__}

    def row(agent, key):
        return [plain_or_named(v) for v in agent.q[key]]

    def set_row(agent, key, values):
        agent.q[key] = values

    def nonzero(agent):
        return [[int(k), int(a)] for k, a in np.argwhere(agent.q != 0)[:50]]

    def train(agent, state, action, next_state, reward, terminated):
        agent.train(Experience(_board(state), int(action), _board(next_state), float(reward), bool(terminated)))

    def action(agent, state):
        return plain_or_named(agent.get_action(_board(state)))

    return {"agent_class": agent_class, "table_shape": table_shape, "row": row, "set_row": set_row,
            "nonzero": nonzero, "train": train, "action": action}


@judged
def check_agent_class(agent_class, *, seed: int = 0, exercise: str = "Exercise 3") -> None:
    """Check a tic-tac-toe Q-learning agent class on exact boards and steps (no training run).

    Its table, the Q update (a last step must not look ahead; the look-ahead uses legal moves
    only), choosing among legal moves only, epsilon decay and its seed.
    """
    __tracebackhide__ = True
    run_check("tictactoe_q.AgentClass", {"seed": int(seed), "agent_name": class_name(agent_class)},
              agent_adapters(agent_class), exercise)


@judged
def check_lesson_10_answers(board_key, legal_actions, agent_class, *, seed: int = 0,
                            exercise: str = "Exercise 1") -> None:
    """Check Lesson 10's three answers pasted together: ``board_key``, ``legal_actions``, then the agent class.

    The three checks of Lesson 10 run in that order, so a mistake is named in the function it is
    in: a wrong row number fails at ``board_key``, not later as a wrong update in ``train``.
    """
    __tracebackhide__ = True
    check_board_key(board_key, seed=seed, exercise=exercise)
    check_legal_actions(legal_actions, seed=seed, exercise=exercise)
    check_agent_class(agent_class, seed=seed, exercise=exercise)


@judged
def check_trained_agent(agent, agent_class=None, *, seed: int = 0, games: int = 300,
                        exercise: str = "Exercise 4") -> None:
    """Play ``games`` games of the trained ``agent`` (greedy, moving first) against the random player.

    With ``agent_class``, the agent must be one made from that class (as it is now): an agent
    trained before the class was changed is refused.

    The judge plays the games itself, with game seeds made from ``seed``: at least 90% must be
    wins and at most 3% losses (an illegal move counts as a loss).
    """
    __tracebackhide__ = True
    if agent is None:
        raise CheckFailed(f"{exercise} isn't done yet: there is no trained agent (`agent` is None). Finish "
                          "Exercises 1 to 3, run the training cell above to the end, then run this test again.",
                          exercise, not_done=True)
    if isinstance(agent, type):
        raise CheckFailed("Give the trained agent, check_trained_agent(agent), not its class: the class has "
                          "learned nothing.")
    if agent_class is not None and not isinstance(agent, agent_class):
        raise CheckFailed(f"This agent was not made from your {getattr(agent_class, '__name__', 'agent class')} as "
                          "it is now (did you change the class and run its cell again?). Run the training cell "
                          "again, then this test.")

    def move(state):
        with greedy(agent):
            return plain_or_named(agent.get_action(_board(state)))

    run_check("tictactoe_q.TrainedAgent", {"seed": int(seed), "games": int(games)}, {"move": move}, exercise)
