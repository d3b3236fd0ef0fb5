"""Lesson 12's saved longer run: the reference LanderAgent trained for far more games than the lesson can.

It trains one agent (seed 0, the lesson's boxes and settings) for GAMES games, 250 at a time, and
after every 250 games plays 20 greedy test games (seeds 6000-6019). It writes the learning curve
(the average of every WINDOW games) and the test averages to solutions/12-lunar-lander/long_run.json,
which the lesson plots. The lesson's release copies the file to notebooks/12-lunar-lander/.

    python benchmarks/lunar_long_run.py --games 1000   # the saved run: several minutes of one core
    python benchmarks/lunar_long_run.py --games 500 --output /tmp/long_run.json
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import numpy as np

import helpers

from solutions import REPO, reference_answers

LESSON = "12-lunar-lander"
WINDOW, ROUND, TESTS = 50, 250, range(6000, 6020)


def long_run(games: int, seed: int = 0) -> dict:
    answers = reference_answers(LESSON)
    env = helpers.make("LunarLander-v3")
    agent = answers["LanderAgent"](seed=seed)
    scores, tested_after, greedy_average = [], [], []
    started = time.perf_counter()
    while len(scores) < games:
        scores += helpers.train(env, agent, games=min(ROUND, games - len(scores)),
                                seed=len(scores), progress=False)
        with helpers.greedy(agent):
            greedy_average.append(round(float(helpers.evaluate(env, agent, seeds=TESTS).mean()), 1))
        tested_after.append(len(scores))
        print(f"after {len(scores)} games: last {WINDOW} average {np.mean(scores[-WINDOW:]):.1f}, greedy test "
              f"{greedy_average[-1]:.1f} ({time.perf_counter() - started:.0f} s)", flush=True)
    random_rng = np.random.default_rng(0)
    random_average = float(helpers.evaluate(env, lambda state: int(random_rng.integers(4)), seeds=TESTS).mean())
    blocks = [scores[i:i + WINDOW] for i in range(0, len(scores), WINDOW)]
    return {
        "agent": f"LanderAgent (seed {seed}, {answers['ROWS']} rows)",
        "games": len(scores), "window": WINDOW,
        "game": [min(i + WINDOW, len(scores)) for i in range(0, len(scores), WINDOW)],
        "average": [round(float(np.mean(b)), 1) for b in blocks],
        "tested_after": tested_after, "greedy_average": greedy_average, "test_seeds": f"{TESTS.start}-{TESTS.stop - 1}",
        "random_average": round(random_average, 1),
        "made_by": "benchmarks/lunar_long_run.py",
        "seconds": round(time.perf_counter() - started), "python": platform.python_version(),
    }


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--games", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--output", type=Path, default=REPO / "solutions" / LESSON / "long_run.json")
    options = parser.parse_args()
    record = long_run(options.games, options.seed)
    options.output.write_text(json.dumps(record, indent=1) + "\n")
    print(f"wrote {options.output}")
