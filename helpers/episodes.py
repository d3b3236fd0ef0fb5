"""Play, train and evaluate agents that follow the course's agent protocol.

An agent is any object with these methods (the last two only for agents that learn)::

    get_action(state)       -> the action to take in this state
    train(experience)       -> learn from one step (an Experience, below)
    reduce_greediness()     -> called once at the end of every game

A plain function ``policy(state) -> action`` works too wherever an agent does not learn.

>>> import helpers
>>> env = helpers.make("CartPole-v1")
>>> always_right = lambda state: 1
>>> result = run_episode(env, always_right, seed=0)
>>> result.steps, result.terminated
(8, True)
"""

from __future__ import annotations

import contextlib
import sys
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, NamedTuple

import gymnasium as gym
import numpy as np
from tqdm import tqdm


class Experience(NamedTuple):
    """One step of play, in the order the course unpacks it.

    ``terminated`` is True only when the game really ended (the pole fell, the goal was reached).
    When a game is cut short by its time limit, ``terminated`` is False: the next state still
    has a future, so Q-learning should keep looking ahead from it.
    """

    state: Any
    action: Any
    next_state: Any
    reward: float
    terminated: bool


@dataclass
class EpisodeResult:
    """What happened in one game."""

    total_reward: float
    steps: int
    terminated: bool
    truncated: bool
    info: dict = field(default_factory=dict, repr=False)


def _chooser(agent) -> Callable[[Any], Any]:
    if hasattr(agent, "get_action"):
        return agent.get_action
    if callable(agent):
        return agent
    raise TypeError(
        f"{agent!r} is not an agent: give an object with a get_action(state) method, "
        "or a function that takes a state and returns an action."
    )


def run_episode(
    env: gym.Env,
    agent,
    *,
    seed: int | None = None,
    learn: bool = False,
    max_steps: int | None = None,
    on_step: Callable[[gym.Env], None] | None = None,
) -> EpisodeResult:
    """Play one game of ``env`` with ``agent`` and return what happened.

    Args:
        seed: starts the game (and ``env.action_space.sample()``) the same way every time.
        learn: call ``agent.train(experience)`` after every step.
        max_steps: stop after this many steps even if the game has not ended.
        on_step: called with the env after the reset and after every step (used to record frames).
    """
    choose = _chooser(agent)
    if learn and not hasattr(agent, "train"):
        raise TypeError(f"{type(agent).__name__} has no train(experience) method, so it cannot learn.")
    state, info = env.reset(seed=seed)
    if seed is not None:
        env.action_space.seed(seed)
    if on_step is not None:
        on_step(env)
    total, steps, terminated, truncated = 0.0, 0, False, False
    teach = agent.train if learn else None
    limit = max_steps if max_steps is not None else float("inf")
    while not (terminated or truncated) and steps < limit:
        action = choose(state)
        next_state, reward, terminated, truncated, info = env.step(action)
        reward = float(reward)
        if teach is not None:
            teach(Experience(state, action, next_state, reward, bool(terminated)))
        if on_step is not None:
            on_step(env)
        total += reward
        steps += 1
        state = next_state
    return EpisodeResult(total, steps, bool(terminated), bool(truncated), info)


def train(
    env: gym.Env,
    agent,
    games: int,
    *,
    seed: int | None = None,
    progress: bool = True,
    on_game: Callable[[int, float], None] | None = None,
) -> list[float]:
    """Let ``agent`` learn by playing ``games`` games; return the score of each game.

    After every step the agent gets an :class:`Experience`; after every game,
    ``agent.reduce_greediness()``. Only the first game is seeded (the environment's random
    numbers carry on from there), so the same agent, seed and settings train the same way.
    The progress bar writes to stdout, never stderr, so it is safe inside graded cells.

    Args:
        on_game: called as ``on_game(game_index, score)`` after every game (live plots use it).
    """
    if not hasattr(agent, "train") or not hasattr(agent, "reduce_greediness"):
        raise TypeError(
            f"{type(agent).__name__} cannot learn: an agent needs a train(experience) method "
            "and a reduce_greediness() method."
        )
    if games < 1:
        raise ValueError(f"games must be at least 1, not {games}.")
    scores = []
    bar = tqdm(total=games, desc="Training", unit="game", file=sys.stdout, disable=not progress,
               mininterval=0.5, leave=True)
    with bar:
        for game in range(games):
            # a game's score is the sum of its rewards, which run_episode adds up already
            # (Gymnasium's RecordEpisodeStatistics would add them a second time, in a wrapper on every step)
            score = run_episode(env, agent, seed=seed if game == 0 else None, learn=True).total_reward
            scores.append(score)
            agent.reduce_greediness()
            if on_game is not None:
                on_game(game, score)
            bar.update(1)
            if game % 10 == 9 or game == games - 1:
                bar.set_postfix(last_10_avg=f"{sum(scores[-10:]) / len(scores[-10:]):.1f}", refresh=False)
    return scores


def evaluate(env: gym.Env, agent, seeds: Iterable[int], *, max_steps: int | None = None) -> np.ndarray:
    """Play one game per seed without learning; return the score of each game.

    The same agent and the same seeds give the same scores, so grades are reproducible.
    Wrap an epsilon-greedy agent in :func:`greedy` to test what it learned rather than its luck.
    """
    seeds = list(seeds)
    if not seeds:
        raise ValueError("evaluate needs at least one seed, for example seeds=range(10).")
    return np.array([run_episode(env, agent, seed=int(s), max_steps=max_steps).total_reward for s in seeds])


@contextlib.contextmanager
def greedy(agent):
    """Inside this block the agent's ``epsilon`` is 0: it always takes its best-known action.

    >>> class A: epsilon = 0.5
    >>> a = A()
    >>> with greedy(a):
    ...     a.epsilon
    0
    >>> a.epsilon
    0.5
    """
    if not hasattr(agent, "epsilon"):
        raise AttributeError(f"{type(agent).__name__} has no epsilon attribute to switch off.")
    saved = agent.epsilon
    agent.epsilon = 0
    try:
        yield agent
    finally:
        agent.epsilon = saved
