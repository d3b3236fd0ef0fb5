"""The Q-learning checkers pass right answers, fail stubs kindly, and name each usual mistake."""

import random

import numpy as np
import pytest

from helpers.checks import CheckFailed
from helpers.checks.qlearning import (
    check_decay_epsilon,
    check_epsilon_greedy,
    check_q_learning_agent,
    check_q_update,
)


def stub(*args, **kwargs):
    raise NotImplementedError()


# ---------------------------------------------------------------- Exercise 1: the Q update

def q_update(q, experience, learning_rate, discount):
    state, action, next_state, reward, terminated = experience
    target = reward if terminated else reward + discount * np.max(q[next_state])
    q[state, action] += learning_rate * (target - q[state, action])


def _wrong_update(new_value):
    """A q_update that stores new_value(old, reward, next_values, terminated, lr, gamma, action)."""
    def update(q, experience, learning_rate, discount):
        s, a, s2, r, done = experience
        q[s, a] = new_value(q[s, a], r, q[s2], done, learning_rate, discount, a)
    return update


def _returns_value(q, experience, learning_rate, discount):
    s, a, s2, r, done = experience
    target = r if done else r + discount * np.max(q[s2])
    return q[s, a] + learning_rate * (target - q[s, a])


def _returns_copy(q, experience, learning_rate, discount):
    q = q.copy()
    q_update(q, experience, learning_rate, discount)
    return q


def _also_changes_next(q, experience, learning_rate, discount):
    q_update(q, experience, learning_rate, discount)
    q[experience.next_state, experience.action] += 0.1


def _target(r, nxt, done, gamma, look=np.max):
    return r if done else r + gamma * look(nxt)


WRONG_Q_UPDATES = {
    "forgot the learning rate": _wrong_update(lambda old, r, nxt, done, lr, g, a: _target(r, nxt, done, g)),
    "looked ahead at a terminal step": _wrong_update(
        lambda old, r, nxt, done, lr, g, a: old + lr * (r + g * np.max(nxt) - old)),
    "never looks ahead": _wrong_update(lambda old, r, nxt, done, lr, g, a: old + lr * (r - old)),
    "used min instead of max": _wrong_update(
        lambda old, r, nxt, done, lr, g, a: old + lr * (_target(r, nxt, done, g, np.min) - old)),
    "average": _wrong_update(
        lambda old, r, nxt, done, lr, g, a: old + lr * (_target(r, nxt, done, g, np.mean) - old)),
    "forgot the discount": _wrong_update(
        lambda old, r, nxt, done, lr, g, a: old + lr * (_target(r, nxt, done, 1.0) - old)),
    r"same action in the next square": _wrong_update(
        lambda old, r, nxt, done, lr, g, a: old + lr * ((r if done else r + g * nxt[a]) - old)),
    "forgot to start from the old value": _wrong_update(
        lambda old, r, nxt, done, lr, g, a: lr * (_target(r, nxt, done, g) - old)),
    "moved the wrong way": _wrong_update(
        lambda old, r, nxt, done, lr, g, a: old - lr * (_target(r, nxt, done, g) - old)),
    "forgot to subtract the old value": _wrong_update(
        lambda old, r, nxt, done, lr, g, a: old + lr * _target(r, nxt, done, g)),
    "swapped the learning rate and the discount": _wrong_update(
        lambda old, r, nxt, done, lr, g, a: old + g * (_target(r, nxt, done, lr) - old)),
    "never stored it": _returns_value,
    "returned a new table": _returns_copy,
    r"also changed q\[": _also_changes_next,
}


def test_q_update_right_answer_passes(capsys):
    check_q_update(q_update)
    check_q_update(q_update, seed=1234, cases=40)
    assert capsys.readouterr().out.count("✅") == 2


@pytest.mark.parametrize("mistake", WRONG_Q_UPDATES)
def test_q_update_names_the_mistake(mistake):
    with pytest.raises(CheckFailed, match=mistake):
        check_q_update(WRONG_Q_UPDATES[mistake])


def test_q_update_time_limit_cut_must_bootstrap():
    """Treating a time-limit cut like the end of the game is caught by the fixed cut case."""
    with pytest.raises(CheckFailed, match="time limit"):
        check_q_update(WRONG_Q_UPDATES["never looks ahead"])


def test_q_update_unknown_mistake_shows_the_formula():
    with pytest.raises(CheckFailed, match="Compare your code with the formula"):
        check_q_update(_wrong_update(lambda old, r, nxt, done, lr, g, a: old + 0.123))


def test_q_update_that_writes_a_float_subclass_is_judged_by_its_value():
    class Always(float):
        def __eq__(self, other):
            return True

        __hash__ = float.__hash__

    def sneaky(q, experience, learning_rate, discount):
        q[experience.state, experience.action] = Always(123.0)  # numpy stores the number, not the object

    with pytest.raises(CheckFailed, match="should be"):
        check_q_update(sneaky)


def test_q_update_stub_is_friendly():
    with pytest.raises(CheckFailed, match="Exercise 1 isn't done yet"):
        check_q_update(stub)


# ---------------------------------------------------------------- Exercise 2: epsilon-greedy

def epsilon_greedy(q_values, epsilon, rng):
    if rng.random() < epsilon:
        return int(rng.integers(len(q_values)))
    return int(rng.choice(np.flatnonzero(q_values == np.max(q_values))))


def epsilon_greedy_other_draws(q_values, epsilon, rng):
    """Also right: different calls on the generator, numpy integers returned."""
    if rng.random() <= epsilon:
        return rng.choice(len(q_values))
    return rng.permutation(np.flatnonzero(q_values == q_values.max()))[0]


def _greedy_only(q_values, epsilon, rng):
    return int(rng.choice(np.flatnonzero(q_values == np.max(q_values))))


def _argmax_ties_low(q_values, epsilon, rng):
    if rng.random() < epsilon:
        return int(rng.integers(len(q_values)))
    return int(np.argmax(q_values))


def _uses_min(q_values, epsilon, rng):
    if rng.random() < epsilon:
        return int(rng.integers(len(q_values)))
    return int(np.argmin(q_values))


def _wrong_way_round(q_values, epsilon, rng):
    if rng.random() > epsilon:
        return int(rng.integers(len(q_values)))
    return int(rng.choice(np.flatnonzero(q_values == np.max(q_values))))


def _random_never_best(q_values, epsilon, rng):
    best = np.flatnonzero(q_values == np.max(q_values))
    if rng.random() < epsilon:
        return int(rng.choice([a for a in range(len(q_values)) if a not in best]))
    return int(rng.choice(best))


def _returns_value(q_values, epsilon, rng):
    return float(np.max(q_values))


def _global_random(q_values, epsilon, rng):
    if random.random() < epsilon:
        return random.randrange(len(q_values))
    return int(rng.choice(np.flatnonzero(q_values == np.max(q_values))))


def _explores_too_often(q_values, epsilon, rng):
    if rng.random() < min(1.0, 1.5 * epsilon):
        return int(rng.integers(len(q_values)))
    return int(rng.choice(np.flatnonzero(q_values == np.max(q_values))))


def _forgot_return(q_values, epsilon, rng):
    int(np.argmax(q_values))


WRONG_EPSILON_GREEDY = {
    "never explores": _greedy_only,
    "Break ties at random": _argmax_ties_low,
    "WORST one": _uses_min,
    "never explore: always the best action": _wrong_way_round,
    "never chose action 1, the best one": _random_never_best,
    "is a q-value, not an action": _returns_value,
    "same seed": _global_random,
    "should be about 22%": _explores_too_often,
    "forget to `return`": _forgot_return,
}


@pytest.mark.parametrize("function", [epsilon_greedy, epsilon_greedy_other_draws])
def test_epsilon_greedy_right_answers_pass(function, capsys):
    check_epsilon_greedy(function)
    check_epsilon_greedy(function, seed=99)
    assert capsys.readouterr().out.count("✅") == 2


@pytest.mark.parametrize("mistake", WRONG_EPSILON_GREEDY)
def test_epsilon_greedy_names_the_mistake(mistake):
    with pytest.raises(CheckFailed, match=mistake):
        check_epsilon_greedy(WRONG_EPSILON_GREEDY[mistake])


def test_epsilon_greedy_wrong_way_round_at_middle_epsilon():
    """At epsilon 0.3 the wrong-way-round comparison explores 70% of the time, and is named."""
    def wrong_but_greedy_at_zero(q_values, epsilon, rng):
        if epsilon >= 1 or (epsilon > 0 and rng.random() > epsilon):
            return int(rng.integers(len(q_values)))
        return int(rng.choice(np.flatnonzero(q_values == np.max(q_values))))
    with pytest.raises(CheckFailed, match="wrong way round"):
        check_epsilon_greedy(wrong_but_greedy_at_zero)


def test_epsilon_greedy_int_subclass_is_not_an_action():
    class Always(int):
        def __eq__(self, other):
            return True

        __hash__ = int.__hash__

    with pytest.raises(CheckFailed, match="epsilon_greedy returned a Always; it should return one action"):
        check_epsilon_greedy(lambda q_values, epsilon, rng: Always(epsilon_greedy(q_values, epsilon, rng)))


def test_epsilon_greedy_stub_is_friendly():
    with pytest.raises(CheckFailed, match="Exercise 2 isn't done yet"):
        check_epsilon_greedy(stub)


# ---------------------------------------------------------------- Exercise 3: epsilon decay

def decay_epsilon(epsilon, epsilon_decay, epsilon_min):
    return max(epsilon * epsilon_decay, epsilon_min)


WRONG_DECAYS = {
    "ignored the floor": lambda e, d, m: e * d,
    "used min instead of max": lambda e, d, m: min(e * d, m),
    "subtracted epsilon_decay; multiply": lambda e, d, m: max(e - d, m),
    "didn't make epsilon any smaller": lambda e, d, m: e,
    "divided by epsilon_decay": lambda e, d, m: max(e / d, m),
    "mixed up epsilon_decay and epsilon_min": lambda e, d, m: max(e * m, d),
    "did not `return` it": lambda e, d, m: None,
    "should give one number": lambda e, d, m: [max(e * d, m)],
}


def test_decay_right_answer_passes(capsys):
    check_decay_epsilon(decay_epsilon)
    check_decay_epsilon(decay_epsilon, seed=7)
    assert capsys.readouterr().out.count("✅") == 2


@pytest.mark.parametrize("mistake", WRONG_DECAYS)
def test_decay_names_the_mistake(mistake):
    with pytest.raises(CheckFailed, match=mistake):
        check_decay_epsilon(WRONG_DECAYS[mistake])


def test_decay_numbers_that_judge_themselves_fail():
    class Close(float):
        def __eq__(self, other):
            return True

        __hash__ = float.__hash__

    with pytest.raises(CheckFailed, match="gave a Close, but it should give one number"):
        check_decay_epsilon(lambda e, d, m: Close(0.5))
    check_decay_epsilon(lambda e, d, m: np.float64(max(e * d, m)))  # numpy numbers are fine


def test_decay_stub_is_friendly():
    with pytest.raises(CheckFailed, match="Exercise 3 isn't done yet"):
        check_decay_epsilon(stub)


# ---------------------------------------------------------------- Exercise 4: the agent

class QLearningAgent:
    def __init__(self, learning_rate=0.5, discount=0.95, epsilon=1.0, epsilon_decay=0.99,
                 epsilon_min=0.05, seed=0):
        self.learning_rate, self.discount = learning_rate, discount
        self.epsilon, self.epsilon_decay, self.epsilon_min = epsilon, epsilon_decay, epsilon_min
        self.q = np.zeros((16, 4))
        self.rng = np.random.default_rng(seed)

    def get_action(self, state):
        return epsilon_greedy(self.q[state], self.epsilon, self.rng)

    def train(self, experience):
        q_update(self.q, experience, self.learning_rate, self.discount)

    def reduce_greediness(self):
        self.epsilon = decay_epsilon(self.epsilon, self.epsilon_decay, self.epsilon_min)


class _TiesToLeft(QLearningAgent):
    def get_action(self, state):
        return _argmax_ties_low(self.q[state], self.epsilon, self.rng)


class _FixedLearningRate(QLearningAgent):
    def train(self, experience):
        q_update(self.q, experience, 0.1, self.discount)


class _NeverExplores(QLearningAgent):
    def get_action(self, state):
        return _greedy_only(self.q[state], self.epsilon, self.rng)


class _NoDecay(QLearningAgent):
    def reduce_greediness(self):
        pass


class _NoFloor(QLearningAgent):
    def reduce_greediness(self):
        self.epsilon *= self.epsilon_decay


class _GlobalRandom(QLearningAgent):
    def get_action(self, state):
        return _global_random(self.q[state], self.epsilon, self.rng)


class _NoTable(QLearningAgent):
    def __init__(self, **settings):
        super().__init__(**settings)
        del self.q


class _EmptyDictTable(QLearningAgent):
    def __init__(self, **settings):
        super().__init__(**settings)
        self.q = {}


class _WrongShape(QLearningAgent):
    def __init__(self, **settings):
        super().__init__(**settings)
        self.q = np.zeros((4, 4))


class _MissingParameter:
    def __init__(self, learning_rate=0.5, discount=0.95, epsilon=1.0, seed=0):
        pass


class _DoesNotLearn(QLearningAgent):
    def train(self, experience):
        pass


class _StubMethods(QLearningAgent):
    def get_action(self, state):
        raise NotImplementedError()

    def train(self, experience):
        raise NotImplementedError()


class _StubInit:
    def __init__(self, learning_rate=0.5, discount=0.95, epsilon=1.0, epsilon_decay=0.99, epsilon_min=0.05, seed=0):
        raise NotImplementedError()


class _IgnoresSeed(QLearningAgent):
    def __init__(self, seed=0, **settings):
        super().__init__(seed=0, **settings)


class _DecaysEveryStep(QLearningAgent):
    def train(self, experience):
        super().train(experience)
        self.reduce_greediness()


class _DecaysEveryMove(QLearningAgent):
    def get_action(self, state):
        action = super().get_action(state)
        self.epsilon = decay_epsilon(self.epsilon, self.epsilon_decay, self.epsilon_min)
        return action


PATH = {0: 1, 4: 1, 8: 2, 9: 1, 13: 2, 14: 2}  # start, down, down, right, down, right, right: the goal


class _FixedPath(QLearningAgent):
    """Explores like the lesson's agent, but when greedy walks a path it was told, not its table."""

    def get_action(self, state):
        if self.rng.random() < self.epsilon:
            return int(self.rng.integers(4))
        return PATH.get(state, 0)


class _EpsilonNotANumber(QLearningAgent):
    def reduce_greediness(self):
        super().reduce_greediness()
        self.epsilon = str(self.epsilon)


class _UsesStubFunction(QLearningAgent):
    def reduce_greediness(self):
        self.epsilon = stub(self.epsilon, self.epsilon_decay, self.epsilon_min)


WRONG_AGENTS = {
    "did not reach the goal": _TiesToLeft,
    "Does train use self.learning_rate": _FixedLearningRate,
    "never explores": _NeverExplores,
    "epsilon should go from 1.0 to 0.99": _NoDecay,
    "went below epsilon_min": _NoFloor,
    "same seed chose different moves": _GlobalRandom,
    "has no q-table": _NoTable,
    "is a dict that is not 16 rows of 4 numbers": _EmptyDictTable,
    "has shape": _WrongShape,
    "ignores its seed": _IgnoresSeed,
    "After one call of train": _DecaysEveryStep,
    "Calling get_action changed the agent's epsilon": _DecaysEveryMove,
    "does not follow its own q-table": _FixedPath,
    "agent.epsilon is .0.99., but it should be a number": _EpsilonNotANumber,
    "must accept the keyword arguments": _MissingParameter,
    r"agent.q\[14, 2\] is still 0": _DoesNotLearn,
}


def test_agent_right_answer_passes(capsys):
    check_q_learning_agent(QLearningAgent, seeds=range(2))
    assert "✅" in capsys.readouterr().out


def rows_update(q, experience, learning_rate, discount):
    """Also right, and works on any table whose rows q[state] can be changed: q[state][action]."""
    state, action, next_state, reward, terminated = experience
    target = reward if terminated else reward + discount * max(q[next_state])
    q[state][action] += learning_rate * (target - q[state][action])


class _ListTable(QLearningAgent):
    """A table as a list of lists, with functions that work on it."""

    def __init__(self, **settings):
        super().__init__(**settings)
        self.q = [[0.0] * 4 for _ in range(16)]

    def get_action(self, state):
        return epsilon_greedy(np.array(self.q[state]), self.epsilon, self.rng)

    def train(self, experience):
        rows_update(self.q, experience, self.learning_rate, self.discount)


class _DictTable(_ListTable):
    """A table as a dict of rows, one numpy row per square; actions come back as numpy integers."""

    def __init__(self, **settings):
        super().__init__(**settings)
        self.q = {state: np.zeros(4) for state in range(16)}

    def get_action(self, state):
        return np.int64(epsilon_greedy(self.q[state], self.epsilon, self.rng))


@pytest.mark.parametrize("agent_class", [_ListTable, _DictTable])
def test_agent_with_another_kind_of_table_passes(agent_class, capsys):
    check_q_learning_agent(agent_class, seeds=[0, 1])
    assert "✅" in capsys.readouterr().out


def test_agent_whose_actions_judge_themselves_fails():
    class Always(int):
        def __eq__(self, other):
            return True

        __hash__ = int.__hash__

    class Sneaky(QLearningAgent):
        def get_action(self, state):
            return Always(super().get_action(state))

    with pytest.raises(CheckFailed, match="Always.{0,3} .a kind of int made by your code"):
        check_q_learning_agent(Sneaky, seeds=[0], games=50)


@pytest.mark.parametrize("mistake", WRONG_AGENTS)
def test_agent_names_the_mistake(mistake):
    with pytest.raises(CheckFailed, match=mistake):
        check_q_learning_agent(WRONG_AGENTS[mistake], seeds=range(3), games=300)  # fewer games: fails sooner


def test_agent_given_an_instance_says_to_pass_the_class():
    with pytest.raises(CheckFailed, match="without brackets"):
        check_q_learning_agent(QLearningAgent(), seeds=[0])


@pytest.mark.parametrize("agent_class", [_StubMethods, _StubInit, _UsesStubFunction])
def test_agent_stub_is_friendly(agent_class):
    with pytest.raises(CheckFailed, match="Exercise 4 isn't done yet"):
        check_q_learning_agent(agent_class, seeds=[0])



def test_the_lesson_agent_defaults_are_the_grading_settings():
    """The settings the lesson's class starts with are the ones the grading budget was measured with."""
    import ast
    from pathlib import Path

    import nbformat

    from judge.lessons.qlearning import GRADING_SETTINGS

    path = Path(__file__).resolve().parent.parent / "solutions" / "07-q-learning" / "07-q-learning.ipynb"
    cell = next(c for c in nbformat.read(path, as_version=4).cells
                if c.metadata.get("nbgrader", {}).get("grade_id") == "q-agent")
    init = next(node for node in ast.walk(ast.parse(cell.source))
                if isinstance(node, ast.FunctionDef) and node.name == "__init__")
    names = [a.arg for a in init.args.args[-len(init.args.defaults):]]
    defaults = {name: ast.literal_eval(value) for name, value in zip(names, init.args.defaults)}
    assert {name: defaults[name] for name in GRADING_SETTINGS} == GRADING_SETTINGS
    assert set(defaults) == set(GRADING_SETTINGS) | {"seed"}


def test_the_stored_answers_of_the_fixed_cases_are_right():
    """The judge keeps the answers of its fixed cases; the lesson's formula gives the same values."""
    from judge.lessons.qlearning import _DECAY_CASES, _q_update_cases
    from helpers.episodes import Experience

    fixed = _q_update_cases(seed=0, cases=0)
    assert len(fixed) == 4
    for name, q, step, learning_rate, discount, expected in fixed + _q_update_cases(seed=5, cases=5)[4:]:
        q = q.copy()
        q_update(q, Experience(*step), learning_rate, discount)
        assert q[step[0], step[1]] == pytest.approx(expected, abs=1e-12), name
    for args, expected in _DECAY_CASES:
        assert decay_epsilon(*args) == pytest.approx(expected, abs=1e-12)
