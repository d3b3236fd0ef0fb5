"""Lesson 4's checks as the judge runs them: split, error, gradient step, choosing a degree, neuron.

Each task asks the student's function its fixed cases (with their right answers worked out here)
and random cases made from ``seed``, declared as :class:`judge.cases.Case` s. When an answer is
wrong, :class:`judge.cases.FunctionCases` works out what each usual mistake would have given on
every case; a mistake that gives exactly the student's answers is named, otherwise the message
shows the first case that went wrong and what it should give.
"""

from __future__ import annotations

import math

import numpy as np

from helpers.checks.wire import NOT_PLAIN
from judge.cases import Case, FunctionCases
from judge.toolkit import Fail, Handle, Task, plain_number


def _close(a, b) -> bool:
    return (type(a) in (int, float) and type(b) in (int, float) and math.isfinite(b)
            and math.isclose(a, b, rel_tol=1e-7, abs_tol=1e-9))


def _all_close(got, want) -> bool:
    if isinstance(want, (list, tuple)):
        return isinstance(got, (list, tuple)) and len(got) == len(want) and all(map(_all_close, got, want))
    return _close(got, want)


def _plain(value):
    """numpy numbers as Python floats, in lists too (what the student's answers arrive as)."""
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, (np.floating, np.integer)):
        return float(value)
    return value


def _shown(value) -> str:
    if type(value) is float:
        return f"{value:.6g}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_shown(v) for v in value) + "]"
    if isinstance(value, dict) and NOT_PLAIN in value:
        return f"a {value[NOT_PLAIN]}"
    if isinstance(value, Handle):
        return f"a {value.type_name} object"
    return repr(value)


def _numbers(values) -> str:
    return _shown([float(v) for v in values])


def _same(got, want) -> bool:
    return _all_close(got, _plain(want))


def _asking(function: str, *arrays: int):
    """Ask ``function`` with the case's arguments, those at the positions ``arrays`` as numpy arrays."""

    def ask(student, case):
        args = [np.array(arg) if place in arrays else arg for place, arg in enumerate(case.args)]
        return student.call(function, *args, label=case.label)

    return ask


def _exact(function: str, arrays, read, mistakes, describe, exercise_hint: str) -> FunctionCases:
    """An exercise with exact answers: every case is asked first, then the first wrong one is named.

    The message names the usual mistake that gives all the student's answers, else shows the case in
    full with ``exercise_hint``.
    """

    def shown(got, case):
        return f"{describe(*case.args)} it should give {_shown(case.expected)}, but yours gave {_shown(got)}."

    def named(mistake, got, case):
        words = shown(got, case)
        return f"Your function {mistake}. For example, {words[0].lower()}{words[1:]}"

    return FunctionCases(function, ask=_asking(function, *arrays), read=read, same=_same, ask_all_first=True,
                         mistakes=mistakes, named=named, wrong=lambda got, case: f"{shown(got, case)} {exercise_hint}")


def _number(got, case):
    return plain_number(got, case.label)


# --------------------------------------------------------------------------------------------
# Exercise 1: the train/test split
# --------------------------------------------------------------------------------------------

SPLIT_CASES = [[10, 0.3], [13, 0.3], [11, 0.2], [20, 0.25], [8, 0.5]]


def _split(xs, ys, n_test, test_first=False):
    """(train_xs, train_ys, test_xs, test_ys) with ``n_test`` items at the end (or the start) as test."""
    n = len(xs)
    n_test = min(max(n_test, 0), n)
    if test_first:
        return [xs[n_test:], ys[n_test:], xs[:n_test], ys[:n_test]]
    return [xs[:n - n_test], ys[:n - n_test], xs[n - n_test:], ys[n - n_test:]]


def _split_items(n):
    """Inputs 1, 2, 3, ... and labels 10, 20, 30, ...: every item can be told apart."""
    xs = [float(i) for i in range(1, n + 1)]
    return xs, [10 * x for x in xs]


class Split(Task):
    """Exercise 1: ``train_test_split(xs, ys, test_fraction)`` keeps the last items back as test items.

    Params: ``cases``, ``[number of items, test_fraction]`` pairs (the lesson's cases by default).
    """

    name = "mltheory.Split"

    def run(self, student):
        cases = []
        for n, fraction in self.params.get("cases") or SPLIT_CASES:
            n, fraction = int(n), float(fraction)
            if n < 2 or not 0 < fraction < 1:
                raise Fail(f"The case ({n}, {fraction}) cannot be split: give at least 2 items and a test_fraction "
                           "between 0 and 1. This is not a mistake in your answer: tell your teacher.")
            xs, ys = _split_items(n)
            cases.append(Case((xs, ys, fraction), _split(xs, ys, round(n * fraction)),
                              label=f"train_test_split(xs, ys, {fraction})"))
        FunctionCases("train_test_split", ask=_asking("train_test_split", 0, 1), same=_all_close, ask_all_first=True,
                      read=lambda got, case: self._parts(got, len(case.args[0]), case.args[2]),
                      wrong=lambda got, case: self._diagnose(*case.args, got, case.expected)).run(student, cases)
        return (f"Right for all {len(cases)} lists: the last test_fraction of the items (rounded to the nearest whole "
                "number) are kept back for testing, each label with its input.")

    @staticmethod
    def _parts(got, n, fraction):
        call = f"train_test_split(xs, ys, {fraction}) with {n} items"
        if got is None:
            raise Fail(f"{call} gave back None. Did you forget `return train_xs, train_ys, test_xs, test_ys`?")
        if not isinstance(got, list) or len(got) != 4:
            size = f"{len(got)} things" if isinstance(got, list) else _shown(got)
            raise Fail(f"{call} should give back four things, train_xs, train_ys, test_xs, test_ys (in that order), "
                       f"but it gave {size}.")
        parts = []
        for name, part in zip(("train_xs", "train_ys", "test_xs", "test_ys"), got):
            if not isinstance(part, list) or not all(type(v) in (int, float) for v in part):
                raise Fail(f"In what {call} gave back, {name} should be a list (or array) of numbers, "
                           f"but it is {_shown(part)}.")
            parts.append([float(v) for v in part])
        return parts

    @staticmethod
    def _diagnose(xs, ys, fraction, got, want) -> str:
        n, n_test = len(xs), round(len(xs) * fraction)
        case = f"With {n} items and test_fraction={fraction}"
        should = (f"{case}, {n} × {fraction} = {n * fraction:.3g} rounds to {n_test} test items: the last {n_test} "
                  f"(x = {_numbers(want[2])}), and the first {n - n_test} for training.")
        train_xs, train_ys, test_xs, test_ys = got
        if [got[0], got[2], got[1], got[3]] == want:
            return (f"{case} your function gave back the right parts in the wrong order: return train_xs, train_ys, "
                    "test_xs, test_ys (two inputs and labels for training first, then for testing).")
        if got == _split(xs, ys, n_test, test_first=True) and n_test != n - n_test:
            return f"Your function kept the FIRST items back for testing instead of the last ones. {should}"
        if got == _split(xs, ys, n - n_test):
            return f"Your function kept test_fraction of the items for training instead of for testing. {should}"
        for how, count in (("rounded down", math.floor(n * fraction)), ("rounded up", math.ceil(n * fraction))):
            if count != n_test and got == _split(xs, ys, count):
                return (f"Your function {how} the number of test items: use round(len(xs) * test_fraction), "
                        f"which rounds to the nearest whole number. {should}")
        labels = dict(zip(xs, ys))
        if [train_xs, test_xs] == [want[0], want[2]] and [train_ys, test_ys] != [want[1], want[3]]:
            return (f"The inputs are split right, but the labels are not: each label must stay with its input, so cut "
                    f"ys at the same place as xs (the label of x = {xs[0]:g} is {labels[xs[0]]:g}). {should}")
        if sorted(train_xs + test_xs) == xs and set(test_xs) == set(want[2]):
            return ("Your function has the right items, but in another order: keep them in the order they came. "
                    f"{should}")
        if set(train_xs) & set(test_xs):
            both = sorted(set(train_xs) & set(test_xs))
            return (f"Some items are in both sets (x = {_numbers(both)}): a test item must never be used for "
                    f"training. {should}")
        if len(train_xs) + len(test_xs) < n:
            return f"Some items are in neither set: every item goes into exactly one of them. {should}"
        return (f"{should} Your function gave test_xs = {_numbers(test_xs)} and train_xs = {_numbers(train_xs)}. "
                "Work out n_test first, then slice both lists at the same place.")


# --------------------------------------------------------------------------------------------
# Exercise 2: the mean squared error
# --------------------------------------------------------------------------------------------

def _mse_cases(seed: int, cases: int):
    fixed = [([3.0, 5.0], [1.0, 2.0]), ([1.0, 2.0, 3.0], [1.0, 2.0, 3.0]),
             ([0.0, 0.0, 0.0, 0.0], [1.0, -1.0, 2.0, -2.0]), ([1.0, 4.0, 2.0, 0.0, 3.0], [2.0, 1.0, 2.0, 1.0, 1.0]),
             ([2.5], [1.0])]
    rng = np.random.default_rng(seed)
    for _ in range(cases):
        n = int(rng.integers(2, 12))
        fixed.append((rng.uniform(-5, 5, n).round(2).tolist(), rng.uniform(-5, 5, n).round(2).tolist()))
    return fixed


def _mse(p, t) -> float:
    return float(np.mean(np.square(np.subtract(p, t))))


def _safe(formula):
    def run(*case):
        with np.errstate(all="ignore"):
            value = formula(*case)
        return value if value is None or math.isfinite(value) else None
    return run


MSE_MISTAKES = {
    "forgot to square the differences (positive and negative misses then cancel out): square each difference "
    "before taking the average": _safe(lambda p, t: float(np.mean(np.subtract(p, t)))),
    "forgot to square the differences and took the difference the other way round (targets − predictions): "
    "square each difference before taking the average": _safe(lambda p, t: float(np.mean(np.subtract(t, p)))),
    "took the size of each difference (abs) instead of its square: square each difference": _safe(
        lambda p, t: float(np.mean(np.abs(np.subtract(p, t))))),
    "added up the squares but did not divide: the MEAN squared error divides the total by how many "
    "predictions there are": _safe(lambda p, t: float(np.sum(np.square(np.subtract(p, t))))),
    "divided by the wrong count, one less than the number of predictions: divide by len(predictions)": _safe(
        lambda p, t: float(np.sum(np.square(np.subtract(p, t)))) / (len(p) - 1) if len(p) > 1 else None),
    "took the square root at the end: the mean squared error stops at the average of the squares": _safe(
        lambda p, t: math.sqrt(_mse(p, t))),
    "squared the average difference instead of averaging the squared differences: square first, then average": _safe(
        lambda p, t: float(np.mean(np.subtract(p, t))) ** 2),
    "squared the predictions and the targets before subtracting: subtract first, then square the difference": _safe(
        lambda p, t: float(np.mean(np.square(p) - np.square(t)))),
    "divided by 2 as well: just take the average of the squared differences": _safe(lambda p, t: _mse(p, t) / 2),
}


MEAN_SQUARED_ERROR = _exact(
    "mean_squared_error", (0, 1), _number, MSE_MISTAKES,
    lambda p, t: f"For predictions {_shown(p)} and targets {_shown(t)}",
    "Subtract each target from its prediction, square each difference, then take the average.")


class MeanSquaredError(Task):
    """Exercise 2: ``mean_squared_error(predictions, targets)``, the average of the squared differences.

    Params: ``seed`` and ``cases`` (random cases after the fixed ones).
    """

    name = "mltheory.MeanSquaredError"

    def run(self, student):
        cases = [Case((p, t), _mse(p, t), label=f"mean_squared_error({_shown(p)}, {_shown(t)})")
                 for p, t in _mse_cases(int(self.params.get("seed", 0)), int(self.params.get("cases", 10)))]
        MEAN_SQUARED_ERROR.run(student, cases)
        return f"Right on all {len(cases)} cases: the average of the squared differences."


# --------------------------------------------------------------------------------------------
# Exercise 3: one step of gradient descent
# --------------------------------------------------------------------------------------------

def _slopes(w, b, xs, ys):
    errors = w * np.asarray(xs) + b - np.asarray(ys)
    return float(np.mean(2 * errors * np.asarray(xs))), float(np.mean(2 * errors))


def _step(w, b, xs, ys, lr) -> list[float]:
    slope_w, slope_b = _slopes(w, b, xs, ys)
    return [w - lr * slope_w, b - lr * slope_b]


def _gradient_cases(seed: int, cases: int):
    fixed = [(0.0, 0.0, [1.0, 2.0], [2.0, 4.0], 0.1), (1.0, 0.0, [1.0, 3.0], [0.0, 1.0], 0.05),
             (2.0, 1.0, [0.0, 1.0, 2.0], [1.0, 3.0, 5.0], 0.5),
             (-0.5, 2.0, [0.5, 1.5, 2.5, 3.0], [3.0, 4.0, 6.0, 7.0], 0.01)]
    rng = np.random.default_rng(seed)
    for _ in range(cases):
        n = int(rng.integers(3, 10))
        xs = rng.uniform(0, 3, n).round(2)
        ys = (rng.uniform(-1, 3) * xs + rng.uniform(-2, 2) + rng.normal(0, 0.5, n)).round(2)
        fixed.append((round(float(rng.uniform(-3, 3)), 2), round(float(rng.uniform(-3, 3)), 2), xs.tolist(),
                      ys.tolist(), float(rng.choice([0.001, 0.01, 0.05, 0.1, 0.2]))))
    return fixed


def _using(slopes):
    """A wrong step: w and b each go down their (wrongly worked out) slope."""
    def step(w, b, xs, ys, lr):
        slope_w, slope_b = slopes(w, b, np.asarray(xs), np.asarray(ys))
        return [w - lr * slope_w, b - lr * slope_b]
    return step


def _errors(w, b, xs, ys):
    return w * xs + b - ys


def _new_w_for_b(w, b, xs, ys, lr):
    new_w = w - lr * _slopes(w, b, xs, ys)[0]
    return [new_w, b - lr * _slopes(new_w, b, xs, ys)[1]]


GRADIENT_MISTAKES = {
    "moved uphill: w and b went the wrong way. Subtract learning_rate × slope (and work out each error as "
    "prediction − target)": lambda w, b, xs, ys, lr: [w + lr * s for w, s in zip((w, b), _slopes(w, b, xs, ys))],
    "forgot the 2 in the slopes: the slope for w is the average of 2 × error × x, for b the average of 2 × error":
        _using(lambda w, b, xs, ys: (np.mean(_errors(w, b, xs, ys) * xs), np.mean(_errors(w, b, xs, ys)))),
    "added up the slopes instead of taking their average: use the mean (np.mean), not the sum":
        _using(lambda w, b, xs, ys: (np.sum(2 * _errors(w, b, xs, ys) * xs), np.sum(2 * _errors(w, b, xs, ys)))),
    "forgot the x in w's slope: the slope for w is the average of 2 × error × x": _using(
        lambda w, b, xs, ys: (np.mean(2 * _errors(w, b, xs, ys)), np.mean(2 * _errors(w, b, xs, ys)))),
    "multiplied by x in b's slope too: the slope for b is just the average of 2 × error (no x)": _using(
        lambda w, b, xs, ys: (np.mean(2 * _errors(w, b, xs, ys) * xs), np.mean(2 * _errors(w, b, xs, ys) * xs))),
    "swapped the two slopes: w goes down the slope with x in it (average of 2 × error × x), b down the one "
    "without": _using(lambda w, b, xs, ys: _slopes(w, b, xs, ys)[::-1]),
    "gave back b first: return the new w first, then the new b": lambda w, b, xs, ys, lr: _step(w, b, xs, ys, lr)[::-1],
    "forgot the learning rate: multiply each slope by learning_rate before subtracting it":
        lambda w, b, xs, ys, lr: [w - s for w, s in zip((w, b), _slopes(w, b, xs, ys))],
    "changed only w: b must take its step too": lambda w, b, xs, ys, lr: [_step(w, b, xs, ys, lr)[0], b],
    "used the new w to work out b's slope: work out both slopes from the old w and b first, then change both":
        _new_w_for_b,
}


def _new_w_and_b(got, case):
    label = case.label
    if got is None:
        raise Fail(f"{label} gave back None. Did you forget `return new_w, new_b`?")
    if not isinstance(got, list) or len(got) != 2:
        raise Fail(f"{label} should give back two numbers, the new w and the new b (return new_w, new_b), "
                   f"but it gave {_shown(got)}.")
    return [plain_number(v, f"Each number {label} gives back") for v in got]


GRADIENT_STEP = _exact(
    "gradient_step", (2, 3), _new_w_and_b, GRADIENT_MISTAKES,
    lambda w, b, xs, ys, lr: f"For w={w}, b={b}, xs={_shown(xs)}, ys={_shown(ys)} and learning_rate={lr}",
    "Work out the errors (prediction − target), the two slopes, then take w and b each one small "
    "step down their slope.")


class GradientStep(Task):
    """Exercise 3: ``gradient_step(w, b, xs, ys, learning_rate)`` gives the new (w, b) of one step downhill.

    Params: ``seed`` and ``cases`` (random cases after the fixed ones).
    """

    name = "mltheory.GradientStep"

    def run(self, student):
        cases = [Case(case, _step(*case), label=f"gradient_step({case[0]}, {case[1]}, xs, ys, {case[4]})")
                 for case in _gradient_cases(int(self.params.get("seed", 0)), int(self.params.get("cases", 10)))]
        GRADIENT_STEP.run(student, cases)
        return f"Right on all {len(cases)} cases: w and b each take one small step downhill."


# --------------------------------------------------------------------------------------------
# Exercise 4: choosing the degree by test error
# --------------------------------------------------------------------------------------------

def _degree_cases(seed: int, cases: int):
    """(training errors, test errors), each as [degree, error] pairs in order of degree."""
    fixed = [
        ([1, 2, 3, 4, 5], [0.30, 0.20, 0.05, 0.04, 0.01], [0.35, 0.25, 0.08, 0.12, 0.40]),
        ([0, 1, 2, 3, 4, 5, 6], [0.9, 0.5, 0.2, 0.15, 0.1, 0.06, 0.02], [1.0, 0.6, 0.21, 0.3, 0.5, 0.9, 2.5]),
        ([2, 3, 4, 5, 6, 7, 8], [0.5, 0.4, 0.3, 0.2, 0.1, 0.05, 0.01], [0.6, 0.5, 0.45, 0.25, 0.3, 0.7, 1.2]),
        ([1, 2, 3, 4], [0.6, 0.3, 0.2, 0.1], [0.5, 0.2, 0.2, 0.3]),
        ([1, 2, 3, 4, 5], [0.4, 0.3, 0.25, 0.2, 0.1], [0.3, 0.4, 0.6, 0.8, 1.5]),
    ]
    rng = np.random.default_rng(seed)
    for _ in range(cases):
        count, first = int(rng.integers(5, 11)), int(rng.integers(0, 3))
        degrees = list(range(first, first + count))
        train = np.sort(rng.uniform(0.01, 1.0, count))[::-1].round(3)
        best = int(rng.integers(0, count - 1))  # never the last degree, where the training error is smallest
        test = np.abs(np.arange(count) - best) * rng.uniform(0.05, 0.3, count) + rng.uniform(0.05, 0.2)
        test[best] = test.min() - 0.01 if test.min() < test[best] else test[best]
        fixed.append((degrees, train.tolist(), test.round(3).tolist()))
    return [([[d, e] for d, e in zip(degrees, train)], [[d, e] for d, e in zip(degrees, test)])
            for degrees, train, test in fixed]


def _smallest(pairs, last=False) -> int:
    low = min(e for _, e in pairs)
    at = [d for d, e in pairs if e == low]
    return at[-1] if last else at[0]


DEGREE_MISTAKES = {
    "chose by the TRAINING error: that always favours the bendiest curve, which may just have learned the noise. "
    "Choose the degree with the smallest TEST error": lambda train, test: _smallest(train),
    "chose the degree with the LARGEST test error: choose the smallest one": lambda train, test: max(
        test, key=lambda pair: pair[1])[0],
    "gave back the smallest test error itself: give back its degree (the key in the dictionary, not the value)":
        lambda train, test: min(e for _, e in test),
    "gave back the position of the best degree in the list, not the degree: the degrees don't always start at 0, "
    "so give back the key of test_errors": lambda train, test: [e for _, e in test].index(min(e for _, e in test)),
    "chose the larger degree when two tie: when two degrees have the same smallest test error, the simpler "
    "model (the smaller degree) wins": lambda train, test: _smallest(test, last=True),
}


def _degree(got, case):
    if got is None:
        raise Fail(f"{case.label} gave back None. Did you forget `return`?")
    return plain_number(got, case.label)


def _errors_shown(train, test) -> str:
    return (f"For train_errors {{{', '.join(f'{d}: {e:g}' for d, e in train)}}} and test_errors "
            f"{{{', '.join(f'{d}: {e:g}' for d, e in test)}}}")


CHOOSE_DEGREE = _exact("choose", (), _degree, DEGREE_MISTAKES, _errors_shown,
                       "Give back the degree (a key of test_errors) whose test error is the smallest.")


class ChooseDegree(Task):
    """Exercise 4: ``choose_degree(train_errors, test_errors)`` gives the degree with the smallest test error.

    Params: ``seed`` and ``cases`` (random cases after the fixed ones).
    """

    name = "mltheory.ChooseDegree"

    def run(self, student):
        cases = [Case((train, test), _smallest(test), label="choose_degree(train_errors, test_errors)")
                 for train, test in _degree_cases(int(self.params.get("seed", 0)), int(self.params.get("cases", 10)))]
        CHOOSE_DEGREE.run(student, cases)
        return f"Right on all {len(cases)} cases: the degree with the smallest test error, the smaller one on a tie."


# --------------------------------------------------------------------------------------------
# Exercise 5: one artificial neuron
# --------------------------------------------------------------------------------------------

def _sigmoid(z):
    return 1 / (1 + np.exp(-z))


def _neuron_cases(seed: int, cases: int):
    fixed = [([1.0, 0.0], [2.0, -1.0], -2.0), ([0.5, -1.0, 2.0], [1.0, 0.5, 0.25], 0.1), ([3.0], [-2.0], 1.0),
             ([1.0, 2.0], [0.0, 0.0], 3.0), ([0.2, 0.4, 0.6, 0.8], [1.5, -0.5, 0.5, -1.0], -0.3)]
    rng = np.random.default_rng(seed)
    for _ in range(cases):
        n = int(rng.integers(1, 6))
        fixed.append((rng.uniform(-2, 2, n).round(2).tolist(), rng.uniform(-2, 2, n).round(2).tolist(),
                      round(float(rng.uniform(-2, 2)), 2)))
    return fixed


def _total(inputs, weights) -> float:
    return float(np.dot(inputs, weights))


def _output(inputs, weights, bias) -> float:
    return float(_sigmoid(_total(inputs, weights) + bias))


NEURON_MISTAKES = {
    "forgot the sigmoid: the output is sigmoid(total), where total = weighted sum + bias, so it is always "
    "between 0 and 1": lambda x, w, b: _total(x, w) + b,
    "forgot the bias: add it to the weighted sum before the sigmoid": lambda x, w, b: float(_sigmoid(_total(x, w))),
    "added the bias after the sigmoid: add it to the weighted sum first, then take the sigmoid of the total":
        lambda x, w, b: float(_sigmoid(_total(x, w))) + b,
    "subtracted the bias: add it to the weighted sum": lambda x, w, b: float(_sigmoid(_total(x, w) - b)),
    "multiplied by the bias: add it to the weighted sum": lambda x, w, b: float(_sigmoid(_total(x, w) * b)),
    "used the sigmoid the wrong way round, 1 / (1 + e^total): it is 1 / (1 + e^(−total)), so a big total gives "
    "nearly 1": lambda x, w, b: float(1 / (1 + np.exp(_total(x, w) + b))),
    "took the sigmoid of each input × weight and added those up: add up all the inputs × weights and the bias "
    "first, then take ONE sigmoid of the total": lambda x, w, b: float(np.sum(_sigmoid(np.multiply(x, w)))) + b,
    "added up the inputs and the weights instead of multiplying each input by its weight": lambda x, w, b: float(
        _sigmoid(float(np.sum(x) + np.sum(w)) + b)),
}


NEURON = _exact(
    "neuron", (0, 1), _number, NEURON_MISTAKES,
    lambda x, w, b: f"For inputs {_shown(x)}, weights {_shown(w)} and bias {b}",
    "Multiply each input by its weight, add them up, add the bias, then take the sigmoid of the total.")


class Neuron(Task):
    """Exercise 5: ``neuron(inputs, weights, bias)`` is the sigmoid of the weighted sum plus the bias.

    Params: ``seed`` and ``cases`` (random cases after the fixed ones).
    """

    name = "mltheory.Neuron"

    def run(self, student):
        cases = [Case((x, w, b), _output(x, w, b), label=f"neuron({_shown(x)}, {_shown(w)}, {b})")
                 for x, w, b in _neuron_cases(int(self.params.get("seed", 0)), int(self.params.get("cases", 10)))]
        NEURON.run(student, cases)
        return f"Right on all {len(cases)} cases: the sigmoid of (inputs × weights, added up, + bias)."
