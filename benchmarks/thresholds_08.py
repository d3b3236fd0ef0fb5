"""Lesson 08 (Mountain Car with Q-learning): how reliably the reference agent reaches the flag.

For each agent seed, the reference MountainCarAgent trains the way the lesson's training cell does
(50 games at a time until it reaches the flag in all 20 practice games, seeds 100-119, at most 800
games), then plays greedily on the visible test seeds (0-9), the hidden ones (4000-4009) and fresh
ones (9000 on). The test needs 9 of 10 on each set. Then the wrong answers that train: a table read
with position and velocity swapped in get_action only, and an update that looks ahead from the flag.

    python benchmarks/grading_thresholds.py --lesson 08 --seeds 20 --games 100

Measured on 2026-12-16, 2 cores shared with several other test runs (load average 12 to 14):

    seed games train s  visible  hidden  fresh: reached fresh mean  fresh 10-blocks >= 9
       0   150   117.5    10/10   10/10       100/100     -187.8             10/10
       1   300   331.7    10/10   10/10       100/100     -145.6             10/10
       2   250   204.3    10/10   10/10       100/100     -129.1             10/10
       3   400   225.5    10/10   10/10       100/100     -138.7             10/10
       4   150    50.8    10/10    9/10        92/100     -141.7              8/10
       5   200    56.1    10/10   10/10       100/100     -126.1             10/10
       6    50    15.3    10/10    9/10        99/100     -145.6             10/10
       7   300   116.1    10/10   10/10       100/100     -124.3             10/10
       8   250    40.4    10/10   10/10       100/100     -132.6             10/10
       9   300    77.1    10/10   10/10       100/100     -132.2             10/10

Fresh average over the 10 agents: -140.4 (the goal was -150 or better; seed 0, the notebook's own
agent, reaches -187.8). Training time depends mostly on the load: the solution notebook's training
cell (seed 0, 150 games) took 33 s in a run beside two other processes.
"""

from __future__ import annotations

import time

import numpy as np

import helpers
from helpers.checks.mountaincar_q import NEEDED

from solutions import reference_answers

LESSON = "08-mountain-car-q-learning"
PRACTICE, ROUND, ROUNDS = range(100, 120), 50, 16


def train_like_the_lesson(agent, env) -> int:
    """The training cell's loop; returns the number of games played."""
    games = 0
    for training_round in range(1, ROUNDS + 1):
        helpers.train(env, agent, games=ROUND, seed=training_round, progress=False)
        games += ROUND
        with helpers.greedy(agent):
            if np.all(helpers.evaluate(env, agent, seeds=PRACTICE) > -200):
                break
    return games


def reached(env, agent, seeds) -> np.ndarray:
    with helpers.greedy(agent):
        return helpers.evaluate(env, agent, seeds=seeds)


def measure(seeds: int = 10, games: int = 100, first_seed: int = 0) -> None:
    answers = reference_answers(LESSON)
    agent_class, q_update = answers["MountainCarAgent"], answers["q_update"]
    env = helpers.make("MountainCar-v0")
    sets = {"visible 0-9": range(10), "hidden 4000-4009": range(4000, 4010),
            f"fresh 9000+{games}": range(9000, 9000 + games)}
    print(f"Lesson 08: reference MountainCarAgent, agent seeds {first_seed}-{first_seed + seeds - 1}; "
          f"a test passes with {NEEDED} of 10 reaching the flag")
    print(f"{'seed':>4} {'games':>5} {'train s':>7} {'visible':>8} {'hidden':>7} {'fresh: reached':>15} "
          f"{'fresh mean':>10} {'fresh 10-blocks >= 9':>21}")
    failures = {"visible": 0, "hidden": 0}
    means, missed_blocks, all_blocks = [], 0, 0
    for seed in range(first_seed, first_seed + seeds):
        agent = agent_class(seed=seed)
        started = time.perf_counter()
        played = train_like_the_lesson(agent, env)
        seconds = time.perf_counter() - started
        scores = {name: reached(env, agent, s) for name, s in sets.items()}
        visible, hidden, fresh = (int(np.sum(v > -200)) for v in scores.values())
        blocks = [int(np.sum(scores[f"fresh 9000+{games}"][i:i + 10] > -200)) >= NEEDED for i in range(0, games, 10)]
        failures["visible"] += visible < NEEDED
        failures["hidden"] += hidden < NEEDED
        missed_blocks += len(blocks) - sum(blocks)
        all_blocks += len(blocks)
        means.append(float(np.mean(scores[f"fresh 9000+{games}"])))
        print(f"{seed:4d} {played:5d} {seconds:7.1f} {visible:5d}/10 {hidden:4d}/10 {fresh:9d}/{games} "
              f"{means[-1]:10.1f} {sum(blocks):14d}/{len(blocks)}", flush=True)
    print(f"agent seeds failing the visible test: {failures['visible']} of {seeds}, the hidden test: "
          f"{failures['hidden']} of {seeds}; fresh average score over the agents {np.mean(means):.1f}")
    print(f"blocks of 10 fresh games with fewer than {NEEDED} flags (a correct answer failing a test like the "
          f"hidden one): {missed_blocks} of {all_blocks} ({missed_blocks / max(all_blocks, 1):.1%})")

    # A table indexed by the wrong box: train writes the right rows, get_action reads the row with
    # position and velocity swapped. It trains as long as the lesson's loop allows, then drives.
    to_box, low, high, epsilon_greedy = (answers[name] for name in ("to_box", "LOW", "HIGH", "epsilon_greedy"))

    class ReadsTheWrongBox(agent_class):
        def get_action(self, observation):
            position_box = to_box(observation[0], low[0], high[0], self.boxes)
            velocity_box = to_box(observation[1], low[1], high[1], self.boxes)
            row = velocity_box * self.boxes + position_box  # should be position_box * boxes + velocity_box
            return self.actions[epsilon_greedy(self.q[row], self.epsilon, self.rng)]

    wrong_box = ReadsTheWrongBox(seed=first_seed)
    played = train_like_the_lesson(wrong_box, env)
    print(f"reads the table at the wrong box (agent seed {first_seed}, {played} games): visible "
          f"{int(np.sum(reached(env, wrong_box, range(10)) > -200))}/10, hidden "
          f"{int(np.sum(reached(env, wrong_box, range(4000, 4010)) > -200))}/10 (fails the test: it needs {NEEDED})")

    # A wrong answer that still learns: an update that looks ahead from the flag. Driving does not
    # catch it (the flag's row stays at 0, which only looks optimistic); the update check does.
    class LooksAheadAtTheFlag(agent_class):
        def train(self, experience):
            super().train(experience._replace(terminated=False))

    wrong = LooksAheadAtTheFlag(seed=first_seed)
    played = train_like_the_lesson(wrong, env)
    print(f"looks ahead from the flag (agent seed {first_seed}, {played} games): visible "
          f"{int(np.sum(reached(env, wrong, range(10)) > -200))}/10, hidden "
          f"{int(np.sum(reached(env, wrong, range(4000, 4010)) > -200))}/10 (caught by check_car_update instead)")


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--games", type=int, default=100)
    parser.add_argument("--first-seed", type=int, default=0)
    arguments = parser.parse_args()
    measure(arguments.seeds, arguments.games, arguments.first_seed)
