"""The judge's own games: Gymnasium's classic-control games without their checking wrappers.

The judge checks every action itself (:class:`judge.agents.Actions`) before a game gets it, so
Gymnasium's wrappers would only check it again; without them a game is several times faster.
Also what the CartPole lessons share: its actions, playing many games side by side, and the check
of an average score.
"""

from __future__ import annotations

from gymnasium.spaces import Box, Discrete

from helpers.checks.cartpole import BETTER_THAN_LEANING, SOLVED
from judge.agents import Actions
from judge.toolkit import Fail, Task

MOUNTAIN_CAR_STEPS = 200  # MountainCar-v0's steps per game
CARTPOLE_ACTIONS = Actions(Discrete(2), {0: "push left", 1: "push right"})
MOUNTAIN_CAR_ACTIONS = Actions(Discrete(3), {0: "accelerate left", 1: "don't accelerate", 2: "accelerate right"})


def _bools(action) -> str | None:
    if type(action) is list and len(action) == 1 and type(action[0]) is bool:
        return f"your agent returned {action!r}, a list holding True/False, but this game wants a decimal number."
    return None


CONTINUOUS_CAR_ACTIONS = Actions(Box(-1.0, 1.0, shape=(1,)), other=_bools,
                                 wants="a list of 1 decimal number between -1.0 and 1.0, such as [0.25]")


class Game:
    """A game with a time limit of ``limit`` steps, played the Gymnasium way (``reset``, ``step``)."""

    def __init__(self, env, limit: int):
        self.env, self.limit, self.steps = env, limit, 0

    def reset(self, *, seed=None, options=None):
        self.steps = 0
        return self.env.reset(seed=seed, options=options)

    def step(self, action):
        state, reward, terminated, truncated, info = self.env.step(action)
        self.steps += 1
        return state, reward, terminated, truncated or self.steps >= self.limit, info


def cartpole() -> Game:
    from gymnasium.envs.classic_control.cartpole import CartPoleEnv

    return Game(CartPoleEnv(), 500)  # CartPole-v1's time limit


def mountain_car(continuous: bool = False, limit: int = MOUNTAIN_CAR_STEPS) -> Game:
    """MountainCar-v0 (200 steps a game), or MountainCarContinuous-v0 with the given limit."""
    if continuous:
        from gymnasium.envs.classic_control.continuous_mountain_car import Continuous_MountainCarEnv as Env
    else:
        from gymnasium.envs.classic_control.mountain_car import MountainCarEnv as Env
    return Game(Env(), limit)


def play_side_by_side(choose, seeds) -> list[float]:
    """One CartPole game per seed, played all at once; the total reward of each.

    ``choose(asked)`` gets ``[(game number, state), ...]`` for the games still going and returns
    their actions in that order: one question to the student's kernel a step for all the games,
    instead of one a step for each (the checks are several times faster that way).
    """
    games = [cartpole() for _ in seeds]
    states = [game.reset(seed=int(seed))[0] for game, seed in zip(games, seeds)]
    totals = [0.0] * len(games)
    going = list(range(len(games)))
    while going:
        actions = choose([(number, states[number]) for number in going])
        still = []
        for number, action in zip(going, actions):
            states[number], reward, terminated, truncated, _ = games[number].step(action)
            totals[number] += float(reward)
            if not (terminated or truncated):
                still.append(number)
        going = still
    return totals


class CartPoleAverage(Task):
    """The average score of the games on the test cell's seeds, played side by side, reaches ``target``
    (or the test cell's ``target``, if that is more: a test may ask for more, never for less).

    A lesson gives :meth:`player` (the ``choose`` of :func:`play_side_by_side`), ``too_low`` and
    ``praise`` (with ``{mean}``, ``{games}``, ``{worst}``, ``{best}`` and ``{target}``), and may add
    words to a score that is too low with :meth:`also`.
    """

    target = 0
    too_low = praise = ""

    def player(self, student, seeds):
        raise NotImplementedError

    def also(self, student) -> str:
        return ""

    def run(self, student):
        seeds = [int(s) for s in self.params.get("seeds", range(10))]
        if not seeds:
            raise Fail("This check needs at least one seed.")
        scores = play_side_by_side(self.player(student, seeds), seeds)
        asked = self.params.get("target")
        facts = dict(mean=sum(scores) / len(scores), games=len(scores), worst=min(scores), best=max(scores),
                     target=max(asked if type(asked) in (int, float) else 0, self.target))
        if facts["mean"] < facts["target"]:
            raise Fail(self.too_low.format(**facts) + self.also(student))
        return self.praise.format(**facts)


__all__ = ["BETTER_THAN_LEANING", "CARTPOLE_ACTIONS", "CONTINUOUS_CAR_ACTIONS", "CartPoleAverage", "Game",
           "MOUNTAIN_CAR_ACTIONS", "MOUNTAIN_CAR_STEPS", "SOLVED", "cartpole", "mountain_car", "play_side_by_side"]
