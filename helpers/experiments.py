"""Experiments with tic-tac-toe players: test games, and the learning curves of several settings.

:func:`outcome_shares` plays new games against the random (or perfect) player and gives the share
of wins, draws and losses: the same measure for every player, so players can be compared.
:func:`format_shares` says them in words. :func:`plot_experiments` draws the training scores of
several experiments on one plot (the average over the seeds of each), and :func:`experiment_table`
sums up their test games.

An experiment's results are a list with one dict per seed, as the lesson's ``run_experiment``
gives: ``{"win": ..., "draw": ..., "loss": ..., "scores": [score of every training game]}``.

>>> from helpers.envs import perfect_policy
>>> outcome_shares(perfect_policy, games=100, seed=1)  # the perfect player, moving first
{'win': 0.99, 'draw': 0.01, 'loss': 0.0}
>>> lucky = [{"win": 0.6, "draw": 0.1, "loss": 0.3, "scores": [20, -20, 10, 20]}]
>>> print(experiment_table({"a guess": lucky}))
experiment  seeds  games   wins  draws  losses  (wins: lowest-highest seed)
a guess         1      4    60%    10%     30%  (60%-60%)
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from helpers.envs.tictactoe import FIRST_PLAYERS, OPPONENT_NAMES, TicTacToeEnv
from helpers.episodes import greedy, run_episode
from helpers.plots import Figure, moving_average

OUTCOMES = ("win", "draw", "loss")
TEST_GAMES = 200  # test games per agent: enough to tell 90% wins from 80% most of the time
SCORES = {"win": 20, "draw": 10, "loss": -20}


def outcome_shares(player, games: int = TEST_GAMES, *, seed: int = 0, opponent: str = "random",
                   first_player: str = "agent") -> dict[str, float]:
    """Play ``games`` new games of ``player`` and give the share of wins, draws and losses.

    A player with an ``epsilon`` (a learning agent) plays its best moves (epsilon 0) in these games;
    its table is not changed. An illegal move counts as a loss, so the three shares add up to 1.
    The games' seeds are made from ``seed``: the same seed plays the same opponent moves again.

    Args:
        player: an agent with ``get_action(state)``, or a function ``policy(board) -> square``.
        games: how many games to play.
        seed: where the games' seeds come from.
        opponent: who to play against in the test games: ``"random"`` or ``"perfect"``.
        first_player: ``"agent"`` (the player moves first), ``"opponent"`` or ``"random"``.
    """
    if isinstance(games, bool) or not isinstance(games, (int, np.integer)) or games < 1:
        raise ValueError(f"games must be a whole number of games, at least 1, not {games!r}.")
    if not isinstance(opponent, str) or opponent not in OPPONENT_NAMES:
        raise ValueError(f'outcome_shares tests against opponent="random" or opponent="perfect", not {opponent!r}.')
    if first_player not in FIRST_PLAYERS:
        raise ValueError(f'first_player must be "agent", "opponent" or "random", not {first_player!r}.')
    if not hasattr(player, "get_action") and not callable(player):
        raise TypeError(f"{player!r} cannot play: give an agent (with get_action) or a function board -> square.")
    env = TicTacToeEnv(opponent=opponent, first_player=first_player)
    seeds = np.random.default_rng(int(seed)).integers(10 ** 9, size=int(games))
    counts = dict.fromkeys(OUTCOMES, 0)
    with greedy(player) if hasattr(player, "epsilon") else _nothing():
        for game_seed in seeds:
            outcome = run_episode(env, player, seed=int(game_seed)).info["outcome"]
            counts["loss" if outcome == "illegal" else outcome] += 1
    return {outcome: counts[outcome] / int(games) for outcome in OUTCOMES}


class _nothing:
    def __enter__(self):
        return None

    def __exit__(self, *exc):
        return False


def format_shares(shares: Mapping) -> str:
    """The shares of :func:`outcome_shares` in words.

    >>> format_shares({"win": 0.6, "draw": 0.125, "loss": 0.275})
    'wins 60%, draws 12%, losses 28%'
    """
    return ", ".join(f"{word} {float(shares[name]):.0%}" for name, word in (("win", "wins"), ("draw", "draws"),
                                                                            ("loss", "losses")))


def _checked(experiments: Mapping) -> dict[str, list[dict]]:
    """The experiments as {label: [result per seed]}, or a ValueError that says what is wrong."""
    if not isinstance(experiments, Mapping) or not experiments:
        raise ValueError("Give the experiments as a dictionary {name: results}, for example "
                         '{"learning rate 0.5": results}, where results is what run_experiment returned.')
    checked = {}
    for label, results in experiments.items():
        if not isinstance(results, Sequence) or isinstance(results, str) or not results:
            raise ValueError(f"The results of {label!r} should be a list with one entry per seed "
                             f"(what run_experiment returns), not {type(results).__name__}.")
        for number, result in enumerate(results):
            missing = [key for key in (*OUTCOMES, "scores") if not isinstance(result, Mapping) or key not in result]
            if missing:
                raise ValueError(f"Entry {number} of the results of {label!r} has no {', '.join(map(repr, missing))}: "
                                 'each entry should be a dict with "win", "draw", "loss" and "scores".')
        checked[str(label)] = list(results)
    return checked


def plot_experiments(experiments: Mapping, *, window: int | None = None,
                     title: str = "Training games: average score (all seeds)") -> Figure:
    """Draw the training curves of several experiments on one plot.

    For each experiment, the score of each training game is averaged over its seeds and then over
    the last ``window`` games (default: a tenth of the games); a light band shows the lowest and
    highest seed. Dashed lines mark a win (20) and a draw (10).

    Args:
        experiments: ``{name: results}``; ``results`` is a list with one dict per seed, each with
            the ``"scores"`` of its training games (and ``"win"``, ``"draw"``, ``"loss"``).
    """
    experiments = _checked(experiments)
    fig = Figure(figsize=(8, 4), layout="constrained")
    ax = fig.add_subplot()
    for label, results in experiments.items():
        length = min(len(result["scores"]) for result in results)
        if length < 1:
            raise ValueError(f"The results of {label!r} have no training scores to draw.")
        scores = np.array([np.asarray(result["scores"], dtype=float)[:length] for result in results])
        size = window or max(1, length // 10)
        smooth = np.array([moving_average(row, size) for row in scores])
        games = np.arange(1, length + 1)
        wins = np.mean([float(result["win"]) for result in results])
        losses = np.mean([float(result["loss"]) for result in results])
        line, = ax.plot(games, smooth.mean(axis=0), linewidth=2,
                        label=f"{label}: tested {wins:.0%} wins, {losses:.0%} losses")
        if len(results) > 1:
            ax.fill_between(games, smooth.min(axis=0), smooth.max(axis=0), color=line.get_color(), alpha=0.15)
    ax.axhline(SCORES["win"], color="tab:green", linestyle="--", linewidth=1)
    ax.axhline(SCORES["draw"], color="tab:gray", linestyle="--", linewidth=1)
    ax.set_xlabel("Training game")
    ax.set_ylabel("Score (20 win, 10 draw, -20 loss)")
    ax.set_ylim(-21, 21)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize="small")
    return fig


def experiment_table(experiments: Mapping) -> str:
    """A text table of the experiments' test games: the average share of each outcome over the seeds."""
    experiments = _checked(experiments)
    width = max(10, *(len(label) for label in experiments))
    lines = [f"{'experiment':<{width}}  seeds  games   wins  draws  losses  (wins: lowest-highest seed)"]
    for label, results in experiments.items():
        shares = {o: [float(result[o]) for result in results] for o in OUTCOMES}
        games = min(len(result["scores"]) for result in results)
        lines.append(f"{label:<{width}}  {len(results):5}  {games:5}  {np.mean(shares['win']):5.0%}  "
                     f"{np.mean(shares['draw']):5.0%}  {np.mean(shares['loss']):6.0%}  "
                     f"({min(shares['win']):.0%}-{max(shares['win']):.0%})")
    return "\n".join(lines)


def mean_curve(results: Sequence, *, every: int = 50) -> list[float]:
    """The average training score over the seeds, averaged over each stretch of ``every`` games.

    Short enough to save (one number per ``every`` games).

    >>> mean_curve([{"scores": [20, 20, -20, 10]}, {"scores": [10, 20, 20, 10]}], every=2)
    [17.5, 5.0]
    """
    if every < 1:
        raise ValueError(f"every must be at least 1 game, not {every}.")
    length = min(len(result["scores"]) for result in results)
    scores = np.mean([np.asarray(result["scores"], dtype=float)[:length] for result in results], axis=0)
    return [float(np.mean(scores[start:start + every])) for start in range(0, length, every)]
