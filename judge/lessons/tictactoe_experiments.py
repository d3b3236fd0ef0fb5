"""Lesson 11's check as the judge runs it: the student's ``run_experiment`` on the judge's settings and seeds.

The settings, seeds and what the results must show are here; the student's kernel is only asked to
run its ``run_experiment`` (through :mod:`helpers.checks.tictactoe_experiments`) and hands back
plain data: one dict per seed with the test shares ``win``, ``draw``, ``loss`` and the training
``scores``.
"""

from __future__ import annotations

import math

import numpy as np

from helpers.checks.wire import NOT_PLAIN
from judge.toolkit import Fail, Task

OUTCOMES = ("win", "draw", "loss")
GAME_SCORES = (20.0, 10.0, -20.0)

# Short runs: quick to train; enough games for two seeds (and two settings) to give other results.
QUICK = {"learning_rate": 0.5, "discount": 0.9, "epsilon": 0.5, "epsilon_decay": 0.95, "epsilon_min": 0.1}
# Always random moves (epsilon 1 that never shrinks) against never random ones (epsilon 0 throughout).
ALWAYS_RANDOM = {"learning_rate": 0.5, "discount": 0.9, "epsilon": 1.0, "epsilon_decay": 1.0, "epsilon_min": 1.0}
NEVER_RANDOM = {"learning_rate": 0.5, "discount": 0.9, "epsilon": 0.0, "epsilon_decay": 1.0, "epsilon_min": 0.0}
SETTINGS_GAMES = 300
# A setting that learns quickly, and the same with learning_rate 0 (its table never changes, so it
# tests like the random player).
LEARNS = {"learning_rate": 0.5, "discount": 0.9, "epsilon": 1.0, "epsilon_decay": 0.99, "epsilon_min": 0.05}
CANNOT_LEARN = {**LEARNS, "learning_rate": 0.0}
LEARNING_GAMES = 1000

# An answer that ignores its settings trains or tests like the random player; one that learns beats
# one that cannot by MARGIN. The figures behind each: benchmarks/README.md, "Lesson 11".
RANDOM_TRAINING_WINS = 0.70
RANDOM_TEST_WINS = 0.70
RANDOM_O_TEST_WINS = 0.45
MARGIN = 0.15

FIX_SEEDS = ("make the agent with the seed (TicTacToeAgent(**settings, seed=seed)), train with it "
             "(helpers.train(..., seed=seed)) and test with it (outcome_shares(agent, seed=seed, ...))")


def _brief(settings, keys=()) -> str:
    """The settings as a message shows them: only the ``keys`` that matter to it (or just the word)."""
    if not keys:
        return "settings"
    shown = ", ".join(f"{key!r}: {settings[key]!r}" for key in keys)
    return f"{{{shown}, ...}}"


def _crash_hint(options):
    """What a crash of ``run_experiment`` usually means, with these ``options``."""

    def hint(error) -> str:
        if "outcome_shares tests against" in error.message:
            return ("The test is always 200 games against the random player, whoever the agent trained against: "
                    "outcome_shares(agent, seed=seed, first_player=first_player), with no opponent.")
        if error.kind == "TypeError" and ("argument" in error.message or "positional" in error.message):
            return ("Keep the first line of the function as the exercise gives it: "
                    "def run_experiment(settings, seeds, games, opponent=\"random\", first_player=\"agent\").")
        if options.get("opponent") == "itself":
            return ('With opponent="itself" the agent plays against itself: make the training game with '
                    "opponent=agent (the agent you just made), not with the word \"itself\".")
        return ""

    return hint


def _call(student, settings, seeds, games, keys=(), **options):
    shown = ", ".join([_brief(settings, keys), f"seeds={seeds}", f"games={games}"]
                      + [f"{name}={value!r}" for name, value in options.items()])
    words = f"run_experiment({shown})"
    got = student.call("run_experiment", settings, seeds, games, **options, label=words, hint=_crash_hint(options))
    _check_kind(got, seeds, games, words)
    return got, words


def _is_number(value) -> bool:
    return type(value) in (int, float) and math.isfinite(value)


def _check_kind(results, seeds, games, words) -> None:
    if results is None:
        raise Fail(f"{words} gave back None. Did you forget `return results` at the end?")
    if not isinstance(results, list):
        kind = results[NOT_PLAIN] if isinstance(results, dict) and NOT_PLAIN in results else type(results).__name__
        raise Fail(f"{words} gave back a {kind}, but it should give a list with one entry per seed.")
    if len(results) != len(seeds):
        raise Fail(f"{words} gave {len(results)} entries for {len(seeds)} seeds: give one entry per seed, "
                   "in the order of the seeds (append one inside the loop over the seeds).")
    for number, result in enumerate(results):
        where = f"{words}: the entry for seed {seeds[number]}"
        _check_entry_keys(result, where)
        _check_shares([result[key] for key in OUTCOMES], where)
        _check_scores(result["scores"], games, where)


def _check_entry_keys(result, where) -> None:
    """One seed's entry is a dict with the three shares and the scores."""
    if not isinstance(result, dict) or NOT_PLAIN in result:
        raise Fail(f"{where} is not a dictionary. Each entry should be a dict like "
                   '{"win": 0.9, "draw": 0.06, "loss": 0.04, "scores": [...]}.')
    missing = [key for key in (*OUTCOMES, "scores") if key not in result]
    if missing:
        raise Fail(f"{where} has no {' and no '.join(repr(key) for key in missing)}. Each entry should be "
                   "{**outcome_shares(...), \"scores\": scores}: the three shares and the training scores.")


def _check_shares(shares, where) -> None:
    """The win, draw and loss shares of one seed's test games: numbers from 0 to 1 that add up to 1."""
    if not all(_is_number(share) for share in shares):
        raise Fail(f"{where} has win, draw and loss {shares}: each should be a number (a share of the test games).")
    if any(share < 0 or share > 1 for share in shares):
        raise Fail(f"{where} has win, draw and loss {shares}: a share is between 0 and 1 (0.9 means 90% of "
                   "the test games). Did you count games instead? outcome_shares gives the shares.")
    if not math.isclose(sum(shares), 1.0, abs_tol=1e-6):
        raise Fail(f"{where} has win, draw and loss {shares}, which add up to {sum(shares):.4g}: every test "
                   "game is a win, a draw or a loss, so the three shares must add up to 1.")


def _check_scores(scores, games, where) -> None:
    """One seed's training scores: the list helpers.train returns, one game score for each of ``games``."""
    if not isinstance(scores, list):
        raise Fail(f"{where} has scores that are not a list: give the list helpers.train returns.")
    if len(scores) != games:
        raise Fail(f"{where} has {len(scores)} training scores, but games={games}: train for the number of "
                   "games it is given (helpers.train(..., games=games)) and give the list it returns.")
    odd = next((s for s in scores if not _is_number(s) or float(s) not in GAME_SCORES), None)
    if odd is not None:
        raise Fail(f"{where} has a training score of {odd!r}, but a game scores 20 (a win), 10 (a draw) or "
                   "-20 (a loss): give the list of scores that helpers.train returns.")


def _training_wins(results) -> float:
    return float(np.mean([np.mean(np.array(r["scores"], dtype=float) == 20.0) for r in results]))


def _test(results, outcome) -> float:
    return float(np.mean([r[outcome] for r in results]))


def _same(a, b) -> bool:
    return a == b


def _differ(one, other, same_results: str = "", same_training: str = "") -> None:
    """Two runs' results that should differ (other seeds, settings, opponents): fail with ``same_results``
    when they are the same, and with ``same_training`` when their training scores are."""
    if same_results and _same(one, other):
        raise Fail(same_results)
    if same_training and _same(one["scores"], other["scores"]):
        raise Fail(same_training)


class RunExperiment(Task):
    """The student's ``run_experiment``: its kind of results, seeds, settings and opponents. Params: seed, games."""

    name = "tictactoe_experiments.RunExperiment"

    def run(self, student):
        games = int(self.params.get("games", 100))
        rng = np.random.default_rng(int(self.params.get("seed", 0)))
        a, b, c, d = (int(s) for s in rng.choice(1000, size=4, replace=False))

        def call(settings, seeds, n, keys=(), **options):
            return _call(student, dict(settings), list(seeds), n, keys, **options)

        epsilons = ("epsilon", "epsilon_decay", "epsilon_min")

        # The right kind of results; the same seeds give the same results; other seeds other results.
        first, words = call(QUICK, [a, b], games)
        again, _ = call(QUICK, [a, b], games)
        if not _same(first, again):
            raise Fail(f"{words} gave other results when it ran a second time. The same settings and seeds must "
                       f"give the same results: {FIX_SEEDS}, and use no other random numbers.")
        _differ(first[0], first[1],
                f"{words} gave exactly the same results for seed {a} and seed {b}. Use each seed: {FIX_SEEDS}.",
                f"{words} trained exactly the same way for seed {a} and seed {b} (the same training scores). "
                f"Use each seed: {FIX_SEEDS}.")
        twice, words_twice = call(QUICK, [b, b], games)
        if not _same(twice[0], first[1]):
            raise Fail(f"run_experiment must make a new agent for each seed: seed {b} gave different results "
                       f"depending on which seed ran before it (seeds=[{a}, {b}] and seeds=[{b}, {b}]), so the agent "
                       "from the earlier seed was reused. Make a new agent (and a new game) inside the loop over the "
                       "seeds: agent = TicTacToeAgent(**settings, seed=seed).")
        if not _same(twice[0], twice[1]):
            raise Fail(f"{words_twice} gave two different results for the same seed. Make a new agent for every "
                       "seed, inside the loop: one agent that keeps learning from seed to seed is not a new run.")

        # The settings are the ones given: the epsilon settings, and the learning rate.
        wild, words_wild = call(ALWAYS_RANDOM, [c], SETTINGS_GAMES, epsilons)
        tame, words_tame = call(NEVER_RANDOM, [c], SETTINGS_GAMES, epsilons)
        _differ(wild, tame,
                f"{words_wild} and {words_tame} gave exactly the same results, but one agent always moves at "
                "random and the other never does. Make the agent with the settings the function is given: "
                "TicTacToeAgent(**settings, seed=seed).")
        wild_wins = _training_wins(wild)
        if wild_wins > RANDOM_TRAINING_WINS:
            raise Fail(f"In {words_wild} epsilon stays 1, so every training move is random and the agent should win "
                       f"about 58% of its training games, like the random player; yours won {wild_wins:.0%}. Give "
                       "the agent all the settings it is given: TicTacToeAgent(**settings, seed=seed).")
        learns, words_learns = call(LEARNS, [c, d], LEARNING_GAMES, ("learning_rate",))
        stuck, words_stuck = call(CANNOT_LEARN, [c, d], LEARNING_GAMES, ("learning_rate",))
        stuck_wins, learned_wins = _test(stuck, "win"), _test(learns, "win")
        if stuck_wins > RANDOM_TEST_WINS:
            raise Fail(f"With learning_rate 0 the agent's table never changes, so it should test like the random "
                       f"player (about 58% wins), but {words_stuck} won {stuck_wins:.0%} of its test games on "
                       "average. Make the agent with the settings the function is given: "
                       "TicTacToeAgent(**settings, seed=seed).")
        if learned_wins < stuck_wins + MARGIN or _test(learns, "loss") >= _test(stuck, "loss"):
            raise Fail(f"A setting that learns should test clearly better than one that cannot learn (learning_rate "
                       f"0), but {words_learns} won {learned_wins:.0%} and lost {_test(learns, 'loss'):.0%} of its "
                       f"test games, and {words_stuck} won {stuck_wins:.0%} and lost {_test(stuck, 'loss'):.0%}. "
                       "Test the agent after helpers.train has trained it, against the random player "
                       "(outcome_shares(agent, seed=seed, first_player=first_player)), and give its shares as they "
                       "are (win, draw, loss).")

        # The opponent and who moves first are the ones given.
        perfect, words_perfect = call(QUICK, [a], games, opponent="perfect")
        if any(float(s) == 20.0 for s in perfect[0]["scores"]):
            raise Fail(f"In {words_perfect} the agent won training games, but the perfect player never loses: make "
                       "the training game with the opponent the function is given, "
                       "helpers.make(\"TicTacToe-v0\", opponent=opponent, first_player=first_player).")
        if perfect[0]["win"] == 0:
            raise Fail(f"In {words_perfect} the agent won none of its test games, as if the test were against the "
                       "perfect player. The test is always 200 games against the random player, whoever the agent "
                       "trained against: outcome_shares(agent, seed=seed, first_player=first_player), with no "
                       "opponent.")
        second, words_second = call(QUICK, [a], games, first_player="opponent")
        _differ(second[0], first[0],
                f"{words_second} gave the same results as with the agent moving first. Make the training game "
                "with first_player=first_player, and test with it too "
                "(outcome_shares(agent, seed=seed, first_player=first_player)).",
                f"{words_second} trained exactly as with the agent moving first (the same training scores), "
                "so the agent still played X in training. Make the training game with the side it is given: "
                "helpers.make(\"TicTacToe-v0\", opponent=opponent, first_player=first_player).")
        # Tested on the side it trained on: an agent that learns nothing plays like the random player,
        # who wins about 29% of its games as O and 58% as X.
        as_o, words_o = call(CANNOT_LEARN, [c, d], games, ("learning_rate",), first_player="opponent")
        o_wins = _test(as_o, "win")
        if o_wins > RANDOM_O_TEST_WINS:
            raise Fail(f"With learning_rate 0 the agent learns nothing and plays like the random player, so moving "
                       f"second (as O) it should win about 29% of its test games. In {words_o} it won {o_wins:.0%}, "
                       "about what the random player wins moving first (58%): the test was played as X. Test the "
                       "agent on the side it trained on: outcome_shares(agent, seed=seed, first_player=first_player).")
        itself, words_itself = call(QUICK, [a, b], games, opponent="itself")
        _differ(itself[0], first[0],
                f"{words_itself} gave the same results for seed {a} as against the random player. "
                "With opponent=\"itself\" the agent plays against itself: make the training game with "
                "opponent=agent.")
        _differ(itself[0], itself[1], same_training=(
                f"In {words_itself} seeds {a} and {b} trained exactly the same way. When the agent plays "
                "itself, every move of the game comes from the agent's own random numbers, so the agent must "
                "be made with the seed: TicTacToeAgent(**settings, seed=seed)."))
        return (f"run_experiment gives one result per seed, the same for the same seed and other ones for other "
                f"seeds, and follows its settings: learning_rate 0 tested {stuck_wins:.0%} wins, a setting that "
                f"learns {learned_wins:.0%} after {LEARNING_GAMES} games.")
