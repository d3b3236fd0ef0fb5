"""The Lunar Lander checkers pass right answers, fail stubs kindly and name the usual mistakes."""

import numpy as np
import pytest
from gymnasium.envs.box2d import lunar_lander
from gymnasium.envs.box2d.lunar_lander import heuristic

from helpers.checks import CheckFailed
from helpers.checks.lunar import (check_lander_agent, check_lander_update, check_pilot, check_pilot_positive,
                                  check_pilot_solved, check_trained_lander)
from helpers.episodes import Experience


def stub(*args, **kwargs):
    raise NotImplementedError()


# ---------------------------------------------------------------- Exercise 1: the pilot, in tiers

def good_rule(state):
    x, height, x_speed, y_speed, angle, turning, left_leg, right_leg = state
    if left_leg or right_leg:
        return 0
    tilt = angle - np.clip(0.5 * x + x_speed, -0.4, 0.4) + turning
    safe = -0.1 - 0.5 * height
    if y_speed < safe and abs(tilt) < 0.3:
        return 2
    if tilt > 0.05:
        return 3
    if tilt < -0.05:
        return 1
    return 2 if y_speed < safe else 0


def ignores_the_angle(state):  # brakes when it falls fast, never turns: it tips over and crashes
    return 2 if state[3] < -0.1 - 0.5 * state[1] else 0


def upright_only(state):  # keeps upright and brakes, but never aims for the pad
    if state[6] or state[7]:
        return 0
    tilt = state[4] + 0.5 * state[5]
    if tilt > 0.1:
        return 3
    if tilt < -0.1:
        return 1
    return 2 if state[3] < -0.3 else 0


def pilot_class(rule):
    class Pilot:
        def __init__(self, env):
            self.env = env

        def get_action(self, state):
            return rule(state)

    return Pilot


def test_a_good_pilot_passes_every_tier(capsys):
    for check in (check_pilot, check_pilot_positive, check_pilot_solved):
        check(pilot_class(good_rule), seeds=range(5))
    assert capsys.readouterr().out.count("✅") == 3


def test_a_pilot_that_ignores_the_angle_fails_the_first_tier():
    with pytest.raises(CheckFailed, match=r"averaged -2\d\d\.\d over 10 games.*needs -120 or more"):
        check_pilot(pilot_class(ignores_the_angle))


def test_a_pilot_that_never_fires_fails_the_first_tier():
    with pytest.raises(CheckFailed, match="needs -120 or more"):
        check_pilot(pilot_class(lambda state: 0))


def test_an_upright_pilot_passes_the_first_tier_only(capsys):
    check_pilot(pilot_class(upright_only))
    with pytest.raises(CheckFailed, match="needs an average above 0"):
        check_pilot_positive(pilot_class(upright_only))


def test_a_pilot_with_a_wrong_action_is_told_the_actions():
    with pytest.raises(CheckFailed, match="does not accept"):
        check_pilot(pilot_class(lambda state: 4), seeds=range(1))


def test_the_pilot_stub_is_friendly():
    with pytest.raises(CheckFailed, match="Exercise 1 isn't done yet"):
        check_pilot(pilot_class(stub), seeds=range(1))


# ---------------------------------------------------------------- Exercise 2: the Q update

def q_update(q, experience, learning_rate, discount):
    state, action, next_state, reward, terminated = experience
    target = reward if terminated else reward + discount * np.max(q[next_state])
    q[state, action] += learning_rate * (target - q[state, action])


def looks_ahead_from_the_end(q, experience, learning_rate, discount):
    state, action, next_state, reward, terminated = experience
    q[state, action] += learning_rate * (reward + discount * np.max(q[next_state]) - q[state, action])


def never_looks_ahead(q, experience, learning_rate, discount):
    state, action, next_state, reward, terminated = experience
    q[state, action] += learning_rate * (reward - q[state, action])


def test_the_right_update_passes(capsys):
    check_lander_update(q_update)
    check_lander_update(q_update, seed=1969, cases=30)
    assert capsys.readouterr().out.count("✅") == 2


@pytest.mark.parametrize("wrong, message", [(looks_ahead_from_the_end, "looked ahead at a terminal step"),
                                            (never_looks_ahead, "never looks ahead")])
def test_a_wrong_update_is_named(wrong, message):
    with pytest.raises(CheckFailed, match=message):
        check_lander_update(wrong)


def test_the_update_stub_is_friendly():
    with pytest.raises(CheckFailed, match="Exercise 2 isn't done yet"):
        check_lander_update(stub)


# ---------------------------------------------------------------- Exercise 3: the agent and its boxes

CHOSEN = [(1, 0.0, 1.0, 2), (4, -0.2, 0.2, 3), (5, -0.2, 0.2, 3), (2, -0.2, 0.2, 3), (3, -0.5, 0.0, 3)]
ROWS = 162


def to_box(value, low, high, boxes):
    return min(max(int(np.floor((value - low) / (high - low) * boxes)), 0), boxes - 1)


def state_of(observation):
    row = 0
    for index, low, high, boxes in CHOSEN:
        row = row * boxes + to_box(observation[index], low, high, boxes)
    return row


def epsilon_greedy(q_values, epsilon, rng):
    if rng.random() < epsilon:
        return int(rng.integers(len(q_values)))
    return int(rng.choice(np.flatnonzero(q_values == np.max(q_values))))


class LanderAgent:
    def __init__(self, learning_rate=0.1, discount=0.99, epsilon=1.0, epsilon_decay=0.98, epsilon_min=0.05, seed=0):
        self.learning_rate, self.discount = learning_rate, discount
        self.epsilon, self.epsilon_decay, self.epsilon_min = epsilon, epsilon_decay, epsilon_min
        self.q = np.zeros((ROWS, 4))
        self.rng = np.random.default_rng(seed)

    def get_action(self, observation):
        return epsilon_greedy(self.q[state_of(observation)], self.epsilon, self.rng)

    def train(self, experience):
        observation, action, next_observation, reward, terminated = experience
        q_update(self.q, Experience(state_of(observation), action, state_of(next_observation), reward, terminated),
                 self.learning_rate, self.discount)

    def reduce_greediness(self):
        self.epsilon = max(self.epsilon * self.epsilon_decay, self.epsilon_min)


class WrongBox(LanderAgent):  # learns in the row of the state it landed in
    def train(self, experience):
        observation, action, next_observation, reward, terminated = experience
        row = state_of(next_observation)
        q_update(self.q, Experience(row, action, row, reward, terminated), self.learning_rate, self.discount)


class SwappedColumns(LanderAgent):  # one column too many and the action shifted by one
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.q = np.zeros((ROWS, 5))


class NoDecay(LanderAgent):
    def reduce_greediness(self):
        pass


class IgnoresSeed(LanderAgent):
    def __init__(self, **kwargs):
        super().__init__(**{**kwargs, "seed": 0})


def test_the_right_agent_passes(capsys):
    check_lander_agent(LanderAgent, state_of)
    check_lander_agent(LanderAgent, state_of, seed=12)
    assert capsys.readouterr().out.count("✅") == 2


@pytest.mark.parametrize("agent_class, message", [
    (WrongBox, "that is the row of next_state"),
    (SwappedColumns, "4 columns"),
    (NoDecay, "reduce_greediness"),
    (IgnoresSeed, "ignores its seed"),
])
def test_a_wrong_agent_is_named(agent_class, message):
    with pytest.raises(CheckFailed, match=message):
        check_lander_agent(agent_class, state_of)


@pytest.mark.parametrize("wrong_state_of, message", [
    (lambda o: state_of(o) + ROWS, "has rows 0 to 161"),
    (lambda o: (to_box(o[4], -0.2, 0.2, 3), to_box(o[5], -0.2, 0.2, 3)), "one whole number"),
    (lambda o: float(state_of(o)), "decimal number"),
    (lambda o: None, "did not `return`"),
    (lambda o: 0, "the same row"),
])
def test_a_wrong_state_of_is_named(wrong_state_of, message):
    class UsesIt(LanderAgent):
        def get_action(self, observation):
            return epsilon_greedy(self.q[int(wrong_state_of(observation) or 0) % ROWS], self.epsilon, self.rng)

    with pytest.raises(CheckFailed, match=message):
        check_lander_agent(UsesIt, wrong_state_of)


def test_the_agent_stub_is_friendly():
    with pytest.raises(CheckFailed, match="Exercise 3 isn't done yet"):
        check_lander_agent(stub, state_of)
    with pytest.raises(CheckFailed, match="Exercise 3 isn't done yet"):
        check_lander_agent(LanderAgent, state_of, stub, CHOSEN)


def test_the_right_agent_passes_with_its_to_box_and_boxes(capsys):
    check_lander_agent(LanderAgent, state_of, to_box, CHOSEN)
    check_lander_agent(LanderAgent, state_of, to_box, CHOSEN, seed=12)
    assert capsys.readouterr().out.count("✅") == 4  # to_box, then the agent, each time


def adds_the_boxes(observation):  # row + box instead of row * boxes + box: most boxes share a row
    row = 0
    for index, low, high, boxes in CHOSEN:
        row = row + to_box(observation[index], low, high, boxes)
    return row


def one_past_the_top(value, low, high, boxes):  # a value at high gets box `boxes`, one too many
    return int((value - low) / (high - low) * boxes) if value < high else boxes


def test_boxes_that_share_a_row_are_named():
    class UsesIt(LanderAgent):
        def get_action(self, observation):
            return epsilon_greedy(self.q[adds_the_boxes(observation)], self.epsilon, self.rng)

    with pytest.raises(CheckFailed, match=r"row = row \* boxes \+ box \(not row \+ box\)"):
        check_lander_agent(UsesIt, adds_the_boxes, to_box, CHOSEN)


def test_a_wrong_to_box_is_named_before_the_rows():
    with pytest.raises(CheckFailed, match="to_box") as failure:
        check_lander_agent(LanderAgent, state_of, one_past_the_top, CHOSEN)
    assert "ROWS" not in str(failure.value)


@pytest.mark.parametrize("chosen, message", [
    ([(9, 0.0, 1.0, 2)], "index 9, but the state has 8 values"),
    ([(1, 1.0, 0.0, 2)], "low must be below high"),
    ([(1, 0.0, 1.0, 1)], "one box tells the agent nothing"),
    ([(4, -0.2, 0.2, 3), (4, -0.1, 0.1, 3)], "index 4 appears 2 times"),
    ([(1, 0.0, 1.0)], "should be a list of \\(index, low, high, boxes\\)"),
    ([(1, 0.0, 1.0, 2), (4, -0.2, 0.2, 3)] + CHOSEN[2:] + [(0, -1.0, 1.0, 2)], "ROWS should be the product"),
])
def test_wrong_boxes_are_named(chosen, message):
    with pytest.raises(CheckFailed, match=message):
        check_lander_agent(LanderAgent, state_of, to_box, chosen)


def test_a_table_too_big_to_learn_is_named_without_reading_it():
    class Huge(LanderAgent):
        def __init__(self, **kwargs):
            super().__init__(**kwargs)
            self.q = np.zeros((10 ** 8, 4))  # 3.2 GB if anything read it all

    with pytest.raises(CheckFailed, match="100,000,000 rows: .* most rows would never be visited"):
        check_lander_agent(Huge, state_of)
    agent = Huge()
    agent.q[0, 0] = 1.0
    with pytest.raises(CheckFailed, match="100,000,000 rows"):
        check_trained_lander(agent, Huge)


def test_a_train_that_forgets_state_of_is_told_to_use_it():
    class RawObservations(LanderAgent):
        def train(self, experience):
            q_update(self.q, experience, self.learning_rate, self.discount)

    with pytest.raises(CheckFailed, match="turn both observations into rows with state_of") as failure:
        check_lander_agent(RawObservations, state_of)
    assert "self.actions" not in str(failure.value)


# ---------------------------------------------------------------- Exercise 3: the trained agent

class FliesLikeThePilot(LanderAgent):
    """Stands in for a well-trained agent (training one takes too long for a unit test)."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.q[0, 0] = 1.0

    def get_action(self, observation):
        return good_rule(observation) if self.epsilon == 0 else super().get_action(observation)


class FliesAtRandom(FliesLikeThePilot):
    def get_action(self, observation):
        return int(self.rng.integers(4))


def test_a_trained_agent_passes(capsys):
    check_trained_lander(FliesLikeThePilot(), FliesLikeThePilot, seeds=range(3))
    assert "✅" in capsys.readouterr().out


def test_an_agent_no_better_than_random_fails():
    with pytest.raises(CheckFailed, match="needs a median of -100 or more"):
        check_trained_lander(FliesAtRandom(), FliesAtRandom, seeds=range(10))


class NeverFires(FliesLikeThePilot):
    def get_action(self, observation):
        return 0


def test_an_agent_that_never_fires_fails_on_the_test_seeds():
    for seeds in (range(20), range(5000, 5020)):
        with pytest.raises(CheckFailed, match="needs a median of -100 or more"):
            check_trained_lander(NeverFires(), NeverFires, seeds=seeds)


def test_an_untrained_or_missing_agent_is_told_to_train():
    with pytest.raises(CheckFailed, match="still all zeros"):
        check_trained_lander(LanderAgent(), LanderAgent)
    with pytest.raises(CheckFailed, match="isn.t done yet: there is no trained agent"):
        check_trained_lander(None, LanderAgent)
    with pytest.raises(CheckFailed, match="should be the agent the training cell made"):
        check_trained_lander(FliesLikeThePilot(), WrongBox)



class Borrows:  # hands its states to Gymnasium's pilot
    def __init__(self, env):
        self.env = env

    def get_action(self, state):
        return heuristic(self.env.unwrapped, state)


class BorrowsFromTheModule(Borrows):
    def get_action(self, state):
        return lunar_lander.heuristic(self.env.unwrapped, state)


def test_a_pilot_that_asks_the_heuristic_scores_nothing():
    for pilot in (Borrows, BorrowsFromTheModule):
        with pytest.raises(CheckFailed, match="asks Gymnasium's heuristic .* rules of your own"):
            check_pilot(pilot)
    assert lunar_lander.heuristic is heuristic and globals()["heuristic"] is heuristic  # put back after the check


def test_update_messages_speak_of_states_not_squares():
    def same_action_ahead(q, experience, learning_rate, discount):
        state, action, next_state, reward, terminated = experience
        target = reward if terminated else reward + discount * q[next_state, action]
        q[state, action] += learning_rate * (target - q[state, action])

    with pytest.raises(CheckFailed, match="same action in the next state") as failure:
        check_lander_update(same_action_ahead)
    assert "square" not in str(failure.value)


def test_boxes_still_none_are_not_done_yet():
    with pytest.raises(CheckFailed, match="Exercise 3 isn't done yet: CHOSEN is still None"):
        check_lander_agent(LanderAgent, state_of, to_box, None)
