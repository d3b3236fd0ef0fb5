"""Measure the grading thresholds of the lessons, with the seeds the tests use and with others.

Run from the repository root:  python benchmarks/grading_thresholds.py [--seeds 300]

CartPole (lesson 03): the average score of the reference agents on the visible seeds, the hidden
seeds and fresh ones, against the two tiers (150, and 475 = solved). Q-learning (lesson 07): how
many agent seeds fail to reach the goal after N training games with the grading settings, so the
budget of GRADING_GAMES has a visible margin; then what the explorer's settings do (lesson 07,
Exercise 5), measured as the explorer trains: 500 games, from the lesson's slider values.

Every later lesson measures its own thresholds in ``benchmarks/thresholds_NN.py`` (NN = its
number): a module with ``measure(seeds, games)`` that prints its table. They run after the
three above, in lesson order; ``--lesson 05`` runs one of them alone.
"""

from __future__ import annotations

import argparse
import copy
import importlib
import time
from pathlib import Path

import numpy as np

import helpers
from helpers.checks.cartpole import BETTER_THAN_LEANING, SOLVED
from helpers.checks.qlearning import GRADING_GAMES, GRADING_SETTINGS
from helpers.widgets import squares_that_reach_goal, squares_with_a_favourite

from solutions import reference_answers


def cartpole(fresh_games: int) -> None:
    answers = reference_answers("03-cartpole-logic")
    env = helpers.make("CartPole-v1")
    seed_sets = {"visible 0-9": range(10), "hidden 1000-1029": range(1000, 1030),
                 "hidden 2000-2029": range(2000, 2030), f"fresh 5000+{fresh_games}": range(5000, 5000 + fresh_games)}
    agents = {
        "leaning (reference)": answers["LeaningAgent"](env),
        "better (reference)": answers["BetterAgent"](env),
        # Rules a student may find from the lesson's idea (the speed matters as well as the angle):
        "angular velocity only": lambda s: int(s[3] > 0),
        "angle + 0.05 x velocity": lambda s: int(s[2] + 0.05 * s[3] > 0),
        "angle + 1.0 x velocity": lambda s: int(s[2] + s[3] > 0),
        "velocity, angle when slow": lambda s: int(s[3] > 0) if abs(s[3]) > 0.1 else int(s[2] > 0),
    }
    print(f"CartPole-v1: average score (tiers: {BETTER_THAN_LEANING} for 3 points, {SOLVED} for 2 more)")
    print(f"{'agent':26s}" + "".join(f"{name:>20s}" for name in seed_sets))
    for name, agent in agents.items():
        means = [helpers.evaluate(env, agent, seeds).mean() for seeds in seed_sets.values()]
        print(f"{name:26s}" + "".join(f"{m:20.1f}" for m in means))


def q_learning(seeds: int) -> None:
    answers = reference_answers("07-q-learning")
    env = helpers.make("FrozenLake-v1", is_slippery=False)
    checkpoints = [200, 300, 400, 500, 600, 800, GRADING_GAMES]
    failures = dict.fromkeys(checkpoints, 0)
    started = time.perf_counter()
    for seed in range(seeds):
        agent = answers["QLearningAgent"](**GRADING_SETTINGS, seed=seed)
        played = 0
        for games in checkpoints:
            helpers.train(env, agent, games - played, seed=seed if played == 0 else None, progress=False)
            played = games
            probe = copy.deepcopy(agent)  # a greedy game must not change the agent that trains on
            with helpers.greedy(probe):
                failures[games] += helpers.run_episode(env, probe, seed=0).total_reward != 1.0
    seconds = time.perf_counter() - started
    print(f"\nFrozenLake 4x4 (not slippery), reference QLearningAgent, settings {GRADING_SETTINGS}")
    print(f"agent seeds 0-{seeds - 1}; greedy game misses the goal after N training games:")
    for games, count in failures.items():
        marker = "  <- grading budget" if games == GRADING_GAMES else ""
        print(f"  N = {games:5d}: {count:4d} of {seeds} seeds ({count / seeds:6.1%}){marker}")
    print(f"training time: {seconds / seeds * 1000:.0f} ms per seed for {GRADING_GAMES} games")


# Lesson 07, Exercise 5 and the explorer's "things to try": one slider moved from the start values.
EXPLORER_GAMES = 500
EXPLORER_RUNS = {
    "start values (decay 0.99)": {},
    "epsilon decay 0.8": {"epsilon_decay": 0.8},
    "epsilon decay 0.9": {"epsilon_decay": 0.9},
    "epsilon decay 0.999": {"epsilon_decay": 0.999},
    "epsilon 0 (never random)": {"epsilon": 0.0},
    "discount 0": {"discount": 0.0},
    "learning rate 0": {"learning_rate": 0.0},
}


def exploration(seeds: int) -> None:
    answers = reference_answers("07-q-learning")
    env = helpers.make("FrozenLake-v1", is_slippery=False)
    print(f"\nExplorer runs: {EXPLORER_GAMES} games, agent seeds 0-{seeds - 1} (the explorer itself uses seed 0)")
    print(f"{'settings':28s}{'greedy reaches goal':>21s}{'squares (of 11) that reach it':>31s}"
          f"{'last 50 games avg':>19s}{'squares with an arrow':>23s}")
    for name, change in EXPLORER_RUNS.items():
        reached, squares, recent, valued = 0, [], [], []
        for seed in range(seeds):
            agent = answers["QLearningAgent"](**change, seed=seed)
            scores = helpers.train(env, agent, EXPLORER_GAMES, seed=seed, progress=False)
            with helpers.greedy(copy.deepcopy(agent)) as probe:
                reached += helpers.run_episode(env, probe, seed=0).total_reward == 1.0
            squares.append(sum(squares_that_reach_goal(env, agent).values()))
            recent.append(np.mean(scores[-50:]))
            valued.append(squares_with_a_favourite(env, agent.q)[0])
        print(f"{name:28s}{reached:>14d} of {seeds:<4d}{np.mean(squares):>20.1f} "
              f"(min {min(squares):2d}, max {max(squares):2d}){np.mean(recent):>19.2f}{np.mean(valued):>16.1f} "
              f"(min {min(valued):2d})", flush=True)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=300, help="agent seeds for Q-learning (default 300)")
    parser.add_argument("--games", type=int, default=100, help="fresh CartPole games (default 100)")
    parser.add_argument("--explorer-seeds", type=int, default=20, help="agent seeds per explorer setting (default 20)")
    parser.add_argument("--lesson", help="run only this lesson's thresholds (03, 07, or the NN of a thresholds_NN.py)")
    options = parser.parse_args()
    if options.lesson in (None, "03"):
        cartpole(options.games)
    if options.lesson in (None, "07"):
        q_learning(options.seeds)
        exploration(options.explorer_seeds)
    for path in sorted(Path(__file__).parent.glob("thresholds_*.py")):
        if options.lesson in (None, path.stem.removeprefix("thresholds_")):
            print(f"\n== {path.stem} ==", flush=True)
            importlib.import_module(path.stem).measure(seeds=options.seeds, games=options.games)
