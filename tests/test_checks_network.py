"""The neural-network checkers on correct, wrong and unattempted answers (lesson 05)."""

import numpy as np
import pytest

from helpers.checks import CheckFailed
from helpers.checks.network import (
    check_choose_action,
    check_forward,
    check_gradient_step,
    check_network_agent,
    check_network_solved,
)


def sigmoid(x):
    return 1 / (1 + np.exp(-x))


def forward(weights, state):
    return float(sigmoid(weights["output"] @ np.tanh(weights["hidden"] @ state)))


def choose_action(weights, state):
    return int(forward(weights, state) > 0.5)


def stub(*args):
    raise NotImplementedError()


def fails(check, *args, match, **kwargs):
    with pytest.raises(CheckFailed, match=match):
        check(*args, **kwargs)


def balancing_weights():
    """A network that pushes the way angle + 0.25 x angular velocity points (Lesson 3's good rule)."""
    hidden = np.zeros((8, 4))
    hidden[0] = [0.0, 0.0, 1.0, 0.25]
    output = np.zeros(8)
    output[0] = 1.0
    return {"hidden": hidden, "output": output}


# --- forward -----------------------------------------------------------------------------------

def test_forward_correct(capsys):
    check_forward(forward)
    check_forward(forward, seed=2025, cases=30)
    assert capsys.readouterr().out.count("✅") == 2


def test_forward_returns_a_one_number_array():
    check_forward(lambda w, s: np.array([forward(w, s)]))


@pytest.mark.parametrize("wrong, match", [
    (lambda w, s: float(sigmoid(w["output"] @ (w["hidden"] @ s))), "left out tanh"),
    (lambda w, s: float(w["output"] @ np.tanh(w["hidden"] @ s)), "left out the sigmoid"),
    (lambda w, s: float(sigmoid(w["output"] @ sigmoid(w["hidden"] @ s))), "sigmoid in the hidden layer"),
    (lambda w, s: float(sigmoid(w["output"] @ np.maximum(w["hidden"] @ s, 0))), "ReLU"),
    (lambda w, s: 1 - forward(w, s), "chance of pushing LEFT"),
    (lambda w, s: float(np.tanh(w["output"] @ np.tanh(w["hidden"] @ s))), "np.tanh at the output"),
])
def test_forward_usual_mistakes(wrong, match):
    fails(check_forward, wrong, match=match)


def test_forward_other_wrong_answers():
    fails(check_forward, lambda w, s: forward(w, s) + 0.01, match="but the network gives")
    fails(check_forward, lambda w, s: np.tanh(w["hidden"] @ s), match=r"shape \(8,\)")
    fails(check_forward, lambda w, s: None, match="forget `return`")
    fails(check_forward, lambda w, s: w["hidden"].T @ s, match="Check the shapes")


def test_forward_stub():
    fails(check_forward, stub, match="Exercise 1 isn't done yet")


# --- choose_action -------------------------------------------------------------------------------

def test_choose_action_correct(capsys):
    check_choose_action(choose_action)
    check_choose_action(lambda w, s: np.int64(1 if forward(w, s) > 0.5 else 0), seed=99, cases=30)
    assert capsys.readouterr().out.count("✅") == 2


def test_choose_action_wrong():
    fails(check_choose_action, lambda w, s: int(forward(w, s) < 0.5), match="opposite every time")
    fails(check_choose_action, lambda w, s: forward(w, s), match="that is the chance, not an action")
    fails(check_choose_action, lambda w, s: forward(w, s) > 0.5, match=r"True/False")
    fails(check_choose_action, lambda w, s: 1, match="always returned 1")
    fails(check_choose_action, lambda w, s: int(w["hidden"][0] @ s > 0), match="should push")
    fails(check_choose_action, stub, match="Exercise 2 isn't done yet")


# --- gradient_step -------------------------------------------------------------------------------

def right_step(weights, gradients, learning_rate):
    return {name: weights[name] - learning_rate * gradients[name] for name in weights}


def in_place_step(weights, gradients, learning_rate):
    for name in weights:
        weights[name] -= learning_rate * gradients[name]
    return weights


def test_gradient_step_correct(capsys):
    check_gradient_step(right_step)
    check_gradient_step(right_step, seed=31, cases=12)
    assert capsys.readouterr().out.count("✅") == 2


@pytest.mark.parametrize("wrong, match", [
    (lambda w, g, lr: {n: w[n] + lr * g[n] for n in w}, "climbs uphill"),
    (lambda w, g, lr: {n: w[n] - g[n] for n in w}, "forgot the learning rate"),
    (lambda w, g, lr: {n: -lr * g[n] for n in w}, "returned only the step"),
    (lambda w, g, lr: {n: w[n] - g[n] / lr for n in w}, "divided by the learning rate"),
    (lambda w, g, lr: {"hidden": w["hidden"] - lr * g["hidden"], "output": w["output"]}, "left 'output' as it was"),
    (lambda w, g, lr: {"hidden": w["hidden"] - lr * g["hidden"]}, "no 'output'"),
    (in_place_step, "changed the weights it was given"),
    (lambda w, g, lr: in_place_step(w, g, lr) and None, "forget `return`.*changed the weights"),
    (lambda w, g, lr: w["hidden"] - lr * g["hidden"], "should return a dict"),
])
def test_gradient_step_usual_mistakes(wrong, match):
    fails(check_gradient_step, wrong, match=match)


def test_gradient_step_stub():
    fails(check_gradient_step, stub, match="Exercise 3 isn't done yet")


# --- the trained network -------------------------------------------------------------------------

def test_network_that_balances_passes_both_tiers(capsys):
    weights = balancing_weights()
    # Few games: every step is a question to the network (the lesson's tests play 10 + 20 per tier).
    check_network_agent(choose_action, weights, seeds=range(1000, 1003))
    check_network_solved(choose_action, weights, seeds=range(2000, 2003))
    assert capsys.readouterr().out.count("✅") == 2


# The weights that hill climbing with the angular velocity's weights held at 0 found (start seed 10,
# climbing seed 11, 10 training games, rounded): by its score alone this network earns the 150 tier
# (212.6 on the visible seeds, 234.5 and 227.6 on the hidden ones), which is why the judge probes it.
# benchmarks/thresholds_05.py (2026-12-19, at the lesson's defaults): such blind networks would earn
# 150 in 18 of 20 runs and 475 in 5 of 20 by their score; the probe fails all 20. A correct answer
# trained with 100 other seeds fails neither tier (0 of 100 each; its probe: 10 to 20 of 20 states change).
BLIND_CLIMBED = {
    "hidden": np.array([[1.4, -6.61, -0.5, 0.0], [-1.63, -0.67, 2.63, 0.0], [1.34, -5.35, 5.04, 0.0],
                        [0.06, 4.92, 2.26, 0.0], [1.45, -3.7, -3.11, 0.0], [-1.34, -1.22, -3.15, 0.0],
                        [-1.94, -5.07, -1.92, 0.0], [0.18, 0.98, 1.72, 0.0]]),
    "output": np.array([-6.63, 0.5, 6.83, 2.43, 3.08, 1.27, -0.22, 0.33]),
}
BLIND = r"(?s)never changes with the pole's angular velocity \(the 4th number.*"


def test_network_that_ignores_the_angular_velocity_fails_both_tiers():
    """The usual wrong answer: the weights from state[3] are zero (here the leaning agent, about 40)."""
    weights = balancing_weights()
    weights["hidden"][:, 3] = 0.0
    for seeds in (range(10), range(1000, 1020)):
        fails(check_network_agent, choose_action, weights, seeds=seeds, match=BLIND + "column 4 of weights")
    fails(check_network_solved, choose_action, weights, seeds=range(2000, 2020), match=BLIND + "all 0")


def test_network_that_ignores_the_angular_velocity_fails_even_when_it_scores_enough():
    """Hill climbing can partly make up for the missing number: the probe fails it, not the score."""
    import helpers

    env = helpers.make("CartPole-v1")
    assert helpers.evaluate(env, lambda s: choose_action(BLIND_CLIMBED, s), range(10)).mean() >= 150
    for seeds in (range(10), range(1000, 1020)):
        fails(check_network_agent, choose_action, BLIND_CLIMBED, seeds=seeds, match=BLIND + "are all 0")
    fails(check_network_solved, choose_action, BLIND_CLIMBED, seeds=range(2000, 2020), match=BLIND)


def test_choose_action_that_drops_the_angular_velocity_fails():
    """Weights that see it, but a choose_action that hides state[3] from the network."""
    def drops_it(weights, state):
        return choose_action(weights, np.array([state[0], state[1], state[2], 0.0]))

    fails(check_network_agent, drops_it, balancing_weights(), seeds=range(10),
          match=BLIND + "use the whole state")


def test_network_that_always_pushes_one_way_is_judged_by_its_score():
    always_left = {"hidden": np.zeros((8, 4)), "output": np.zeros(8)}  # chance 0.5: never above it, so 0
    fails(check_network_agent, choose_action, always_left, seeds=range(3), match="needs 150")


def test_network_agent_cannot_lower_the_target():
    weights = balancing_weights()
    weights["output"] *= -1  # pushes the wrong way: it sees every number but scores about 9
    fails(check_network_agent, choose_action, weights, seeds=range(10), target=10, match="needs 150")


def test_network_not_trained_yet():
    fails(check_network_agent, choose_action, None, match="Exercise 4 isn't done yet")
    fails(check_network_solved, choose_action, None, match="Exercise 4 isn't done yet")
    fails(check_network_agent, stub, balancing_weights(), match="isn't done yet")


def test_network_with_a_bad_action():
    fails(check_network_agent, lambda w, s: 2, balancing_weights(), match="does not accept")
