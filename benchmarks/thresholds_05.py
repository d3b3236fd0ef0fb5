"""Lesson 05's grading thresholds: the hill-climbed network against the 150 and 475 tiers.

Run from the repository root: ``python benchmarks/grading_thresholds.py --lesson 05 --seeds 100``
(``--seeds`` is the number of hill-climbing runs with other random seeds, ``--games`` the number
of fresh games each network plays).

It trains the lesson's reference answer exactly as the notebook does (start weights from seed 0,
hill climbing with seed 1, noise 1, up to 100 rounds, 20 training games with seeds 100-119) and
scores it on the visible seeds (0-9), the hidden ones (1000-1019 and 2000-2019) and fresh ones.
Then the same training with other seeds (start seed s, climbing seed s + 1) shows how often a
correct answer misses a tier, and the usual wrong answer, a network whose weights from the
angular velocity are held at 0 (every 5th run: it climbs all 100 rounds), shows that it fails. A
tier fails on a low average or when the judge's probe (judge/lessons/network.py) finds
that the network's choice never changes with the angular velocity. Last: what copying gives.

The last measurements are in benchmarks/README.md, "Lesson 05".
"""

from __future__ import annotations

import ast
import time

import nbformat
import numpy as np

import helpers
from helpers.checks.cartpole import BETTER_THAN_LEANING, SOLVED
from judge.lessons.network import PROBE_STATES, angular_velocity_probe
from helpers.network import record_games

from solutions import REPO, reference_answers

LESSON = "05-cartpole-neural-network"
SEED_SETS = {"visible 0-9": range(10), "hidden 1000-1019": range(1000, 1020), "hidden 2000-2019": range(2000, 2020)}


def lesson_answers() -> dict:
    """The reference answers, plus the functions and constants the lesson's own cells define."""
    answers = reference_answers(LESSON)
    notebook = nbformat.read(REPO / "solutions" / LESSON / f"{LESSON}.ipynb", as_version=4)
    for cell in notebook.cells:
        if cell.cell_type != "code" or cell.metadata.get("nbgrader", {}).get("solution"):
            continue
        tree = ast.parse(cell.source)
        kept = [node for node in tree.body if isinstance(node, ast.FunctionDef)
                or (isinstance(node, ast.Assign)
                    and all(isinstance(t, ast.Name) and t.id.isupper() for t in node.targets))]
        exec(compile(ast.Module(body=kept, type_ignores=[]), f"{LESSON}: definitions", "exec"), answers)
    return answers


def _blind(hill_climb):
    """Hill climbing whose networks never see the angular velocity (column 3 held at 0)."""

    def climb(score, weights, noise, rounds, rng, goal=500):
        def blind_score(candidate):
            candidate["hidden"][:, 3] = 0.0
            return score(candidate)

        start = {name: value.copy() for name, value in weights.items()}
        start["hidden"][:, 3] = 0.0
        best = hill_climb(blind_score, start, noise, rounds, rng, goal)
        best["hidden"][:, 3] = 0.0
        return best

    return climb


def _train(answers, climb, start_seed, climb_seed, noise=1.0, rounds=100):
    weights = answers["random_weights"](np.random.default_rng(start_seed))
    return climb(answers["average_score"], weights, noise, rounds, np.random.default_rng(climb_seed))


def _probe(choose, weights) -> tuple[int, int]:
    """The judge's angular-velocity probe on the seeds the tiers use: (fewest states that change, most)."""
    def act(state):
        return choose(weights, np.asarray(state, dtype=np.float32))

    changes = [angular_velocity_probe(act, seed)[0] for seed in (0, 1000, 2000)]
    return min(changes), max(changes)


def measure(seeds: int = 100, games: int = 100) -> None:
    answers = lesson_answers()
    env, choose = answers["env"], answers["choose_action"]
    fresh = range(5000, 5000 + games)
    sets = {**SEED_SETS, f"fresh 5000+{games}": fresh}

    def scores(weights):
        return [helpers.evaluate(env, lambda s: choose(weights, s), seeds).mean() for seeds in sets.values()]

    started = time.perf_counter()
    reference = _train(answers, answers["hill_climb"], 0, 1)
    seconds = time.perf_counter() - started
    print(f"CartPole-v1, network 4-8-1 trained by hill climbing (tiers {BETTER_THAN_LEANING} and {SOLVED})")
    print(f"{'network':34s}" + "".join(f"{name:>19s}" for name in sets) + "   probe: states that change (of "
          f"{PROBE_STATES})")
    print(f"{'reference (seeds 0, 1)':34s}" + "".join(f"{m:19.1f}" for m in scores(reference))
          + "   {}-{}".format(*_probe(choose, reference)))
    print(f"  training time of the reference: {seconds:.1f} s")
    blind = _train(answers, _blind(answers["hill_climb"]), 0, 1)
    print(f"{'angular velocity weights at 0':34s}" + "".join(f"{m:19.1f}" for m in scores(blind))
          + "   {}-{}".format(*_probe(choose, blind)))

    # A tier fails when the network misses its average on the visible or the hidden seeds, or when
    # the judge's probe finds that its choice never changes with the angular velocity.
    misses = {name: {"150 by score": 0, "475 by score": 0, "probe": 0, "150": 0, "475": 0}
              for name in ("correct", "blind")}
    fewest_changes = {"correct": PROBE_STATES, "blind": 0}
    most_changes = {"correct": 0, "blind": 0}
    times = []
    blind_runs = 0
    for run in range(1, seeds + 1):
        # The blind network every 5th run only: it climbs all 100 rounds, and the probe catches every one.
        wrong = (("blind", _blind(answers["hill_climb"])),) if run % 5 == 1 else ()
        blind_runs += bool(wrong)
        for name, climb in (("correct", answers["hill_climb"]), *wrong):
            started = time.perf_counter()
            weights = _train(answers, climb, 10 * run, 10 * run + 1)
            if name == "correct":
                times.append(time.perf_counter() - started)
            hidden = [helpers.evaluate(env, lambda s: choose(weights, s), SEED_SETS[k]).mean()
                      for k in ("visible 0-9", "hidden 1000-1019", "hidden 2000-2019")]
            low, high = _probe(choose, weights)
            fewest_changes[name] = min(fewest_changes[name], low)
            most_changes[name] = max(most_changes[name], high)
            count = misses[name]
            count["150 by score"] += min(hidden[0], hidden[1]) < BETTER_THAN_LEANING
            count["475 by score"] += min(hidden[0], hidden[2]) < SOLVED
            count["probe"] += low == 0
            count["150"] += min(hidden[0], hidden[1]) < BETTER_THAN_LEANING or low == 0
            count["475"] += min(hidden[0], hidden[2]) < SOLVED or low == 0
        if run % 10 == 0 or run == seeds:
            print(f"  after {run} runs (start seeds 10-{10 * run}):", flush=True)
            for name, runs in (("correct", run), ("blind", blind_runs)):
                c = misses[name]
                print(f"    {name:8s} ({runs} runs) fails 150 in {c['150']:3d} ({c['150'] / runs:6.1%}), 475 in "
                      f"{c['475']:3d} ({c['475'] / runs:6.1%}); by its score alone 150: {c['150 by score']}, 475: "
                      f"{c['475 by score']}; caught by the probe: {c['probe']} (states that change: "
                      f"{fewest_changes[name]} to {most_changes[name]} of {PROBE_STATES})", flush=True)
            print(f"    training of the correct answer: median {np.median(times):.1f} s, max {max(times):.1f} s",
                  flush=True)

    states, actions = record_games(env, answers["leaning_teacher"], seeds=range(20))
    print("\nCopying the leaning teacher (20 recorded games, 300 epochs from the start weights):")
    for rate in (0.05, 0.3, 1.0, 3.0, 10.0):
        weights = answers["copy_teacher"](answers["random_weights"](np.random.default_rng(0)), states, actions,
                                          rate, 300)
        average = helpers.evaluate(env, lambda s: choose(weights, s), fresh).mean()
        print(f"  learning rate {rate:5}: agrees {answers['accuracy'](weights, states, actions):.1%}, "
              f"average {average:.1f} over {games} fresh games")
    teacher = helpers.evaluate(env, answers["leaning_teacher"], fresh).mean()
    print(f"  the teacher itself: average {teacher:.1f}")
