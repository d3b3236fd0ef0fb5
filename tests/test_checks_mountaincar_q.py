"""The Mountain Car Q-learning checkers pass right answers, fail stubs kindly and name the usual mistakes."""

import numpy as np
import pytest

import helpers
from helpers.checks import CheckFailed
from helpers.checks.mountaincar_q import check_car_agent, check_car_update, check_state_of, check_trained_agent

LOW, HIGH = np.array([-1.2, -0.07], dtype=np.float32), np.array([0.6, 0.07], dtype=np.float32)


def stub(*args, **kwargs):
    raise NotImplementedError()


def to_box(value, low, high, boxes):
    return min(max(int(np.floor((value - low) / (high - low) * boxes)), 0), boxes - 1)


def boxes_of(observation, boxes):
    return to_box(observation[0], LOW[0], HIGH[0], boxes), to_box(observation[1], LOW[1], HIGH[1], boxes)


def state_of(observation, boxes):
    position, velocity = boxes_of(observation, boxes)
    return position * boxes + velocity


# ---------------------------------------------------------------- Exercise 2: the row of a state

WRONG_STATES = {
    "swapped": lambda o, n: boxes_of(o, n)[1] * n + boxes_of(o, n)[0],
    "always uses 20 boxes": lambda o, n: boxes_of(o, n)[0] * 20 + boxes_of(o, n)[1],
    "not boxes \\+ 1": lambda o, n: boxes_of(o, n)[0] * (n + 1) + boxes_of(o, n)[1],
    "adding the two boxes": lambda o, n: sum(boxes_of(o, n)),
    "two numbers": lambda o, n: boxes_of(o, n),
    "decimal number": lambda o, n: float(state_of(o, n)),
    "did not `return`": lambda o, n: None,
    "outside the range": lambda o, n: (int((o[0] - LOW[0]) / (HIGH[0] - LOW[0]) * n) * n
                                       + int((o[1] - LOW[1]) / (HIGH[1] - LOW[1]) * n)),
}


def test_state_of_right_answer_passes(capsys):
    check_state_of(state_of)
    check_state_of(state_of, seed=4242)
    assert capsys.readouterr().out.count("✅") == 2


@pytest.mark.parametrize("mistake", WRONG_STATES)
def test_state_of_names_the_mistake(mistake):
    with pytest.raises(CheckFailed, match=mistake):
        check_state_of(WRONG_STATES[mistake])


def test_state_of_stub_is_friendly():
    with pytest.raises(CheckFailed, match="Exercise 2 isn't done yet"):
        check_state_of(stub)


# ---------------------------------------------------------------- Exercise 3: the Q update

def q_update(q, experience, learning_rate, discount):
    state, action, next_state, reward, terminated = experience
    target = reward if terminated else reward + discount * np.max(q[next_state])
    q[state, action] += learning_rate * (target - q[state, action])


def _update(new_value):
    def update(q, experience, learning_rate, discount):
        s, a, s2, r, done = experience
        q[s, a] = new_value(q[s, a], r, q[s2], done, learning_rate, discount)
    return update


WRONG_UPDATES = {
    "looked ahead at a terminal step": _update(lambda old, r, nxt, done, lr, g: old + lr * (r + g * np.max(nxt) - old)),
    "even when the time limit cut the game": _update(lambda old, r, nxt, done, lr, g: old + lr * (r - old)),
    "forgot the learning rate": _update(lambda old, r, nxt, done, lr, g: r if done else r + g * np.max(nxt)),
    "returned a new table": lambda q, e, lr, g: q.copy(),
    "used min instead of max": _update(
        lambda old, r, nxt, done, lr, g: old + lr * ((r if done else r + g * np.min(nxt)) - old)),
}


def test_car_update_right_answer_passes(capsys):
    check_car_update(q_update)
    check_car_update(q_update, seed=2718, cases=30)
    assert capsys.readouterr().out.count("✅") == 2


@pytest.mark.parametrize("mistake", WRONG_UPDATES)
def test_car_update_names_the_mistake(mistake):
    with pytest.raises(CheckFailed, match=mistake):
        check_car_update(WRONG_UPDATES[mistake])


def test_car_update_stub_is_friendly():
    with pytest.raises(CheckFailed, match="Exercise 3 isn't done yet"):
        check_car_update(stub)


# ---------------------------------------------------------------- Exercise 4: the agent

def epsilon_greedy(q_values, epsilon, rng):
    if rng.random() < epsilon:
        return int(rng.integers(len(q_values)))
    return int(rng.choice(np.flatnonzero(q_values == np.max(q_values))))


class Agent:
    """A right answer; subclasses below each make one mistake."""

    def __init__(self, boxes=10, actions=(0, 2), learning_rate=0.5, discount=1.0, epsilon=0.0,
                 epsilon_decay=0.99, epsilon_min=0.0, seed=0):
        self.boxes, self.actions, self.learning_rate, self.discount = boxes, actions, learning_rate, discount
        self.epsilon, self.epsilon_decay, self.epsilon_min = epsilon, epsilon_decay, epsilon_min
        self.q = np.zeros((boxes * boxes, len(actions)))
        self.rng = np.random.default_rng(seed)

    def row(self, observation):
        return state_of(observation, self.boxes)

    def get_action(self, observation):
        return self.actions[epsilon_greedy(self.q[self.row(observation)], self.epsilon, self.rng)]

    def column(self, action):
        return self.actions.index(action)

    def train(self, experience):
        s, a, s2, r, done = experience
        q_update(self.q, helpers.Experience(self.row(s), self.column(a), self.row(s2), r, done),
                 self.learning_rate, self.discount)

    def reduce_greediness(self):
        self.epsilon = max(self.epsilon * self.epsilon_decay, self.epsilon_min)


class Swapped(Agent):
    def row(self, observation):
        position, velocity = boxes_of(observation, self.boxes)
        return velocity * self.boxes + position


class CubeTable(Agent):
    def __init__(self, boxes=10, actions=(0, 2), **settings):
        super().__init__(boxes, actions, **settings)
        self.q = np.zeros((boxes, boxes, len(actions)))


class FixedBoxes(Agent):
    def __init__(self, boxes=10, actions=(0, 2), **settings):
        super().__init__(20, actions, **settings)


class ActionAsColumn(Agent):
    def column(self, action):
        return action


class ReturnsTheColumn(Agent):
    def get_action(self, observation):
        return epsilon_greedy(self.q[self.row(observation)], self.epsilon, self.rng)


class LearnsNextRow(Agent):
    def train(self, experience):
        s, a, s2, r, done = experience
        q_update(self.q, helpers.Experience(self.row(s2), self.column(a), self.row(s2), r, done),
                 self.learning_rate, self.discount)


class AlwaysPushesWithVelocity(Agent):
    """Reaches the flag, but not from its table: a hand-written rule."""

    def get_action(self, observation):
        return 2 if observation[1] >= 0 else 0


class DecaysEveryStep(Agent):
    def get_action(self, observation):
        self.epsilon *= 0.5
        return super().get_action(observation)


WRONG_AGENTS = {
    "swapped": Swapped,
    "not boxes x boxes x actions": CubeTable,
    "needs 49 rows": FixedBoxes,
    "self.actions.index\\(action\\)": ActionAsColumn,
    "That is a column of the table": ReturnsTheColumn,
    "row of next_state": LearnsNextRow,
    "Calling get_action changed epsilon": DecaysEveryStep,
}


def test_agent_right_answer_passes(capsys):
    check_car_agent(Agent)
    check_car_agent(Agent, seed=31)
    assert capsys.readouterr().out.count("✅") == 2


@pytest.mark.parametrize("mistake", WRONG_AGENTS)
def test_agent_names_the_mistake(mistake):
    with pytest.raises(CheckFailed, match=mistake):
        check_car_agent(WRONG_AGENTS[mistake])


def test_agent_stub_is_friendly():
    class Unfinished(Agent):
        def __init__(self, **settings):
            raise NotImplementedError()

    with pytest.raises(CheckFailed, match="Exercise 4 isn't done yet"):
        check_car_agent(Unfinished)


# ---------------------------------------------------------------- Exercise 4: the trained agent

def _pushing_table(agent_class):
    """An agent whose table says: push the way the car moves (what training finds), without training."""
    agent = agent_class(seed=0)
    for row in range(agent.boxes * agent.boxes):
        velocity_box = row % agent.boxes
        agent.q[row] = [-1.0, -3.0] if velocity_box < agent.boxes // 2 else [-3.0, -1.0]  # left, right
    return agent


def test_trained_agent_that_follows_a_good_table_passes(capsys):
    check_trained_agent(_pushing_table(Agent), Agent, seeds=range(10))
    assert "reached the flag in 10 of 10" in capsys.readouterr().out


def test_untrained_agent_is_told_to_train():
    with pytest.raises(CheckFailed, match="still all zeros"):
        check_trained_agent(Agent(), Agent)


def test_no_agent_yet_is_friendly():
    with pytest.raises(CheckFailed, match="isn.t done yet: there is no trained agent"):
        check_trained_agent(None, Agent)


def test_a_hand_written_rule_is_not_q_learning():
    agent = AlwaysPushesWithVelocity(seed=0)
    agent.q[:, 0] = 1.0  # its table says "push left" everywhere
    with pytest.raises(CheckFailed, match="did not choose the best action of its own q-table"):
        check_trained_agent(agent, AlwaysPushesWithVelocity)


def test_a_table_that_never_pushes_fails_and_says_how_often():
    agent = Agent(seed=0)
    agent.q[:, 0] = 1.0  # always "push left": the car never gets up the right-hand hill
    with pytest.raises(CheckFailed, match="reached the flag in 0 of 10"):
        check_trained_agent(agent, Agent)


def test_swapped_rows_fail_the_trained_agent_too():
    agent = _pushing_table(Agent)
    swapped = Swapped(seed=0)
    swapped.q = agent.q.reshape(10, 10, 2).transpose(1, 0, 2).reshape(100, 2).copy()  # its own view of the same table
    with pytest.raises(CheckFailed, match="position first"):
        check_trained_agent(swapped, Swapped)


def test_agent_without_actions_is_told_to_store_them():
    agent = _pushing_table(Agent)
    agent.actions = None
    with pytest.raises(CheckFailed, match="self.actions = actions"):
        check_trained_agent(agent, Agent)
