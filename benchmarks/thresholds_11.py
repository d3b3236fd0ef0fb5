"""Lesson 11 (tic-tac-toe, tweak and retrain): the thresholds of Exercise 2's check, and what wrong answers get.

Run from the repository root:  python benchmarks/grading_thresholds.py --lesson 11 [--seeds 100] [--games 20]

1. The three numbers the check compares with a threshold, for the lesson's reference answer
   (``run_experiment`` and the pasted ``TicTacToeAgent`` from the solution notebook), one agent
   seed at a time (``--seeds`` of them, from 1000 on; never the check's own seeds):
   - the share of training games won with epsilon 1 that never shrinks (300 games); the check
     fails above RANDOM_TRAINING_WINS;
   - the test wins of an agent with learning_rate 0 (1000 games); the check fails above
     RANDOM_TEST_WINS, on the average of two seeds;
   - the test wins of the setting that learns minus the one that cannot, on the average of two
     seeds, as the check pairs them; the check fails below MARGIN;
   - the test wins of an agent with learning_rate 0 trained and tested moving second (100 games),
     and of the same agent tested as X by mistake; the check fails above RANDOM_O_TEST_WINS, on the
     average of two seeds.
2. The whole check, exactly as graded, on ``--games`` check seeds besides the visible (0) and the
   hidden (2031) one: how many fail.
3. Named wrong answers through the whole check: the verdict and the start of the message.
"""

from __future__ import annotations

import time

import numpy as np

import helpers
from judge.session import LocalStudent, judge_session
from judge.lessons.tictactoe_experiments import (ALWAYS_RANDOM, CANNOT_LEARN, LEARNING_GAMES, LEARNS, MARGIN,
                                                        RANDOM_O_TEST_WINS, RANDOM_TEST_WINS, RANDOM_TRAINING_WINS,
                                                        SETTINGS_GAMES, RunExperiment)
from helpers.checks.tictactoe_experiments import experiment_adapters
from helpers.experiments import outcome_shares
from solutions import reference_answers

LESSON = "11-tic-tac-toe-tweak-and-retrain"


def _check(run_experiment, seed: int) -> dict:
    return judge_session(RunExperiment(seed=seed, games=100), LocalStudent(experiment_adapters(run_experiment)),
                         "Exercise 2")


def measure(seeds: int = 100, games: int = 20) -> None:
    answers = reference_answers(LESSON)
    run_experiment, agent_class = answers["run_experiment"], answers["TicTacToeAgent"]
    print(f"Lesson 11, Exercise 2: the reference run_experiment, agent seeds 1000-{999 + seeds}")
    started = time.time()
    wild = np.array([np.mean(np.array(run_experiment(ALWAYS_RANDOM, [s], SETTINGS_GAMES)[0]["scores"]) == 20)
                     for s in range(1000, 1000 + seeds)])
    stuck = np.array([run_experiment(CANNOT_LEARN, [s], LEARNING_GAMES)[0]["win"] for s in range(1000, 1000 + seeds)])
    learns = np.array([run_experiment(LEARNS, [s], LEARNING_GAMES)[0]["win"] for s in range(1000, 1000 + seeds)])
    as_o = np.array([run_experiment(CANNOT_LEARN, [s], 100, first_player="opponent")[0]["win"]
                     for s in range(1000, 1000 + seeds)])
    pairs = (learns[0::2] + learns[1::2]) / 2 - (stuck[0::2] + stuck[1::2]) / 2
    stuck_pairs = (stuck[0::2] + stuck[1::2]) / 2
    print(f"  ({time.time() - started:.0f} s)")
    print(f"  epsilon 1 throughout, training wins ({SETTINGS_GAMES} games): mean {wild.mean():.1%}, "
          f"sd {wild.std():.1%}, highest {wild.max():.1%}; threshold {RANDOM_TRAINING_WINS:.0%}, "
          f"above it: {np.sum(wild > RANDOM_TRAINING_WINS)}/{seeds}")
    print(f"  learning_rate 0, test wins ({LEARNING_GAMES} games): mean {stuck.mean():.1%}, highest {stuck.max():.1%}; "
          f"pairs highest {stuck_pairs.max():.1%}; threshold {RANDOM_TEST_WINS:.0%}, pairs above it: "
          f"{np.sum(stuck_pairs > RANDOM_TEST_WINS)}/{len(pairs)}")
    print(f"  learns, test wins ({LEARNING_GAMES} games): mean {learns.mean():.1%}, lowest {learns.min():.1%}")
    print(f"  learns minus cannot learn, pairs of seeds: mean {pairs.mean():.1%}, lowest {pairs.min():.1%}; "
          f"margin {MARGIN:.0%}, pairs below it: {np.sum(pairs < MARGIN)}/{len(pairs)}")

    def experiment(settings, seeds, n, opponent="random", first_player="agent", *, make=None, test=None,
                   game=None, test_side=None, test_against="random"):
        results = []
        for seed in seeds:
            agent = make(settings, seed) if make else agent_class(**settings, seed=seed)
            against = agent if opponent == "itself" else opponent
            env = game(opponent, first_player) if game else helpers.make("TicTacToe-v0", opponent=against,
                                                                         first_player=first_player)
            scores = helpers.train(env, agent, games=n, seed=seed, progress=False)
            tested = test(settings, seed) if test else agent
            against = opponent if test_against == "same" and opponent in ("random", "perfect") else "random"
            shares = outcome_shares(tested, seed=seed, opponent=against, first_player=test_side or first_player)
            results.append({**shares, "scores": scores})
        return results

    as_x = np.array([experiment(CANNOT_LEARN, [s], 100, first_player="opponent", test_side="agent")[0]["win"]
                     for s in range(1000, 1000 + seeds)])
    o_pairs, x_pairs = (as_o[0::2] + as_o[1::2]) / 2, (as_x[0::2] + as_x[1::2]) / 2
    print(f"  learning_rate 0 moving second, test wins (100 games): as O mean {as_o.mean():.1%}, sd {as_o.std():.1%}, "
          f"highest {as_o.max():.1%}, pairs highest {o_pairs.max():.1%}; tested as X by mistake: mean "
          f"{as_x.mean():.1%}, lowest {as_x.min():.1%}, pairs lowest {x_pairs.min():.1%}; threshold "
          f"{RANDOM_O_TEST_WINS:.0%}: right pairs above it {np.sum(o_pairs > RANDOM_O_TEST_WINS)}/{len(o_pairs)}, "
          f"wrong pairs not above it {np.sum(x_pairs <= RANDOM_O_TEST_WINS)}/{len(x_pairs)}")

    started = time.time()
    check_seeds = [0, 2031] + list(range(7000, 7000 + games))
    verdicts = [_check(run_experiment, seed)["verdict"] for seed in check_seeds]
    print(f"  the whole check on check seeds 0, 2031 and 7000-{6999 + games}: "
          f"{sum(v != 'pass' for v in verdicts)}/{len(verdicts)} fail ({time.time() - started:.0f} s)")

    def variant(**switches):
        return lambda settings, seeds, n, opponent="random", first_player="agent": experiment(
            settings, seeds, n, opponent, first_player, **switches)

    wrong = {
        "the agent made with seed 0 every time": variant(make=lambda settings, seed: agent_class(**settings, seed=0)),
        "the lesson's defaults, not the settings": variant(make=lambda settings, seed: agent_class(seed=seed)),
        "tests a new agent": variant(test=lambda settings, seed: agent_class(**settings, seed=seed)),
        "always against the random player": variant(game=lambda opponent, first: helpers.make("TicTacToe-v0")),
        "trains as O, tests as X": variant(test_side="agent"),
        "tests against the training opponent": variant(test_against="same"),
    }
    for name, answer in wrong.items():
        reply = _check(answer, 0)
        print(f"  {name:40} {reply['verdict']:5} {reply['message'][:110]}...")
