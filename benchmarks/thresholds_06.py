"""Lesson 06 (Mountain Car): how the graded agents and the box function fare on the grading seeds.

Run from the repository root:  python benchmarks/grading_thresholds.py --lesson 06 [--games 100]

1. The swinging agent must reach the flag in every game (200 steps at most). For the reference
   agent from solutions/, the other ways students write the same idea, and the usual wrong ideas:
   how many games reach the flag, and the fewest, average and most steps, on the visible seeds
   (0-9), the hidden ones (1000-1019) and fresh ones (5000 on, never graded).
2. The random-agent checks: how often the reference agents pass them in repeated runs (each run
   draws new random actions), and how often wrong ones do.
3. The box function: the reference on the exact and random cases, and which mistakes are caught.
"""

from __future__ import annotations

import math
import random
import time

import numpy as np

from judge.games import mountain_car
from judge.session import LocalStudent, judge_session
from judge.lessons.mountaincar import (
    EXACT_CASES,
    ONE_BOX,
    RandomContinuous,
    RandomDiscrete,
    ToBox,
    random_cases,
    right_boxes,
)
from solutions import reference_answers

LESSON = "06-mountain-car"


def _steps(rule, seed) -> int | None:
    game = mountain_car()
    state, over, reached = game.reset(seed=int(seed))[0], False, False
    while not over:
        state, _, reached, truncated, _ = game.step(rule(state))
        over = reached or truncated
    return game.steps if reached else None


def swinging(fresh: int) -> None:
    answers = reference_answers(LESSON)
    reference = answers["SwingAgent"](None).get_action
    agents = {
        "SwingAgent (reference)": reference,
        "velocity > 0, else left": lambda s: 2 if s[1] > 0 else 0,
        "velocity, 1 when still": lambda s: 2 if s[1] > 0 else 0 if s[1] < 0 else 1,
        "velocity > 0, else 1": lambda s: 2 if s[1] > 0 else 1,
        "by position (< -0.5)": lambda s: 2 if s[0] < -0.5 else 0,
        "always accelerate right": lambda s: 2,
        "against the motion": lambda s: 0 if s[1] > 0 else 2,
    }
    seed_sets = {"visible 0-9": range(10), "hidden 1000-1019": range(1000, 1020),
                 f"fresh 5000+{fresh}": range(5000, 5000 + fresh)}
    print("1. MountainCar-v0, reach the flag within 200 steps in every game "
          "(games reached / games; fewest, mean, most steps)")
    print(f"{'agent':26s}" + "".join(f"{name:>34s}" for name in seed_sets))
    for name, rule in agents.items():
        cells = []
        for seeds in seed_sets.values():
            steps = [_steps(rule, seed) for seed in seeds]
            done = [s for s in steps if s is not None]
            spread = f"{min(done)}, {np.mean(done):.0f}, {max(done)}" if done else "-"
            cells.append(f"{len(done)}/{len(steps)} ({spread})")
        print(f"{name:26s}" + "".join(f"{cell:>34s}" for cell in cells), flush=True)


def _verdicts(task_class, agent_class, runs: int, **params) -> str:
    verdicts = []
    for _ in range(runs):
        reply = judge_session(task_class(**params), LocalStudent({"agent_class": agent_class}), "Exercise")
        verdicts.append(reply["verdict"])
    return f"{verdicts.count('pass')}/{runs} pass"


def random_checks(runs: int) -> None:
    answers = reference_answers(LESSON)

    def agent(policy):
        class Agent:
            def __init__(self, env):
                self.env = env

            def get_action(self, state):
                return policy(self, state)

        return Agent

    rows = [
        ("RandomDiscrete", RandomDiscrete, "RandomAgent (reference)", answers["RandomAgent"], {"seeds": [0, 1]}),
        ("RandomDiscrete", RandomDiscrete, "random.randint(0, 2)", agent(lambda s, st: random.randint(0, 2)),
         {"seeds": [100, 101, 102]}),
        ("RandomDiscrete", RandomDiscrete, "always 2", agent(lambda s, st: 2), {"seeds": [0, 1]}),
        ("RandomDiscrete", RandomDiscrete, "0 or 2 only", agent(lambda s, st: random.choice([0, 2])),
         {"seeds": [0, 1]}),
        ("RandomContinuous", RandomContinuous, "ContinuousRandomAgent (reference)", answers["ContinuousRandomAgent"],
         {"seeds": [0]}),
        ("RandomContinuous", RandomContinuous, "[random.uniform(-1, 1)]",
         agent(lambda s, st: [random.uniform(-1, 1)]), {"seeds": [100, 101]}),
        ("RandomContinuous", RandomContinuous, "normal(0, 0.5), clipped",
         agent(lambda s, st: np.clip(np.random.normal(0, 0.5, size=1), -1, 1)), {"seeds": [0]}),
        ("RandomContinuous", RandomContinuous, "bare random.uniform(-1, 1)",
         agent(lambda s, st: random.uniform(-1, 1)), {"seeds": [0]}),
        ("RandomContinuous", RandomContinuous, "[random.uniform(-2, 2)]",
         agent(lambda s, st: [random.uniform(-2, 2)]), {"seeds": [0]}),
        ("RandomContinuous", RandomContinuous, "[random.choice([-1, 1])]",
         agent(lambda s, st: [random.choice([-1.0, 1.0])]), {"seeds": [0]}),
    ]
    print(f"\n2. Random-agent checks, {runs} runs each (new random actions every run)")
    for task_name, task_class, name, cls, params in rows:
        started = time.perf_counter()
        result = _verdicts(task_class, cls, runs, **params)
        print(f"  {task_name:17s} {name:36s} {result:>12s}   {(time.perf_counter() - started) / runs:.2f} s per check",
              flush=True)


def boxes() -> None:
    answers = reference_answers(LESSON)
    to_box = answers["to_box"]
    cases = list(EXACT_CASES) + ONE_BOX + [c for seed in range(50) for c in random_cases(seed)]
    wrong = sum(to_box(*c) not in right_boxes(*c) for c in cases)
    edges = sum(len(right_boxes(*c)) > 1 for c in cases)
    print(f"\n3. to_box: the reference is wrong on {wrong} of {len(cases)} cases (exact + 50 seeds of random ones); "
          f"{edges} random cases sit on an edge whose arithmetic is inexact, where either neighbour counts")
    mistakes = {
        "reference": to_box,
        "multiplies first, int()": lambda v, lo, hi, n: min(max(int((v - lo) * n / (hi - lo)), 0), n - 1),
        "no clipping": lambda v, lo, hi, n: math.floor((v - lo) / ((hi - lo) / n)),
        "top value off by one": lambda v, lo, hi, n: min(max(math.floor((v - lo) / ((hi - lo) / n)), 0), n),
        "width (high - low) / (boxes - 1)":
            lambda v, lo, hi, n: min(max(math.floor((v - lo) / ((hi - lo) / (n - 1))), 0), n - 1),
        "round() not floor": lambda v, lo, hi, n: min(max(round((v - lo) / ((hi - lo) / n)), 0), n - 1),
        "boxes from 1": lambda v, lo, hi, n: min(max(math.floor((v - lo) / ((hi - lo) / n)), 0), n - 1) + 1,
    }
    for name, function in mistakes.items():
        for seed in (0, 2026):
            reply = judge_session(ToBox(seed=seed), LocalStudent({"to_box": function}), "Exercise 4")
            print(f"  {name:34s} seed {seed:4d}: {reply['verdict']:5s} {reply['message'][:110]}")


def measure(seeds: int, games: int) -> None:
    swinging(games)
    random_checks(runs=max(3, min(seeds // 30, 20)))
    boxes()


if __name__ == "__main__":
    measure(seeds=300, games=100)
