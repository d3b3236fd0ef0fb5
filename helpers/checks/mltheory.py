"""Checkers for lesson 4, learning from examples: the split, the error, a gradient step, choosing a
model by its test error, and one artificial neuron.

Each checker hands your function to the judge, which calls it on exact cases (plus random ones
made from ``seed``, or the ``cases`` a hidden test gives), compares what it returns with the
right answers, and, when one is wrong, tries the usual mistakes to say which one was made.

When an answer is wrong, the message names the usual mistake it makes, with a case:

>>> def no_square(predictions, targets):
...     return sum(predictions - targets) / len(predictions)
>>> check_mean_squared_error(no_square)  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
helpers.checks.CheckFailed: Your function forgot to square the differences ... it should give 6.5, but yours gave 2.5.
"""

from __future__ import annotations

from helpers.checks.client import judged, run_check


@judged
def check_train_test_split(train_test_split, *, cases=None, exercise: str = "Exercise 1") -> None:
    """Check ``train_test_split(xs, ys, test_fraction)`` on lists of several lengths and fractions.

    ``cases`` are ``(number of items, test_fraction)`` pairs; the judge makes the lists.
    """
    __tracebackhide__ = True
    params = {} if cases is None else {"cases": [[int(n), float(f)] for n, f in cases]}
    run_check("mltheory.Split", params, {"train_test_split": train_test_split}, exercise)


@judged
def check_mean_squared_error(mean_squared_error, *, seed: int = 0, cases: int = 10,
                             exercise: str = "Exercise 2") -> None:
    """Check ``mean_squared_error(predictions, targets)`` on fixed cases and ``cases`` random ones."""
    __tracebackhide__ = True
    run_check("mltheory.MeanSquaredError", {"seed": int(seed), "cases": int(cases)},
              {"mean_squared_error": mean_squared_error}, exercise)


@judged
def check_gradient_step(gradient_step, *, seed: int = 0, cases: int = 10, exercise: str = "Exercise 3") -> None:
    """Check ``gradient_step(w, b, xs, ys, learning_rate)`` on fixed cases and ``cases`` random ones."""
    __tracebackhide__ = True
    run_check("mltheory.GradientStep", {"seed": int(seed), "cases": int(cases)},
              {"gradient_step": gradient_step}, exercise)


def degree_adapter(choose_degree):
    """``choose_degree`` called with two dicts ``{degree: error}`` made from ``[degree, error]`` pairs."""

    def choose(train_pairs, test_pairs):
        return choose_degree({int(d): float(e) for d, e in train_pairs}, {int(d): float(e) for d, e in test_pairs})

    return choose


@judged
def check_choose_degree(choose_degree, *, seed: int = 0, cases: int = 10, exercise: str = "Exercise 5") -> None:
    """Check ``choose_degree(train_errors, test_errors)`` on fixed cases and ``cases`` random ones."""
    __tracebackhide__ = True
    run_check("mltheory.ChooseDegree", {"seed": int(seed), "cases": int(cases)},
              {"choose": degree_adapter(choose_degree)}, exercise)


@judged
def check_neuron(neuron, *, seed: int = 0, cases: int = 10, exercise: str = "Exercise 7") -> None:
    """Check ``neuron(inputs, weights, bias)`` on fixed cases and ``cases`` random ones."""
    __tracebackhide__ = True
    run_check("mltheory.Neuron", {"seed": int(seed), "cases": int(cases)}, {"neuron": neuron}, exercise)
