"""Checkers for the neural-network lesson (05-cartpole-neural-network).

Each checker hands your code to the judge (see :mod:`helpers.checks.client`), which runs it on
exact cases, or plays CartPole games in which it asks your network which way to push. When an
answer is wrong, the judge tries the usual mistakes to say which one was made. The adapters here
only turn the judge's plain numbers into numpy arrays and back.

A network's weights are a dict of numpy arrays: ``{"hidden": 8 x 4, "output": 8}``.

>>> def unfinished(weights, state):
...     raise NotImplementedError()
>>> check_forward(unfinished)  # doctest: +NORMALIZE_WHITESPACE
Traceback (most recent call last):
...
helpers.checks.CheckFailed: Exercise 1 isn't done yet: its cell still says `raise NotImplementedError()`.
Replace that line with your code, run the cell, then run this test again.
"""

from __future__ import annotations

import numpy as np

from helpers.checks import CheckFailed, not_done_message
from helpers.checks.cartpole import BETTER_THAN_LEANING
from helpers.checks.client import judged, run_check
from helpers.checks.wire import NOT_PLAIN

# The tiers are CartPole's (helpers.checks.cartpole); how often a correct network misses one:
# benchmarks/README.md, "Lesson 05".
SHAPES = {"hidden": (8, 4), "output": (8,)}


def _arrays(plain) -> dict:
    return {name: np.array(value, dtype=float) for name, value in plain.items()}


def _returned(value):
    """What the student's function gave back, as plain data the judge can read."""
    if value is None or type(value) in (bool, int, float):
        return {"value": value, "kind": type(value).__name__}
    if isinstance(value, (np.bool_, np.integer, np.floating)):
        return {"value": value.item(), "kind": "numpy " + type(value.item()).__name__}
    if isinstance(value, np.ndarray):
        shown = value.astype(float).ravel().tolist() if value.size <= 8 and value.dtype.kind in "biuf" else None
        return {"value": shown, "kind": "array", "shape": list(value.shape)}
    if isinstance(value, dict):
        return {"value": None, "kind": "dict", "keys": sorted(map(str, value))}
    return {"value": None, "kind": type(value).__name__}


def _plain_weights(weights):
    if not isinstance(weights, dict):
        return {NOT_PLAIN: type(weights).__name__}
    out = {}
    for name, value in weights.items():
        try:
            out[str(name)] = np.asarray(value, dtype=float).tolist()
        except (TypeError, ValueError):
            out[str(name)] = {NOT_PLAIN: type(value).__name__}
    return out


def forward_adapter(forward):
    def run(weights, state):
        return _returned(forward(_arrays(weights), np.array(state, dtype=float)))

    return run


@judged
def check_forward(forward, *, seed: int = 0, cases: int = 12, exercise: str = "Exercise 1") -> None:
    """``forward(weights, state)`` must give the network's chance of pushing right, a number from 0 to 1."""
    __tracebackhide__ = True
    run_check("network.Forward", {"seed": int(seed), "cases": int(cases)}, {"forward": forward_adapter(forward)},
              exercise)


@judged
def check_choose_action(choose_action, *, seed: int = 0, cases: int = 12, exercise: str = "Exercise 2") -> None:
    """``choose_action(weights, state)`` must push right (1) when the chance of right is above one half."""
    __tracebackhide__ = True
    run_check("network.ChooseAction", {"seed": int(seed), "cases": int(cases)},
              {"choose_action": forward_adapter(choose_action)}, exercise)


def step_adapter(gradient_step):
    def run(weights, gradients, learning_rate):
        given = _arrays(weights)
        returned = gradient_step(given, _arrays(gradients), learning_rate)
        answer = _returned(returned)
        if isinstance(returned, dict):
            answer["weights"] = _plain_weights(returned)
        answer["given_after"] = _plain_weights(given)
        return answer

    return run


@judged
def check_gradient_step(gradient_step, *, seed: int = 0, cases: int = 6, exercise: str = "Exercise 3") -> None:
    """``gradient_step(weights, gradients, learning_rate)`` must return new weights, one small step downhill."""
    __tracebackhide__ = True
    run_check("network.GradientStep", {"seed": int(seed), "cases": int(cases)},
              {"gradient_step": step_adapter(gradient_step)}, exercise)


def _network(choose_action, weights, exercise):
    __tracebackhide__ = True
    if weights is None:  # the training cell waited for an unfinished exercise
        raise CheckFailed(not_done_message(exercise), exercise, not_done=True)
    arrays = weights

    def policy(state):
        return choose_action(arrays, np.asarray(state, dtype=np.float32))

    return {"policy": policy, "weights": lambda: _plain_weights(arrays)}


@judged
def check_network_agent(choose_action, weights, *, seeds=range(10), target=BETTER_THAN_LEANING,
                        exercise: str = "Exercise 4") -> None:
    """The network with these weights must average ``target`` (150 unless set) over the seeded games."""
    __tracebackhide__ = True
    run_check("network.Agent", {"seeds": list(seeds), "target": target},
              _network(choose_action, weights, exercise), exercise)


@judged
def check_network_solved(choose_action, weights, *, seeds=range(10), exercise: str = "Exercise 4") -> None:
    """CartPole counts as solved at an average of 475 or more over the seeded games."""
    __tracebackhide__ = True
    run_check("network.Solved", {"seeds": list(seeds)}, _network(choose_action, weights, exercise), exercise)
