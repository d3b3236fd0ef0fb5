"""The Mountain Car checkers (lesson 06) on correct, wrong and unattempted answers."""

import math
import random

import numpy as np
import pytest

from helpers.checks import CheckFailed
from helpers.checks.mountaincar import (
    check_continuous_random_agent,
    check_random_agent,
    check_swing_agent,
    check_to_box,
)
from judge.lessons.mountaincar import EXACT_CASES, right_boxes


def make_agent(policy):
    class Agent:
        def __init__(self, env):
            self.env = env

        def get_action(self, state):
            return policy(self, state)

    return Agent


def stub(self, state):
    raise NotImplementedError()


def fails(check, *args, match, **kwargs):
    with pytest.raises(CheckFailed, match=match):
        check(*args, **kwargs)


# --- Exercise 1: the discrete random agent -----------------------------------------------------

def test_random_agent_correct(capsys):
    check_random_agent(make_agent(lambda self, state: self.env.action_space.sample()))
    check_random_agent(make_agent(lambda self, state: random.randint(0, 2)), seeds=range(100, 103))
    assert capsys.readouterr().out.count("✅") == 2


def test_random_agent_constant_is_named():
    fails(check_random_agent, make_agent(lambda self, state: 2), match=r"chose 2 \(accelerate right\) every time")


def test_random_agent_missing_an_action():
    fails(check_random_agent, make_agent(lambda self, state: random.randint(0, 1)),
          match=r"never chose 2 \(accelerate right\)")


def test_random_agent_invalid_actions():
    fails(check_random_agent, make_agent(lambda self, state: random.randint(1, 3)), match="3 .* out of range")
    fails(check_random_agent, make_agent(lambda self, state: [random.randint(0, 2)]), match=r"\(a list\)")
    fails(check_random_agent, make_agent(lambda self, state: None), match="forget to `return`")


def test_random_agent_that_follows_the_state_fails():
    fails(check_random_agent, make_agent(lambda self, state: [0, 1, 2][int(state[0] * 1000) % 3]),
          match="same answer every time")


def test_random_agent_lopsided():
    coin = random.Random(3)
    fails(check_random_agent, make_agent(lambda self, state: 2 if coin.random() < 0.6 else coin.randint(0, 1)),
          match=r"chose 2 \(accelerate right\) [56]\d% of the time")


def test_random_agent_stub():
    fails(check_random_agent, make_agent(stub), match="Exercise 1 isn't done yet")


# --- Exercise 2: the continuous random agent ---------------------------------------------------

def test_continuous_random_agent_correct(capsys):
    class Uniform:
        def __init__(self, env):
            self.low, self.high = env.action_space.low, env.action_space.high
            self.rng = np.random.default_rng()

        def get_action(self, state):
            return self.rng.uniform(self.low, self.high)

    check_continuous_random_agent(Uniform)
    check_continuous_random_agent(make_agent(lambda self, state: self.env.action_space.sample()))
    check_continuous_random_agent(make_agent(lambda self, state: [random.uniform(-1, 1)]), seeds=range(100, 102))
    assert capsys.readouterr().out.count("✅") == 3


def test_continuous_bare_number_is_a_shape_mistake():
    fails(check_continuous_random_agent, make_agent(lambda self, state: random.uniform(-1, 1)),
          match=r"\(a decimal number\).*a list of 1 decimal number between -1.0 and 1.0: put the number in a list")


def test_continuous_wrong_shape():
    fails(check_continuous_random_agent, make_agent(lambda self, state: [random.uniform(-1, 1), 0.0]),
          match=r"\(a list\), but this game wants a list of 1 decimal number")


def test_continuous_out_of_bounds():
    fails(check_continuous_random_agent, make_agent(lambda self, state: [random.uniform(-2, 2)]),
          match=r"out of range: this game wants a list of 1 decimal number between -1.0 and 1.0")


def test_continuous_constant_and_few_values():
    fails(check_continuous_random_agent, make_agent(lambda self, state: [0.5]), match=r"chose \[0.5\] every time")
    fails(check_continuous_random_agent, make_agent(lambda self, state: [random.choice([-1.0, 1.0])]),
          match="only 2 different numbers")


def test_continuous_one_sided_or_bunched():
    fails(check_continuous_random_agent, make_agent(lambda self, state: [random.random()]), match="never pushed left")
    fails(check_continuous_random_agent, make_agent(lambda self, state: [random.uniform(-0.3, 0.3)]),
          match="never pushed left hard")
    random.seed(2026)  # the agents draw from Python's random: the same draws every run
    # u ** 5 puts 6.5% of pushes in each outer half (the check wants 10% to 40%) and 43.5% in each inner
    # one; u ** 3 gave 10.3% and 39.7%, inside the check's bounds in about 1 run in 8
    skewed = make_agent(lambda self, state: [random.uniform(-1, 1) ** 5])
    fails(check_continuous_random_agent, skewed, match=r"of your agent's actions were between .* about 25%")


def test_continuous_stub():
    fails(check_continuous_random_agent, make_agent(stub), match="Exercise 2 isn't done yet")


# --- Exercise 3: the swinging agent ------------------------------------------------------------

def test_swing_agent_correct(capsys):
    check_swing_agent(make_agent(lambda self, state: 2 if state[1] >= 0 else 0))
    check_swing_agent(make_agent(lambda self, state: 2 if state[1] > 0 else 0), seeds=range(1000, 1020))
    out = capsys.readouterr().out
    assert "reached the flag in all 10 games" in out and "all 20 games" in out


def test_swing_by_position_fails_and_says_why():
    fails(check_swing_agent, make_agent(lambda self, state: 2 if state[0] < -0.5 else 0),
          match=r"reached the flag in 0 of 10 games.*decides by where the car is, not by where it is going")


def test_swing_full_throttle_fails():
    fails(check_swing_agent, make_agent(lambda self, state: 2), match="only ever accelerated right")


def test_swing_backwards_fails():
    fails(check_swing_agent, make_agent(lambda self, state: 0 if state[1] > 0 else 2),
          match="pushed against the way the car was rolling")


def test_swing_that_never_pushes_left_fails():
    fails(check_swing_agent, make_agent(lambda self, state: 2 if state[1] > 0 else 1), seeds=range(10),
          match=r"reached the flag in 6 of 10 games.*never accelerated left")


def test_swing_invalid_action():
    fails(check_swing_agent, make_agent(lambda self, state: state[1] > 0), match="True/False")


def test_swing_stub_and_bad_init():
    fails(check_swing_agent, make_agent(stub), match="Exercise 3 isn't done yet")

    class NoEnv:
        def __init__(self):
            pass

    fails(check_swing_agent, NoEnv, match=r"NoEnv\(env\)")


def test_an_agent_cannot_move_its_flag():
    class MovesFlag:
        def __init__(self, env):
            env.unwrapped.goal_position = -0.6
            self.env = env

        def get_action(self, state):
            return 2 if state[0] < -0.5 else 0

    fails(check_swing_agent, MovesFlag, match="reached the flag in 0 of 10")


# --- Exercise 4: the box function --------------------------------------------------------------

def to_box(value, low, high, boxes):
    width = (high - low) / boxes
    return min(max(math.floor((value - low) / width), 0), boxes - 1)


def to_box_other_way(value, low, high, boxes):  # multiplies first: differs from to_box on some edges
    box = int((value - low) * boxes / (high - low)) if value >= low else 0
    return box if box < boxes else boxes - 1


def test_to_box_correct(capsys):
    check_to_box(to_box)
    check_to_box(to_box_other_way)
    check_to_box(to_box, seed=2026, cases=[(0.6, -1.2, 0.6, 18), (30.0, 20.0, 30.0, 2)])
    check_to_box(lambda v, lo, hi, n: np.int64(to_box(v, lo, hi, n)))  # a numpy whole number is fine
    assert capsys.readouterr().out.count("✅") == 4


def test_to_box_top_value_off_by_one():
    def top(value, low, high, boxes):
        return max(math.floor((value - low) / ((high - low) / boxes)), 0) if value < high else boxes
    fails(check_to_box, top, match=r"to_box\(10.0, 0.0, 10.0, 5\) should give 4, but gave 5: the top value 10 "
                                   r"itself belongs in the last box, 4: .* no box 5")

    def clips_to_boxes(value, low, high, boxes):
        return min(max(math.floor((value - low) / ((high - low) / boxes)), 0), boxes)
    fails(check_to_box, clips_to_boxes, match=r"to_box\(10.0, 0.0, 10.0, 5\) should give 4, but gave 5: the top value")


def test_to_box_no_clipping():
    def unclipped(value, low, high, boxes):
        return math.floor((value - low) / ((high - low) / boxes))
    fails(check_to_box, unclipped, match=r"to_box\(12.0, 0.0, 10.0, 5\) should give 4, but gave 6: 12 is above the "
                                         r"range .* Clip .* and the top value itself")

    def clips_only_the_top(value, low, high, boxes):
        return min(math.floor((value - low) / ((high - low) / boxes)), boxes - 1)
    fails(check_to_box, clips_only_the_top, match=r"-3 is below the range 0 to 10, so it goes in the first box, 0")


@pytest.mark.parametrize("mistake, words", [
    (lambda v, lo, hi, n: min(max(math.floor((v - lo) / ((hi - lo) / (n - 1))), 0), n - 1), "(high - low) / boxes"),
    (lambda v, lo, hi, n: min(max(math.floor((v - lo) / (hi / n)), 0), n - 1), "starts at low, not at 0"),
    (lambda v, lo, hi, n: min(max(math.floor(v / ((hi - lo) / n)), 0), n - 1), "subtract low"),
    (lambda v, lo, hi, n: min(max(round((v - lo) / ((hi - lo) / n)), 0), n - 1), "round down"),
    (lambda v, lo, hi, n: to_box(v, lo, hi, n) + 1, "numbered from 0"),
])
def test_to_box_names_the_mistake(mistake, words):
    with pytest.raises(CheckFailed) as caught:
        check_to_box(mistake)
    assert words in str(caught.value) and "should give" in str(caught.value)


def test_to_box_wrong_kinds():
    fails(check_to_box, lambda v, lo, hi, n: float(to_box(v, lo, hi, n)), match="a decimal number.*int")
    fails(check_to_box, lambda v, lo, hi, n: None, match="did not `return`")
    fails(check_to_box, lambda v, lo, hi, n: [to_box(v, lo, hi, n)], match="one whole number")


def test_to_box_stub():
    def unfinished(value, low, high, boxes):
        raise NotImplementedError()
    fails(check_to_box, unfinished, match="Exercise 4 isn't done yet")


def test_the_answer_key_keeps_its_own_rules():
    assert right_boxes(10.0, 0.0, 10.0, 5) == {4} and right_boxes(2.0, 0.0, 10.0, 5) == {1}
    assert right_boxes(-3.0, 0.0, 10.0, 5) == {0} and right_boxes(12.0, 0.0, 10.0, 5) == {4}
    assert right_boxes(0.0, -0.07, 0.07, 14) == {6, 7}  # an edge whose arithmetic is not exact: either neighbour
    assert all(len(right_boxes(*case)) == 1 for case in EXACT_CASES[:13])


def test_help_shows_no_answer():
    import pydoc

    import helpers.checks.mountaincar as module

    text = pydoc.render_doc(module)
    for answer in ("action_space.sample()", "state[1]", "(high - low) / boxes", "boxes - 1", "uniform("):
        assert answer not in text, answer
