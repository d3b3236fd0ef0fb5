"""Checker for the tic-tac-toe experiments lesson: a function that runs one experiment on given seeds.

The judge calls your ``run_experiment(settings, seeds, games, ...)`` several times, with settings
and seeds of its own, and looks at what comes back: the right kind of results, the same results
for the same seeds, other results for other seeds, and results that follow the settings (a setting
that cannot learn must not test as well as one that can). The adapter here only turns your
results into plain data.

A checker given a stub says the exercise is not started:

>>> def unfinished(settings, seeds, games, opponent="random", first_player="agent"):
...     raise NotImplementedError()
>>> check_run_experiment(unfinished)  # doctest: +NORMALIZE_WHITESPACE
Traceback (most recent call last):
...
helpers.checks.CheckFailed: Exercise 2 isn't done yet: its cell still says `raise NotImplementedError()`.
Replace that line with your code, run the cell, then run this test again.
"""

from __future__ import annotations

from helpers.checks.client import judged, run_check
from helpers.checks.wire import plain_or_named


def experiment_adapters(run_experiment) -> dict:
    """What the judge asks of ``run_experiment``: run it, and hand back its results as plain data."""

    def run(settings, seeds, games, **options):
        return plain_or_named(run_experiment(dict(settings), [int(s) for s in seeds], int(games), **options),
                              nested=True)

    return {"run_experiment": run}


@judged
def check_run_experiment(run_experiment, *, seed: int = 0, games: int = 100, exercise: str = "Exercise 2") -> None:
    """Check ``run_experiment(settings, seeds, games, opponent=..., first_player=...)``.

    The judge picks the settings and seeds (made from ``seed``); short runs have ``games`` games.
    """
    __tracebackhide__ = True
    run_check("tictactoe_experiments.RunExperiment", {"seed": int(seed), "games": int(games)},
              experiment_adapters(run_experiment), exercise)
