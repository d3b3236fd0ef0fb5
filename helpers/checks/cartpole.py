"""Checks for the CartPole lessons (02-cartpole-random, 03-cartpole-logic).

Each check is judged apart from your code (see :mod:`helpers.checks.client`): the judge plays the
games and asks your agent which action to take, so what your agent does to its own game changes
nothing in the games it is scored on. A wrong agent gets a message that names the mistake:

>>> class AlwaysRight:
...     def __init__(self, env): self.env = env
...     def get_action(self, state): return 1
>>> check_leaning_agent(AlwaysRight)  # doctest: +NORMALIZE_WHITESPACE
Traceback (most recent call last):
...
helpers.checks.CheckFailed: When the pole leaned left (angle -0.05) your agent pushed right. Push the way the
pole leans, however little: the angle is state[2], and action 0 pushes left.
"""

from __future__ import annotations

from helpers.checks.client import judged, run_agent_check, run_check

ENV_ID = "CartPole-v1"
SOLVED = 475  # CartPole-v1's official "solved" average score
BETTER_THAN_LEANING = 150  # the pole-angle agent averages about 40


@judged
def check_random_agent(agent_class, *, seeds=range(3), exercise="Exercise 1") -> None:
    """The agent must return valid actions, both of them, chosen by chance (not by the state, not in turns)."""
    __tracebackhide__ = True
    run_agent_check("cartpole.RandomAgent", agent_class, {"seeds": list(seeds)}, exercise)


@judged
def check_play_game(play_game, *, seeds=(0, 1), rewards="cartpole", exercise="Exercise 2") -> None:
    """``play_game(env, agent, seed)`` must play one whole game and return its total reward.

    ``rewards="other"`` plays a game that pays other rewards than 1 per step.
    """
    __tracebackhide__ = True
    run_check("cartpole.PlayGame", {"seeds": list(seeds), "rewards": str(rewards)}, {"play_game": play_game}, exercise)


@judged
def check_leaning_agent(agent_class, *, angles=(0.05, -0.05, 0.15, -0.15), exercise="Exercise 1") -> None:
    """The agent must push the way the pole leans (at exactly 0 either push counts)."""
    __tracebackhide__ = True
    run_agent_check("cartpole.LeaningAgent", agent_class, {"angles": [float(a) for a in angles]}, exercise)


@judged
def check_better_agent(agent_class, *, seeds=range(10), target=BETTER_THAN_LEANING, exercise="Exercise 2") -> None:
    """The agent's average score over the seeded games must reach ``target``."""
    __tracebackhide__ = True
    run_agent_check("cartpole.BetterAgent", agent_class, {"seeds": list(seeds), "target": target}, exercise)


@judged
def check_solved(agent_class, *, seeds=range(10), exercise="Exercise 2") -> None:
    """CartPole counts as solved at an average of 475 or more over the seeded games."""
    __tracebackhide__ = True
    run_agent_check("cartpole.Solved", agent_class, {"seeds": list(seeds)}, exercise)
