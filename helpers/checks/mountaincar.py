"""Checks for the Mountain Car lesson (06-mountain-car).

Each check is judged apart from your code (see :mod:`helpers.checks.client`): the judge plays the
games and asks your agent which action to take, or asks your function about cases whose answers
it knows. A wrong answer gets a message that names the mistake:

>>> class FullThrottle:
...     def __init__(self, env): self.env = env
...     def get_action(self, state): return 2
>>> check_random_agent(FullThrottle)  # doctest: +NORMALIZE_WHITESPACE
Traceback (most recent call last):
...
helpers.checks.CheckFailed: Your agent chose 2 (accelerate right) every time in 800 moves: a random agent
picks each of the 3 actions by chance.
"""

from __future__ import annotations

from helpers.checks.client import judged, run_agent_check, run_check

DISCRETE_ID = "MountainCar-v0"
CONTINUOUS_ID = "MountainCarContinuous-v0"


@judged
def check_random_agent(agent_class, *, seeds=range(2), exercise="Exercise 1") -> None:
    """MountainCar-v0: valid actions (0, 1 or 2), all three of them, chosen by chance."""
    __tracebackhide__ = True
    run_agent_check("mountaincar.RandomDiscrete", agent_class, {"seeds": list(seeds)}, exercise)


@judged
def check_continuous_random_agent(agent_class, *, seeds=range(1), exercise="Exercise 2") -> None:
    """MountainCarContinuous-v0: one decimal number from -1 to 1 in a list, spread out, chosen by chance."""
    __tracebackhide__ = True
    run_agent_check("mountaincar.RandomContinuous", agent_class, {"seeds": list(seeds)}, exercise)


@judged
def check_swing_agent(agent_class, *, seeds=range(10), exercise="Exercise 3") -> None:
    """MountainCar-v0: the car must reach the flag within 200 steps in every seeded game."""
    __tracebackhide__ = True
    run_agent_check("mountaincar.SwingAgent", agent_class, {"seeds": [int(s) for s in seeds]}, exercise)


@judged
def check_to_box(to_box, *, seed: int = 0, cases=(), exercise="Exercise 4") -> None:
    """``to_box(value, low, high, boxes)`` on exact cases (edges and values outside the range) and random ones.

    ``cases`` adds more ``(value, low, high, boxes)`` cases.
    """
    __tracebackhide__ = True
    run_check("mountaincar.ToBox", {"seed": int(seed), "cases": [[float(v), float(lo), float(hi), int(n)]
                                                                 for v, lo, hi, n in cases]},
              {"to_box": to_box}, exercise)
