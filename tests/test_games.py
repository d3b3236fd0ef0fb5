"""The judge's own games (judge.games): the same games as Gymnasium's, with the time limits of the course."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from judge.games import CONTINUOUS_CAR_ACTIONS, cartpole, mountain_car


def test_cartpole_plays_like_gymnasiums_cartpole():
    ours, theirs = cartpole(), gym.make("CartPole-v1")
    state, _ = ours.reset(seed=3)
    their_state, _ = theirs.reset(seed=3)
    assert np.array_equal(state, their_state)
    for action in [0, 1] * 20:
        step, their_step = ours.step(action), theirs.step(action)
        assert np.array_equal(step[0], their_step[0]) and step[1:4] == their_step[1:4]
        if step[2]:
            break


def test_a_game_stops_at_its_time_limit():
    game = mountain_car(limit=5)
    game.reset(seed=0)
    ends = [game.step(1)[3] for _ in range(5)]
    assert ends == [False] * 4 + [True] and game.steps == 5
    game.reset(seed=0)
    assert game.steps == 0


def test_the_continuous_car_names_a_true_false_push():
    assert CONTINUOUS_CAR_ACTIONS.problem([True]) == (
        "your agent returned [True], a list holding True/False, but this game wants a decimal number.")
    assert CONTINUOUS_CAR_ACTIONS.problem(np.array([0.5], dtype=np.float32)) is None
