"""Lesson 05's checks as the judge runs them: the forward pass, the action, a gradient step, the agent.

The network is ``{"hidden": 8 x 4, "output": 8}``: hidden = tanh(hidden @ state), then the chance
of pushing right = sigmoid(output @ hidden). The cases are made here from ``seed`` (so hidden
tests use others), the student's functions only get plain numbers through the adapters of
:mod:`helpers.checks.network`, and the games an agent is scored on are played here.
"""

from __future__ import annotations

import math

import numpy as np

from helpers.checks.network import SHAPES
from judge.games import BETTER_THAN_LEANING, CARTPOLE_ACTIONS, SOLVED, CartPoleAverage
from judge.toolkit import Fail, Task
STATE_LIMITS = np.array([2.0, 1.5, 0.2, 2.0])  # typical sizes of CartPole's four numbers


def _sigmoid(x):
    return 1.0 / (1.0 + np.exp(-x))


def _relu(x):
    return np.maximum(x, 0.0)


def _chance(weights, state) -> float:
    return float(_sigmoid(weights["output"] @ np.tanh(weights["hidden"] @ state)))


# Each usual mistake as a whole wrong formula, with what to tell the student.
FORWARD_MISTAKES = {
    "it left out tanh in the hidden layer: each hidden neuron is np.tanh of its weighted sum":
        lambda w, s: _sigmoid(w["output"] @ (w["hidden"] @ s)),
    "it left out the sigmoid at the end, so the answer is not a chance from 0 to 1: "
    "return sigmoid(output weights @ hidden)":
        lambda w, s: w["output"] @ np.tanh(w["hidden"] @ s),
    "it used the sigmoid in the hidden layer too: the hidden neurons use np.tanh, only the output uses sigmoid":
        lambda w, s: _sigmoid(w["output"] @ _sigmoid(w["hidden"] @ s)),
    "it used ReLU (max with 0) in the hidden layer: this network's hidden neurons use np.tanh":
        lambda w, s: _sigmoid(w["output"] @ _relu(w["hidden"] @ s)),
    "it used np.tanh at the output: the output is sigmoid(...), a chance from 0 to 1":
        lambda w, s: np.tanh(w["output"] @ np.tanh(w["hidden"] @ s)),
    "it gives the chance of pushing LEFT: forward gives the chance of pushing right, "
    "sigmoid(output weights @ hidden), without 1 - ...":
        lambda w, s: 1.0 - _sigmoid(w["output"] @ np.tanh(w["hidden"] @ s)),
    "it used only the hidden layer's first neuron: multiply the output weights with all 8 hidden values (@)":
        lambda w, s: _sigmoid(w["output"][0] * np.tanh(w["hidden"][0] @ s)),
}


def _weights(rng, scale=1.0) -> dict[str, np.ndarray]:
    return {name: rng.normal(0.0, scale, size=shape).round(3) for name, shape in SHAPES.items()}


def _states(rng, n) -> list[np.ndarray]:
    return [rng.uniform(-STATE_LIMITS, STATE_LIMITS).round(3) for _ in range(n)]


def _example_weights() -> dict[str, np.ndarray]:
    """The lesson's worked example: neuron 1 follows the angle, neuron 2 the angular velocity."""
    hidden = np.zeros((8, 4))
    hidden[0, 2], hidden[1, 3] = 10.0, 1.0
    output = np.zeros(8)
    output[0], output[1] = 2.0, 2.0
    return {"hidden": hidden, "output": output}


def _plain(weights):
    return {name: value.tolist() for name, value in weights.items()}


def _shapes_hint(error) -> str:
    """What a crash in the network's arithmetic usually means."""
    if error.kind == "KeyError":
        return 'The weights are a dict with the keys "hidden" and "output".'
    if "shape" in error.message or "mismatch" in error.message or "aligned" in error.message:
        return ('Check the shapes: weights["hidden"] is 8 x 4 and the state has 4 numbers, so '
                'weights["hidden"] @ state gives 8 numbers; weights["output"] has 8.')
    return ""


class _NetworkTask(Task):
    crash_hint = staticmethod(_shapes_hint)


def _describe(returned) -> str:
    kind = returned.get("kind") if isinstance(returned, dict) else None
    if kind == "array":
        return f"a numpy array of shape {tuple(returned.get('shape', ()))}"
    if kind == "dict":
        return "a dict"
    if kind in ("NoneType", None):
        return "None"
    return f"{returned.get('value')!r} ({kind})"


def _number(returned, what: str) -> float:
    """The student's answer as one number, or a Fail that says what it was instead."""
    value, kind = returned.get("value"), returned.get("kind")
    if kind == "NoneType":
        raise Fail(f"{what} gave back None. Did you forget `return`? (print shows a value, "
                   "but only return hands it back.)")
    if kind == "array":
        if returned.get("shape") in ([1], [1, 1]) or returned.get("shape") == []:
            return float(value[0])
        raise Fail(f"{what} returned {_describe(returned)}, but it should return one number. "
                   'weights["output"] @ hidden gives one number when hidden has 8.')
    if kind in ("bool", "numpy bool"):
        raise Fail(f"{what} returned {value} (True/False), but it should return a number.")
    if type(value) not in (int, float):
        raise Fail(f"{what} returned {_describe(returned)}, but it should return a number.")
    return float(value)


def _case_text(weights, state) -> str:
    return (f"With the state {np.round(state, 3).tolist()} and weights whose hidden layer starts "
            f"{np.round(weights['hidden'][0], 2).tolist()} (first row)")


class Forward(_NetworkTask):
    """Exercise 1: ``forward(weights, state)`` = sigmoid(output @ tanh(hidden @ state))."""

    name = "network.Forward"

    def run(self, student):
        rng = np.random.default_rng(int(self.params.get("seed", 0)))
        example = _example_weights()
        cases = [(example, np.array([0.0, 0.0, 0.0, 0.0])), (example, np.array([0.1, -0.2, 0.05, -0.4]))]
        cases += [(_weights(rng), state) for state in _states(rng, int(self.params.get("cases", 12)))]
        answers = []
        for weights, state in cases:
            returned = student.call("forward", _plain(weights), state.tolist(), label="Your forward")
            got = _number(returned, "Your forward")
            answers.append(got)
            if not math.isfinite(got):
                raise Fail(f"{_case_text(weights, state)} your forward returned {got}: not a number you can use.")
        wrong = [i for i, (got, (w, s)) in enumerate(zip(answers, cases))
                 if not math.isclose(got, _chance(w, s), rel_tol=1e-6, abs_tol=1e-9)]
        if not wrong:
            return "Your forward pass gives the right chance of pushing right in every case."
        for mistake, formula in FORWARD_MISTAKES.items():
            if all(math.isclose(got, float(formula(w, s)), rel_tol=1e-6, abs_tol=1e-9)
                   for got, (w, s) in zip(answers, cases)):
                raise Fail(f"Your forward pass is not right yet: {mistake}.")
        i = wrong[0]
        weights, state = cases[i]
        outside = [a for a in answers if not 0.0 <= a <= 1.0]
        extra = (" Some answers were outside 0 to 1, so the last step cannot be the sigmoid."
                 if outside else "")
        raise Fail(f"{_case_text(weights, state)} your forward returned {answers[i]:.6g}, but the network gives "
                   f"{_chance(weights, state):.6g}.{extra} The recipe: hidden = np.tanh(weights['hidden'] @ state), "
                   "then sigmoid(weights['output'] @ hidden).")


class ChooseAction(_NetworkTask):
    """Exercise 2: ``choose_action(weights, state)`` is 1 (right) when the chance of right is above 1/2."""

    name = "network.ChooseAction"

    def run(self, student):
        rng = np.random.default_rng(int(self.params.get("seed", 0)) + 7)
        cases = []
        while len(cases) < int(self.params.get("cases", 12)) + 2:
            weights, state = _weights(rng), _states(rng, 1)[0]
            chance = _chance(weights, state)
            if abs(chance - 0.5) > 0.02 and (len(cases) % 2 == 0) == (chance > 0.5):  # right and left in turns
                cases.append((weights, state, chance))
        actions = []
        for weights, state, chance in cases:
            returned = student.call("choose_action", _plain(weights), state.tolist(), label="Your choose_action")
            value, kind = returned.get("value"), returned.get("kind")
            if kind == "NoneType":
                raise Fail("Your choose_action gave back None. Did you forget `return`?")
            if kind in ("float", "numpy float") and value is not None and 0 < value < 1:
                raise Fail(f"{_case_text(weights, state)} your choose_action returned {value:.3g}: that is the "
                           "chance, not an action. Return 1 (push right) when the chance is above 0.5, else 0.")
            if kind in ("bool", "numpy bool"):
                raise Fail(f"Your choose_action returned {value} (True/False). CartPole wants the whole number "
                           "1 (push right) or 0 (push left): for example int(chance > 0.5), or an if/else.")
            if kind not in ("int", "numpy int"):
                raise Fail(f"Your choose_action returned {_describe(returned)}, but it should return 0 or 1.")
            problem = CARTPOLE_ACTIONS.problem(int(value))
            if problem is not None:
                raise Fail(f"Your choose_action returned an action CartPole does not accept: {problem}")
            actions.append(int(value))
        wanted = [int(chance > 0.5) for _, _, chance in cases]
        if actions == wanted:
            return "Your network chooses the action its output says, in every case."
        if actions == [1 - a for a in wanted]:
            raise Fail("Your choose_action does the opposite every time: forward gives the chance of pushing "
                       "RIGHT, so return 1 when it is above 0.5 and 0 otherwise.")
        if len(set(actions)) == 1:
            raise Fail(f"Your choose_action always returned {actions[0]}: use forward(weights, state) and "
                       "return 1 when the chance of pushing right is above 0.5, else 0.")
        i = next(i for i, (a, b) in enumerate(zip(actions, wanted)) if a != b)
        weights, state, chance = cases[i]
        raise Fail(f"{_case_text(weights, state)} the network's chance of pushing right is {chance:.3f}, so it "
                   f"should push {'right (1)' if wanted[i] else 'left (0)'}, but your choose_action returned "
                   f"{actions[i]}. (If Exercise 1's check fails, fix forward first.)")


def _step_cases(seed: int, cases: int):
    rng = np.random.default_rng(seed + 11)
    fixed = [({"hidden": np.full((8, 4), 0.5), "output": np.ones(8)},
              {"hidden": np.full((8, 4), 2.0), "output": np.full(8, -1.0)}, 0.1)]
    for _ in range(cases):
        fixed.append((_weights(rng), _weights(rng), round(float(rng.uniform(0.01, 0.9)), 3)))
    return fixed


STEP_MISTAKES = {
    "it climbs uphill: it added learning_rate * gradient. The gradient points to where the mistake grows, "
    "so subtract it: weight - learning_rate * gradient": lambda w, g, lr: w + lr * g,
    "it forgot the learning rate: it took the whole gradient as its step. Multiply the gradient by "
    "learning_rate first": lambda w, g, lr: w - g,
    "it returned only the step, -learning_rate * gradient: start from the old weight, "
    "weight - learning_rate * gradient": lambda w, g, lr: -lr * g,
    "it returned only the step, learning_rate * gradient: the new weight is "
    "weight - learning_rate * gradient": lambda w, g, lr: lr * g,
    "it divided by the learning rate: multiply the gradient by it": lambda w, g, lr: w - g / lr,
}


class GradientStep(_NetworkTask):
    """Exercise 3: ``gradient_step(weights, gradients, learning_rate)`` returns new weights, w - lr * g."""

    name = "network.GradientStep"

    def run(self, student):
        results = []
        for weights, gradients, lr in _step_cases(int(self.params.get("seed", 0)), int(self.params.get("cases", 6))):
            results.append((weights, gradients, lr, _stepped_weights(student, weights, gradients, lr)))
        wrong = [r for r in results
                 if not all(np.allclose(r[3][n], r[0][n] - r[2] * r[1][n], rtol=1e-9, atol=1e-9) for n in SHAPES)]
        if not wrong:
            return "Your gradient step moves every weight a small step downhill, and keeps the old weights."
        raise _wrong_step(results, wrong[0])


def _stepped_weights(student, weights, gradients, lr) -> dict[str, np.ndarray]:
    """The new weights the student's gradient_step returns for one case, as arrays of the weights' shapes."""
    answer = student.call("gradient_step", _plain(weights), _plain(gradients), lr, label="Your gradient_step")
    after = answer.get("given_after", {})
    changed = [name for name in SHAPES
               if not np.allclose(np.array(after.get(name), dtype=float), weights[name], rtol=0, atol=1e-12)]
    if answer.get("kind") == "NoneType":
        hint = (" It changed the weights it was given instead: make a new dict, for example "
                "{name: ... for name in weights}, and return it." if changed else "")
        raise Fail(f"Your gradient_step gave back None. Did you forget `return`?{hint}")
    if answer.get("kind") != "dict":
        raise Fail(f"Your gradient_step returned {_describe(answer)}, but it should return a dict of new "
                   'weights with the same names: {"hidden": ..., "output": ...}.')
    new = answer.get("weights", {})
    missing = [name for name in SHAPES if name not in new]
    if missing:
        raise Fail(f"The weights your gradient_step returned have no {missing[0]!r}: step every weight, "
                   f"and keep their names ({', '.join(map(repr, SHAPES))}).")
    arrays = _step_arrays(new)
    if changed:
        raise Fail(f"Your gradient_step changed the weights it was given ({changed[0]!r}). Leave them as "
                   "they were and return new ones: weights[name] - learning_rate * gradients[name] makes "
                   "a new array (-= would change the old one). Hill climbing needs the old weights kept.")
    return arrays


def _step_arrays(new) -> dict[str, np.ndarray]:
    """Each of the returned weights as an array of numbers of its weight's shape."""
    arrays = {}
    for name, shape in SHAPES.items():
        try:
            arrays[name] = np.array(new[name], dtype=float)
        except (TypeError, ValueError):
            raise Fail(f"Your gradient_step's {name!r} is not an array of numbers.") from None
        if arrays[name].shape != shape:
            raise Fail(f"Your gradient_step's {name!r} has the shape {arrays[name].shape}, but the weights "
                       f"have {shape}: each weight moves by its own gradient, so the shape stays the same.")
    return arrays


def _wrong_step(results, wrong) -> Fail:
    """What the wrong steps were: a usual mistake made in every case, a weight never moved, or the first wrong one."""
    for mistake, formula in STEP_MISTAKES.items():
        if all(np.allclose(r[3][n], formula(r[0][n], r[1][n], r[2]), rtol=1e-9, atol=1e-9)
               for r in results for n in SHAPES):
            return Fail(f"Your gradient step is not right yet: {mistake}.")
    for name in SHAPES:
        if all(np.allclose(r[3][name], r[0][name], rtol=0, atol=1e-12) for r in results):
            return Fail(f"Your gradient_step left {name!r} as it was: every weight moves, "
                        "weights[name] - learning_rate * gradients[name] for each name.")
    weights, gradients, lr, arrays = wrong
    name = next(n for n in SHAPES if not np.allclose(arrays[n], weights[n] - lr * gradients[n]))
    index = np.unravel_index(np.argmax(np.abs(arrays[name] - (weights[name] - lr * gradients[name]))),
                             weights[name].shape)
    where = f"{name}{list(map(int, index))}"
    return Fail(f"With learning_rate={lr}: weight {where} was {weights[name][index]:g} and its gradient "
                f"{gradients[name][index]:g}, so the new weight is {weights[name][index]:g} - {lr} x "
                f"{gradients[name][index]:g} = {weights[name][index] - lr * gradients[name][index]:.6g}, but "
                f"yours is {arrays[name][index]:.6g}.")


def _network_actions(student, asked) -> list[int]:
    """The network's actions for ``[(game number, state), ...]``, asked in one round trip, and checked."""
    actions = student.call_many([("policy", (np.asarray(state, dtype=np.float32),)) for _, state in asked],
                                label="choose_action")
    for action in actions:
        problem = CARTPOLE_ACTIONS.problem(action)
        if problem is not None:
            raise Fail(f"Your network chose an action CartPole does not accept: {problem}")
    return actions


def _hidden_weights(student):
    """The hidden layer's weights as a float array, or None if they are not a table of numbers."""
    weights = student.call("weights", label="Reading your weights")
    try:
        return np.array(weights["hidden"], dtype=float)
    except (KeyError, TypeError, ValueError, IndexError):
        return None


def _ignored_inputs(student) -> list[str]:
    """The inputs whose weights are all zero: the network cannot see them."""
    hidden = _hidden_weights(student)
    if hidden is None:  # no readable weights: the scores say enough
        return []
    if hidden.ndim != 2 or hidden.shape[1] != 4:
        return []
    names = ("the cart's position (state[0])", "the cart's velocity (state[1])", "the pole's angle (state[2])",
             "the angular velocity (state[3])")
    return [names[i] for i in range(4) if np.allclose(hidden[:, i], 0.0)]


# The probe of the usual wrong answer, a network that ignores the angular velocity: states in which
# the pole is nearly balanced, each asked again with only the angular velocity (state[3]) changed.
# A network that balances changes its choice with it in most of them; one that cannot see it never
# does (the measurements: benchmarks/README.md, "Lesson 05").
PROBE_STATES = 20
PROBE_LIMITS = np.array([1.0, 1.0, 0.1, 0.0])  # cart position, cart velocity, pole angle; state[3] varies
PROBE_SPEEDS = (-2.0, -1.5, -1.0, -0.5, -0.25, 0.0, 0.25, 0.5, 1.0, 1.5, 2.0)


def probe_states(seed: int) -> list[np.ndarray]:
    """The probe's states (made from ``seed``, so hidden tests ask other ones), angular velocity 0."""
    rng = np.random.default_rng(int(seed) + 5050)
    return [rng.uniform(-PROBE_LIMITS, PROBE_LIMITS).round(3) for _ in range(PROBE_STATES)]


def angular_velocity_probe(act, seed: int) -> tuple[int, int]:
    """Ask ``act(state)`` in the probe's states with every angular velocity of ``PROBE_SPEEDS``.

    Returns ``(states whose choice changes with the angular velocity, different choices in all)``:
    ``(0, 2)`` is a network that ignores the angular velocity; ``(0, 1)`` one that always pushes
    the same way, whatever the state (its score says enough).
    """
    changes, seen = 0, set()
    for state in probe_states(seed):
        choices = set()
        for speed in PROBE_SPEEDS:
            asked = state.copy()
            asked[3] = speed
            choices.add(act(asked))
        changes += len(choices) > 1
        seen |= choices
    return changes, len(seen)


def _zero_column(student, column: int) -> bool:
    hidden = _hidden_weights(student)
    if hidden is None:  # no readable weights: the probe says enough
        return False
    return hidden.ndim == 2 and hidden.shape[1] == 4 and bool(np.allclose(hidden[:, column], 0.0))


BLIND_MESSAGE = (
    "Your network's choice never changes with the pole's angular velocity (the 4th number of the state, "
    "state[3]): in {states} states that differed only in it, from {low:g} to {high:g}, it always pushed the "
    "same way. So it cannot see where the pole is going, and a network that balances needs to. {cause}")
BLIND_CAUSES = {
    True: "Its weights from the angular velocity (column 4 of weights['hidden']) are all 0: let hill climbing "
          "change every weight (a noisy copy adds noise to the whole of each array), and start from weights "
          "that are not 0 there.",
    False: "Check that your noisy copies change every weight, and that choose_action and forward use the "
           "whole state (all 4 numbers).",
}


class _Average(CartPoleAverage):
    def player(self, student, seeds):
        def act_many(asked):
            return _network_actions(student, asked)

        changes, choices = angular_velocity_probe(lambda state: act_many([(0, state)])[0], seeds[0])
        if changes == 0 and choices > 1:
            raise Fail(BLIND_MESSAGE.format(states=PROBE_STATES, low=min(PROBE_SPEEDS), high=max(PROBE_SPEEDS),
                                            cause=BLIND_CAUSES[_zero_column(student, 3)]))
        return act_many

    def also(self, student) -> str:
        blind = _ignored_inputs(student)
        if "the angular velocity (state[3])" in blind:
            return (" Your network's weights from the angular velocity (column 4 of weights['hidden']) "
                    "are all 0, so it cannot see where the pole is going: let hill climbing change them too.")
        return f" Your network's weights from {blind[0]} are all 0, so it cannot see it." if blind else ""


class Agent(_Average):
    """The network's average over the seeded games reaches the target (150 unless a test asks for more)."""

    name = "network.Agent"
    target = BETTER_THAN_LEANING
    too_low = ("Your network averaged {mean:.1f} over {games} games (worst {worst:g}, best {best:g}); it needs "
               "{target} or more. Train it for more rounds, or try another noise size, and look at its learning "
               "curve: does the best score still go up at the end?")
    praise = "Your network averaged {mean:.1f} over {games} games it never trained on (target {target})."


class Solved(_Average):
    """CartPole counts as solved at an average of 475 or more."""

    name = "network.Solved"
    target = SOLVED
    too_low = ("Your network averaged {mean:.1f} over {games} games (worst {worst:g}); CartPole is solved at "
               "{target}. A network that scores 500 on its few training games may still drop new ones: score "
               "each try on more games, or let it train for more rounds.")
    praise = "Solved! Your network averaged {mean:.1f} over {games} new games (CartPole is solved at {target})."
