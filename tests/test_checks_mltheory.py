"""Lesson 4's checkers pass right answers, fail stubs kindly, and name each usual mistake."""

import doctest
import math

import numpy as np
import pytest

import helpers.checks.mltheory
import judge.lessons.mltheory
from helpers.checks import CheckFailed
from helpers.checks.mltheory import (
    check_choose_degree,
    check_gradient_step,
    check_mean_squared_error,
    check_neuron,
    check_train_test_split,
)


def stub(*args, **kwargs):
    raise NotImplementedError()


def failure(checker, function, **kwargs) -> str:
    with pytest.raises(CheckFailed) as caught:
        checker(function, **kwargs)
    return str(caught.value)


def test_doctests():
    assert doctest.testmod(helpers.checks.mltheory).failed == 0
    assert doctest.testmod(judge.lessons.mltheory).failed == 0


@pytest.mark.parametrize("checker, exercise", [
    (check_train_test_split, "Exercise 1"), (check_mean_squared_error, "Exercise 2"),
    (check_gradient_step, "Exercise 3"), (check_choose_degree, "Exercise 5"), (check_neuron, "Exercise 7")])
def test_a_stub_is_not_done_yet(checker, exercise):
    assert failure(checker, stub).startswith(f"{exercise} isn't done yet")


# ---------------------------------------------------------------- Exercise 1: the split

def split(xs, ys, test_fraction):
    n_test = round(len(xs) * test_fraction)
    cut = len(xs) - n_test
    return xs[:cut], ys[:cut], xs[cut:], ys[cut:]


def split_as_lists(xs, ys, test_fraction):
    """Also right: plain lists and a loop."""
    n_train = len(xs) - round(test_fraction * len(xs))
    train_xs, train_ys, test_xs, test_ys = [], [], [], []
    for i, (x, y) in enumerate(zip(xs, ys)):
        (train_xs if i < n_train else test_xs).append(x)
        (train_ys if i < n_train else test_ys).append(y)
    return train_xs, train_ys, test_xs, test_ys


def _split_with(count, test_first=False):
    def wrong(xs, ys, test_fraction):
        n_test = count(len(xs), test_fraction)
        if test_first:
            return xs[n_test:], ys[n_test:], xs[:n_test], ys[:n_test]
        cut = len(xs) - n_test
        return xs[:cut], ys[:cut], xs[cut:], ys[cut:]
    return wrong


def _sklearn_order(xs, ys, test_fraction):
    train_xs, train_ys, test_xs, test_ys = split(xs, ys, test_fraction)
    return train_xs, test_xs, train_ys, test_ys


def _overlap(xs, ys, test_fraction):
    cut = len(xs) - round(len(xs) * test_fraction)
    return xs[:cut + 1], ys[:cut + 1], xs[cut:], ys[cut:]


def _labels_from_the_start(xs, ys, test_fraction):
    n_test = round(len(xs) * test_fraction)
    cut = len(xs) - n_test
    return xs[:cut], ys[n_test:], xs[cut:], ys[:n_test]


def _reversed(xs, ys, test_fraction):
    train_xs, train_ys, test_xs, test_ys = split(xs, ys, test_fraction)
    return train_xs[::-1], train_ys[::-1], test_xs[::-1], test_ys[::-1]


WRONG_SPLITS = {
    "wrong order: return train_xs, train_ys": _sklearn_order,
    "FIRST items back": _split_with(lambda n, f: round(n * f), test_first=True),
    "for training instead of for testing": _split_with(lambda n, f: n - round(n * f)),
    "rounded down": _split_with(lambda n, f: math.floor(n * f)),
    "rounded up": _split_with(lambda n, f: math.ceil(n * f)),
    "in both sets": _overlap,
    "each label must stay with its input": _labels_from_the_start,
    "in another order": _reversed,
    "four things": lambda xs, ys, f: split(xs, ys, f)[:2],
    "forget `return": lambda xs, ys, f: None,
}


@pytest.mark.parametrize("answer", [split, split_as_lists])
def test_split_right_answers_pass(answer, capsys):
    check_train_test_split(answer)
    check_train_test_split(answer, cases=[(9, 0.2), (30, 0.1), (11, 0.4), (6, 0.5)])
    assert capsys.readouterr().out.count("✅") == 2


@pytest.mark.parametrize("mistake", WRONG_SPLITS)
def test_split_names_the_mistake(mistake):
    assert mistake in failure(check_train_test_split, WRONG_SPLITS[mistake])


def test_the_split_cases_have_no_ties():
    """round() of an exact half would depend on Python's rounding rule: no case may hit one."""
    for n, fraction in judge.lessons.mltheory.SPLIT_CASES + [[9, 0.2], [30, 0.1], [11, 0.4], [6, 0.5]]:
        assert abs(n * fraction % 1 - 0.5) > 0.01


# ---------------------------------------------------------------- Exercise 2: the error

def mse(predictions, targets):
    return np.mean((predictions - targets) ** 2)


def mse_loop(predictions, targets):
    total = 0
    for p, t in zip(predictions, targets):
        total += (t - p) ** 2
    return total / len(predictions)


WRONG_MSE = {
    "forgot to square the differences (": lambda p, t: np.mean(p - t),
    "other way round": lambda p, t: np.mean(t - p),
    "(abs)": lambda p, t: np.mean(np.abs(p - t)),
    "did not divide": lambda p, t: np.sum((p - t) ** 2),
    "one less than the number": lambda p, t: np.sum((p - t) ** 2) / (len(p) - 1) if len(p) > 1 else 0.0,
    "square root": lambda p, t: np.sqrt(np.mean((p - t) ** 2)),
    "squared the average difference": lambda p, t: np.mean(p - t) ** 2,
    "before subtracting": lambda p, t: np.mean(p ** 2 - t ** 2),
    "divided by 2 as well": lambda p, t: np.mean((p - t) ** 2) / 2,
    "should return a number": lambda p, t: (p - t) ** 2,
}


@pytest.mark.parametrize("answer", [mse, mse_loop])
def test_mse_right_answers_pass(answer, capsys):
    check_mean_squared_error(answer)
    check_mean_squared_error(answer, seed=99, cases=20)
    assert capsys.readouterr().out.count("✅") == 2


@pytest.mark.parametrize("mistake", WRONG_MSE)
def test_mse_names_the_mistake(mistake):
    assert mistake in failure(check_mean_squared_error, WRONG_MSE[mistake])


def test_mse_unknown_mistake_shows_a_case():
    message = failure(check_mean_squared_error, lambda p, t: mse(p, t) + 0.5)
    assert "For predictions [3, 5] and targets [1, 2] it should give 6.5" in message


# ---------------------------------------------------------------- Exercise 3: one gradient step

def gradient_step(w, b, xs, ys, learning_rate):
    errors = w * xs + b - ys
    slope_w = np.mean(2 * errors * xs)
    slope_b = np.mean(2 * errors)
    return w - learning_rate * slope_w, b - learning_rate * slope_b


def _wrong_step(slopes, after=lambda w, b: (w, b)):
    def step(w, b, xs, ys, learning_rate):
        errors = w * xs + b - ys
        slope_w, slope_b = slopes(errors, xs)
        return after(w - learning_rate * slope_w, b - learning_rate * slope_b)
    return step


def _uphill(w, b, xs, ys, learning_rate):
    errors = ys - (w * xs + b)  # target - prediction, then subtracting: the wrong way
    return w - learning_rate * np.mean(2 * errors * xs), b - learning_rate * np.mean(2 * errors)


def _new_w_first(w, b, xs, ys, learning_rate):
    w = w - learning_rate * np.mean(2 * (w * xs + b - ys) * xs)
    b = b - learning_rate * np.mean(2 * (w * xs + b - ys))
    return w, b


WRONG_STEPS = {
    "moved uphill": _uphill,
    "forgot the 2": _wrong_step(lambda e, x: (np.mean(e * x), np.mean(e))),
    "added up the slopes": _wrong_step(lambda e, x: (np.sum(2 * e * x), np.sum(2 * e))),
    "forgot the x in w's slope": _wrong_step(lambda e, x: (np.mean(2 * e), np.mean(2 * e))),
    "multiplied by x in b's slope too": _wrong_step(lambda e, x: (np.mean(2 * e * x), np.mean(2 * e * x))),
    "swapped the two slopes": _wrong_step(lambda e, x: (np.mean(2 * e), np.mean(2 * e * x))),
    "gave back b first": _wrong_step(lambda e, x: (np.mean(2 * e * x), np.mean(2 * e)), after=lambda w, b: (b, w)),
    "forgot the learning rate": lambda w, b, xs, ys, lr: gradient_step(w, b, xs, ys, 1.0),
    "changed only w": lambda w, b, xs, ys, lr: (gradient_step(w, b, xs, ys, lr)[0], b),
    "used the new w": _new_w_first,
    "should give back two numbers": lambda w, b, xs, ys, lr: gradient_step(w, b, xs, ys, lr)[0],
    "forget `return new_w, new_b`": lambda w, b, xs, ys, lr: None,
}


def test_gradient_step_right_answer_passes(capsys):
    check_gradient_step(gradient_step)
    check_gradient_step(gradient_step, seed=2718, cases=20)
    assert capsys.readouterr().out.count("✅") == 2


@pytest.mark.parametrize("mistake", WRONG_STEPS)
def test_gradient_step_names_the_mistake(mistake):
    assert mistake in failure(check_gradient_step, WRONG_STEPS[mistake])


def test_the_lesson_example_of_a_step():
    assert np.allclose(gradient_step(0.0, 0.0, np.array([1.0, 2.0]), np.array([2.0, 4.0]), 0.1), (1.0, 0.6))


# ---------------------------------------------------------------- Exercise 4: choosing the degree

def choose_degree(train_errors, test_errors):
    best = None
    for degree, error in test_errors.items():
        if best is None or error < test_errors[best]:
            best = degree
    return best


def choose_degree_min(train_errors, test_errors):
    return min(test_errors, key=test_errors.get)


WRONG_CHOICES = {
    "TRAINING error": lambda train, test: min(train, key=train.get),
    "LARGEST test error": lambda train, test: max(test, key=test.get),
    "the smallest test error itself": lambda train, test: min(test.values()),
    "position of the best degree": lambda train, test: list(test.values()).index(min(test.values())),
    "larger degree when two tie": lambda train, test: max(d for d in test if test[d] == min(test.values())),
    "Did you forget `return`": lambda train, test: None,
}


@pytest.mark.parametrize("answer", [choose_degree, choose_degree_min])
def test_choose_degree_right_answers_pass(answer, capsys):
    check_choose_degree(answer)
    check_choose_degree(answer, seed=42, cases=20)
    assert capsys.readouterr().out.count("✅") == 2


@pytest.mark.parametrize("mistake", WRONG_CHOICES)
def test_choose_degree_names_the_mistake(mistake):
    assert mistake in failure(check_choose_degree, WRONG_CHOICES[mistake])


def test_random_degree_cases_never_agree_with_the_training_error():
    for train, test in judge.lessons.mltheory._degree_cases(seed=7, cases=50)[5:]:
        assert min(train, key=lambda p: p[1])[0] != min(test, key=lambda p: p[1])[0]


# ---------------------------------------------------------------- Exercise 5: the neuron

def sigmoid(z):
    return 1 / (1 + np.exp(-z))


def neuron(inputs, weights, bias):
    return sigmoid(np.dot(inputs, weights) + bias)


def neuron_loop(inputs, weights, bias):
    total = bias
    for x, w in zip(inputs, weights):
        total = total + x * w
    return float(sigmoid(total))


WRONG_NEURONS = {
    "forgot the sigmoid": lambda x, w, b: np.dot(x, w) + b,
    "forgot the bias": lambda x, w, b: sigmoid(np.dot(x, w)),
    "added the bias after the sigmoid": lambda x, w, b: sigmoid(np.dot(x, w)) + b,
    "subtracted the bias": lambda x, w, b: sigmoid(np.dot(x, w) - b),
    "multiplied by the bias": lambda x, w, b: sigmoid(np.dot(x, w) * b),
    "wrong way round": lambda x, w, b: 1 / (1 + np.exp(np.dot(x, w) + b)),
    "sigmoid of each input": lambda x, w, b: np.sum(sigmoid(x * w)) + b,
    "instead of multiplying": lambda x, w, b: sigmoid(np.sum(x) + np.sum(w) + b),
    "should return a number": lambda x, w, b: sigmoid(x * w + b),
}


@pytest.mark.parametrize("answer", [neuron, neuron_loop])
def test_neuron_right_answers_pass(answer, capsys):
    check_neuron(answer)
    check_neuron(answer, seed=1618, cases=20)
    assert capsys.readouterr().out.count("✅") == 2


@pytest.mark.parametrize("mistake", WRONG_NEURONS)
def test_neuron_names_the_mistake(mistake):
    assert mistake in failure(check_neuron, WRONG_NEURONS[mistake])


def test_a_crash_is_reported_with_its_error():
    def crashes(inputs, weights, bias):
        return inputs[10]

    assert "IndexError" in failure(check_neuron, crashes)
