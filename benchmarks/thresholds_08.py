"""Lesson 08 (Mountain Car with Q-learning): how reliably the reference agent reaches the flag.

For each agent seed, the reference MountainCarAgent trains the way the lesson's training cell does
(50 games at a time until it reaches the flag in all 20 practice games, seeds 100-119; after 800
games without passing, a new agent with the seed + 1000, then + 2000), then plays the judge's
greedy games (the table's best action, ties to the first) on the visible test seeds (0-9), the
hidden ones (4000-4009) and fresh ones (9000 on), counted against the test's bar and one game
lower. Then the wrong answers the issue names, through the real checkers: a Q update that looks
ahead from the flag, and a table read at the wrong box (position and velocity swapped).

    python benchmarks/grading_thresholds.py --lesson 08 --seeds 100

The last measurements are in benchmarks/README.md, "Lesson 08".
"""

from __future__ import annotations

import contextlib
import io
import time

import numpy as np

import helpers
from helpers.checks import CheckFailed
from helpers.checks.mountaincar_q import NEEDED, check_car_update, check_trained_agent
from judge.lessons.mountaincar_q import play, row_of

from solutions import reference_answers

LESSON = "08-mountain-car-q-learning"
PRACTICE, ROUND, ROUNDS, ATTEMPTS = range(100, 120), 50, 16, 3


def train_like_the_lesson(agent_class, env, seed: int):
    """The training cell's loop: an agent with ``seed``, and a new one (seed + 1000, + 2000) if it is
    stuck after ROUNDS rounds. Returns the last agent and the number of games played in all."""
    games = 0
    for attempt in range(ATTEMPTS):
        agent = agent_class(seed=seed + 1000 * attempt)
        for training_round in range(1, ROUNDS + 1):
            helpers.train(env, agent, games=ROUND, seed=training_round, progress=False)
            games += ROUND
            with helpers.greedy(agent):
                passed = bool(np.all(helpers.evaluate(env, agent, seeds=PRACTICE) > -200))
            if passed:
                return agent, games
    return agent, games


def reached(agent, seeds) -> tuple[np.ndarray, np.ndarray]:
    """The judge's greedy games (check_trained_agent): the table's best action, ties to the first.

    Returns (reached the flag, score) for each seed.
    """
    q, boxes, actions = np.asarray(agent.q, dtype=float), agent.boxes, agent.actions
    games = [play(lambda observation: actions[int(np.argmax(q[row_of(observation, boxes)]))], seed) for seed in seeds]
    return np.array([flag for flag, _, _ in games]), np.array([-steps for _, steps, _ in games], dtype=float)


def judged(agent, agent_class, seeds) -> str:
    """What the real checker says about this agent on these seeds."""
    try:
        with contextlib.redirect_stdout(io.StringIO()) as said:
            check_trained_agent(agent, agent_class, seeds=seeds)
        return "passes: " + said.getvalue().strip()
    except CheckFailed as error:
        return f"fails: {error}"


def measure(seeds: int = 10, games: int = 100, first_seed: int = 0) -> None:
    answers = reference_answers(LESSON)
    agent_class = answers["MountainCarAgent"]
    env = helpers.make("MountainCar-v0")
    sets = {"visible 0-9": range(10), "hidden 4000-4009": range(4000, 4010),
            f"fresh 9000+{games}": range(9000, 9000 + games)}
    limits = (NEEDED, NEEDED - 1)  # the test's bar, and one game lower for comparison
    print(f"Lesson 08: reference MountainCarAgent, agent seeds {first_seed}-{first_seed + seeds - 1}, trained as the "
          f"lesson's cell does ({ROUND * ROUNDS} games at most, then a new agent, {ATTEMPTS} agents at most); "
          "games played as the judge plays them; a test "
          f"passes with {NEEDED} of 10 reaching the flag")
    print(f"{'seed':>4} {'games':>5} {'train s':>7} {'visible':>8} {'hidden':>7} {'fresh: reached':>15} "
          f"{'fresh mean':>10} " + " ".join(f"{f'blocks >= {n}':>11}" for n in limits))
    failures = {(name, n): 0 for name in ("visible", "hidden") for n in limits}
    missed_blocks, all_blocks = dict.fromkeys(limits, 0), 0
    means, trained, times = [], [], []
    for seed in range(first_seed, first_seed + seeds):
        started = time.perf_counter()
        agent, played = train_like_the_lesson(agent_class, env, seed)
        times.append(time.perf_counter() - started)
        trained.append(played)
        results = {name: reached(agent, s) for name, s in sets.items()}
        visible, hidden, fresh = (int(np.sum(flags)) for flags, _ in results.values())
        fresh_flags, fresh_scores = results[f"fresh 9000+{games}"]
        blocks = [int(np.sum(fresh_flags[i:i + 10])) for i in range(0, games, 10)]
        for n in limits:
            failures["visible", n] += visible < n
            failures["hidden", n] += hidden < n
            missed_blocks[n] += sum(b < n for b in blocks)
        all_blocks += len(blocks)
        means.append(float(np.mean(fresh_scores)))
        print(f"{seed:4d} {played:5d} {times[-1]:7.1f} {visible:5d}/10 {hidden:4d}/10 {fresh:9d}/{games} "
              f"{means[-1]:10.1f} " + " ".join(f"{sum(b >= n for b in blocks):8d}/{len(blocks)}" for n in limits),
              flush=True)
    print(f"training: median {np.median(trained):.0f} games ({np.median(times):.1f} s), at most {max(trained)} games "
          f"({max(times):.1f} s); {sum(g > ROUND * ROUNDS for g in trained)} of {seeds} started again with a new "
          f"agent, {sum(g > 2 * ROUND * ROUNDS for g in trained)} twice")
    print(f"fresh average score over the {seeds} agents: {np.mean(means):.1f}")
    for n in limits:
        print(f"needing {n} of 10: a correct answer fails the visible test for {failures['visible', n]} of {seeds} "
              f"agent seeds, the hidden test for {failures['hidden', n]} of {seeds}; blocks of 10 fresh games "
              f"missed: {missed_blocks[n]} of {all_blocks} ({missed_blocks[n] / max(all_blocks, 1):.1%})")

    # The wrong answers the issue names, through the real checkers.
    wrong = {}

    # A Q update that looks ahead from a terminal state (the flag): driving does not catch it (the
    # flag's row stays at 0, which only looks optimistic); the update check does.
    class LooksAheadAtTheFlag(agent_class):
        def train(self, experience):
            super().train(experience._replace(terminated=False))

    def looks_ahead(q, experience, learning_rate, discount):
        state, action, next_state, reward, terminated = experience
        q[state, action] += learning_rate * (reward + discount * np.max(q[next_state]) - q[state, action])

    # A table indexed by the wrong box: train writes the right rows, get_action reads the row with
    # position and velocity swapped.
    to_box, low, high, epsilon_greedy = (answers[name] for name in ("to_box", "LOW", "HIGH", "epsilon_greedy"))

    class ReadsTheWrongBox(agent_class):
        def get_action(self, observation):
            position_box = to_box(observation[0], low[0], high[0], self.boxes)
            velocity_box = to_box(observation[1], low[1], high[1], self.boxes)
            row = velocity_box * self.boxes + position_box  # should be position_box * boxes + velocity_box
            return self.actions[epsilon_greedy(self.q[row], self.epsilon, self.rng)]

    for name, wrong_class in (("looks ahead from the flag", LooksAheadAtTheFlag),
                              ("reads the table at the wrong box", ReadsTheWrongBox)):
        agent, played = train_like_the_lesson(wrong_class, env, first_seed)
        wrong[name] = (played, judged(agent, wrong_class, range(4000, 4010)))
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            check_car_update(looks_ahead, seed=2718, cases=30)
        update = "passes (not caught!)"
    except CheckFailed as error:
        update = f"fails: {error}"
    print("\nWrong answers (agent seed {}), the hidden test of the trained agent:".format(first_seed))
    for name, (played, verdict) in wrong.items():
        print(f"  {name} ({played} games): {verdict}")
    print(f"  looks ahead from the flag, check_car_update (hidden cases): {update}")


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--games", type=int, default=100)
    parser.add_argument("--first-seed", type=int, default=0)
    arguments = parser.parse_args()
    measure(arguments.seeds, arguments.games, arguments.first_seed)
