"""Lesson 12 (Lunar Lander): the pilot's tiers and how reliably the trained Q-learning agent passes.

Part 1, the pilots: the reference Pilot, the random pilot, Gymnasium's heuristic and named wrong
pilots, on the visible seeds (0-9), the hidden ones of each tier (1000-1019, 2000-2019, 3000-3019)
and 100 fresh ones (7000-7099), against the tiers -120, 0 and 200.

Part 2, the Q-learning agent: for each agent seed the reference LanderAgent trains as the lesson's
training cell does (200 games, the first seeded 0; then 20 practice games on seeds 100-119, and a new
agent, seed + 1000, then + 2000, while the practice median is below PRACTICE_BAR), then plays
greedily on the visible test seeds (0-19), the hidden ones (5000-5019) and fresh ones (9000 on).
The test needs a median game score of TRAINED_TARGET or more on each set. Then the wrong answers
that train: an update that looks ahead from a terminal state, and a table indexed by the wrong box
(next_state's row).

    python benchmarks/grading_thresholds.py --lesson 12 --seeds 100 --games 20

The last measurements are in benchmarks/README.md, "Lesson 12", and in the lesson's marking notes.
"""

from __future__ import annotations

import time

import numpy as np

import helpers
from helpers.checks.lunar import BETTER_THAN_RANDOM, POSITIVE, SOLVED, TRAINED_TARGET

from solutions import reference_answers

LESSON = "12-lunar-lander"
GAMES = 200  # the training cell's games
PRACTICE = range(100, 120)  # the training cell's practice games
PRACTICE_BAR = -50  # the practice median below which the training cell starts a new agent
AGENTS = 3  # the most agents the training cell trains
PILOT_SETS = {"visible 0-9": range(10), "tier 1 hidden 1000-1019": range(1000, 1020),
              "tier 2 hidden 2000-2019": range(2000, 2020), "tier 3 hidden 3000-3019": range(3000, 3020),
              "fresh 7000-7099": range(7000, 7100)}


def ignores_the_angle(state):
    """Brakes when it falls fast, never turns: it tips over."""
    return 2 if state[3] < -0.1 - 0.5 * state[1] else 0


def upright_only(state):
    """Keeps upright and brakes, but does not aim for the pad or slow down near the ground."""
    if state[6] or state[7]:
        return 0
    tilt = state[4] + 0.5 * state[5]
    if tilt > 0.1:
        return 3
    if tilt < -0.1:
        return 1
    return 2 if state[3] < -0.3 else 0


def pilots(answers, env) -> None:
    from gymnasium.envs.box2d.lunar_lander import heuristic

    rng = np.random.default_rng(0)
    pilot = answers["Pilot"](env)
    players = {"reference Pilot": pilot.get_action, "random": lambda s: int(rng.integers(4)),
               "heuristic": lambda s: heuristic(env.unwrapped, s), "ignores the angle": ignores_the_angle,
               "upright only": upright_only}
    print(f"Lesson 12 pilots; tiers {BETTER_THAN_RANDOM}, above {POSITIVE}, {SOLVED}")
    print(f"{'pilot':18s}" + "".join(f"{name:>25s}" for name in PILOT_SETS))
    for name, player in players.items():
        means = [helpers.evaluate(env, player, seeds=seeds).mean() for seeds in PILOT_SETS.values()]
        print(f"{name:18s}" + "".join(f"{m:25.1f}" for m in means), flush=True)


def greedy_scores(env, agent, seeds) -> np.ndarray:
    with helpers.greedy(agent):
        return helpers.evaluate(env, agent, seeds=seeds)


def train_like_the_lesson(agent_class, env, seed: int):
    """The training cell: a new agent (seed + 1000, + 2000) while one fails its practice exam, AGENTS at
    most. Returns the last agent and the number of games played in all."""
    for attempt in range(AGENTS):
        agent = agent_class(seed=seed + 1000 * attempt)
        helpers.train(env, agent, games=GAMES, seed=0, progress=False)
        if np.median(greedy_scores(env, agent, PRACTICE)) >= PRACTICE_BAR:
            break
    return agent, GAMES * (attempt + 1)


def agents(answers, env, seeds: int, games: int, first_seed: int = 0) -> None:
    agent_class = answers["LanderAgent"]
    sets = {"visible": range(20), "hidden": range(5000, 5020)}
    print(f"Lesson 12 Q-learning: reference LanderAgent ({answers['ROWS']} rows), {GAMES} training games, "
          f"a new agent while the practice median is below {PRACTICE_BAR} ({AGENTS} at most), agent seeds "
          f"{first_seed}-{first_seed + seeds - 1}; a test passes with a greedy median of {TRAINED_TARGET}")
    print(f"{'seed':>4} {'train s':>7} {'agents':>6} {'practice':>8}   median (mean): {'visible':>14} "
          f"{'hidden':>14} {'fresh':>14}")
    rows, tries = [], []
    for seed in range(first_seed, first_seed + seeds):
        started = time.perf_counter()
        agent, games_played = train_like_the_lesson(agent_class, env, seed)
        seconds = time.perf_counter() - started
        trained, practice = games_played // GAMES, np.median(greedy_scores(env, agent, PRACTICE))
        tries.append(trained)
        fresh = range(9000 + games * seed, 9000 + games * (seed + 1))
        played = [greedy_scores(env, agent, s) for s in (*sets.values(), fresh)]
        rows.append([float(np.median(p)) for p in played])
        shown = "".join(f"{np.median(p):7.1f} ({p.mean():6.1f})" for p in played)
        print(f"{seed:4d} {seconds:7.1f} {trained:6d} {practice:8.1f}                {shown}", flush=True)
    rows = np.array(rows)
    for column, name in enumerate(("visible", "hidden", f"fresh ({games} games each)")):
        values = rows[:, column]
        print(f"{name} medians: mean {values.mean():.1f}, min {values.min():.1f}, 5th percentile "
              f"{np.percentile(values, 5):.1f}; agent seeds below {TRAINED_TARGET}: "
              f"{int(np.sum(values < TRAINED_TARGET))} of {len(values)}")
    print(f"agents trained: {sum(tries)} for {len(tries)} seeds ({sum(t > 1 for t in tries)} seeds needed more "
          f"than one, {sum(t == AGENTS for t in tries)} needed {AGENTS})")
    either = int(np.sum((rows[:, 0] < TRAINED_TARGET) | (rows[:, 1] < TRAINED_TARGET)))
    print(f"a correct answer fails the visible or the hidden test for {either} of {len(rows)} agent seeds")


def wrong_agents(answers, env, seeds: int = 3) -> None:
    agent_class, state_of, q_update = answers["LanderAgent"], answers["state_of"], answers["q_update"]

    class LooksAheadFromTheEnd(agent_class):
        def train(self, experience):
            super().train(experience._replace(terminated=False))

    class WrongBox(agent_class):
        def train(self, experience):
            observation, action, next_observation, reward, terminated = experience
            row = state_of(next_observation)  # the wrong box: where it landed, not where it was
            q_update(self.q, helpers.Experience(row, action, row, reward, terminated), self.learning_rate,
                     self.discount)

    for name, cls in (("looks ahead from a terminal state", LooksAheadFromTheEnd),
                      ("table indexed by the wrong box", WrongBox)):
        means = []
        for seed in range(seeds):
            agent = cls(seed=seed)
            helpers.train(env, agent, games=GAMES, seed=0, progress=False)
            means.append((greedy_scores(env, agent, range(20)).mean(),
                          greedy_scores(env, agent, range(5000, 5020)).mean()))
        shown = ", ".join(f"{v:.0f}/{h:.0f}" for v, h in means)
        print(f"{name} (agent seeds 0-{seeds - 1}, visible/hidden averages): {shown}", flush=True)


def measure(seeds: int = 10, games: int = 20, first_seed: int = 0, parts: str = "pilots,agents,wrong") -> None:
    answers = reference_answers(LESSON)
    env = helpers.make("LunarLander-v3")
    if "pilots" in parts:
        pilots(answers, env)
    if "agents" in parts:
        agents(answers, env, seeds, games, first_seed)
    if "wrong" in parts:
        wrong_agents(answers, env)


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--games", type=int, default=20)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--parts", default="pilots,agents,wrong")
    arguments = parser.parse_args()
    measure(arguments.seeds, arguments.games, arguments.first_seed, arguments.parts)
