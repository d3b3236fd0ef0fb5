"""The one agent probe (judge.agents): making the student's agent, asking it, and the words for its mistakes."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.spaces import Box, Discrete

from judge.agents import Actions, Agent, check_seeded
from judge.session import LocalStudent, judge_session
from judge.toolkit import Fail, Task

NAMES = {0: "push left", 1: "push right"}


def test_actions_name_what_is_wrong_in_the_course_words():
    actions = Actions(Discrete(2), NAMES)
    assert actions.problem(1) is None
    assert actions.problem([1]) == ("your agent returned [1] (a list), but this game wants one whole number: "
                                    "0 (push left) or 1 (push right).")
    assert "out of range" in actions.problem(2)


def test_actions_say_what_a_game_wants_instead_of_an_object():
    from judge.toolkit import Handle

    assert Actions(Discrete(2), NAMES).problem(Handle(1, "Agent")) == (
        "your agent returned a Agent object, but this game wants one whole number: 0 (push left) or 1 (push right).")
    box = Actions(Box(-1.0, 1.0, shape=(1,)), wants="a list of 1 decimal number", who="it")
    assert box.problem(Handle(1, "Agent")) == (
        "it returned a Agent object, but this game wants a list of 1 decimal number.")


def test_actions_let_a_lesson_name_a_problem_first_and_word_the_rest():
    odd = Actions(Discrete(3), other=lambda a: "an even number, please" if a == 1 else None,
                  fallback=lambda a: f"{a} is not used")
    assert odd.problem(1) == "an even number, please"
    assert odd.problem(2) == "2 is not used"


class Leaner:
    def __init__(self, env):
        self.env = env

    def get_action(self, state):
        assert state.dtype == np.float32  # the state comes as Gymnasium gives it
        return int(state[2] > 0)


def _probe(objects, run):
    class Probe(Task):
        def run(self, student):
            return run(self, student)

    return judge_session(Probe(agent_name="Leaner"), LocalStudent(objects), "Exercise 1")


def test_an_agent_made_with_a_game_is_asked_and_its_actions_checked():
    def run(task, student):
        agent = Agent.made_with_game(task, student, "CartPole-v1", actions=Actions(Discrete(2), NAMES),
                                     refused="Your agent chose an action CartPole does not accept: {problem}")
        return f"{agent.act([0.0, 0.0, 0.1, 0.0])} {agent.act([0.0, 0.0, -0.1, 0.0])}"

    assert _probe({"agent_class": Leaner}, run) == {"op": "reply", "verdict": "pass", "message": "1 0"}

    class Lists(Leaner):
        def get_action(self, state):
            return [1]

    reply = _probe({"agent_class": Lists}, run)
    assert reply["message"].startswith("Your agent chose an action CartPole does not accept: your agent returned [1]")


def test_an_agent_whose_init_takes_no_game_is_told_what_it_should_take():
    class NoGame:
        def __init__(self):
            pass

    reply = _probe({"agent_class": NoGame}, lambda task, student: Agent.made_with_game(task, student, "CartPole-v1"))
    assert reply["verdict"] == "fail"
    assert reply["message"].startswith("Leaner(env) crashed with TypeError: ")
    assert "Its __init__ should take one argument besides self: the environment." in reply["message"]


def test_an_agent_without_get_action_is_a_wrong_answer():
    class Silent:
        def __init__(self, env):
            pass

    reply = _probe({"agent_class": Silent}, lambda task, student: Agent.made_with_game(task, student, "CartPole-v1"))
    assert reply == {"op": "reply", "verdict": "fail", "message": "Leaner has no get_action(state) method."}


def test_an_agent_made_with_settings_hears_the_lessons_keywords():
    class Fixed:
        def __init__(self, learning_rate):
            self.learning_rate = learning_rate

    def run(task, student):
        Agent.made_with_settings(student, {"learning_rate": 0.5, "seed": 0}, parameters=("learning_rate", "seed"),
                                 example="check_agent(Agent)")

    message = _probe({"agent_class": Fixed}, run)["message"]
    assert message.startswith("Making your agent crashed with TypeError:")
    assert "accept the keyword arguments learning_rate, seed" in message
    message = _probe({"agent_class": Fixed(0.5)}, run)["message"]
    assert "Give the class itself, e.g. check_agent(Agent) without brackets, not an agent made from it." in message


def test_an_agent_is_read_set_and_asked_through_its_labels():
    class Greedy:
        def __init__(self, **settings):
            self.epsilon = settings["epsilon"]

        def get_action(self, state):
            return 1 / self.epsilon

    def run(task, student):
        agent = Agent.made_with_settings(student, {"epsilon": 0.5}, parameters=("epsilon",), example="c(A)",
                                         state=int, label="get_action({state})")
        assert agent.epsilon() == 0.5
        agent.set("epsilon", 0.0)
        agent.act(3)

    message = _probe({"agent_class": Greedy}, run)["message"]
    assert message.startswith("get_action(3) crashed with ZeroDivisionError: float division by zero (line ")


def test_a_seed_must_repeat_the_moves_and_another_change_them():
    check_seeded(lambda seed: [seed % 2] * 3, 3, 4)
    with pytest.raises(Fail, match="seeds 3 and 5 chose exactly the same moves"):
        check_seeded(lambda seed: [seed % 2] * 3, 3, 5)
    moves = iter([[0], [1]])
    with pytest.raises(Fail, match="same seed chose different moves"):
        check_seeded(lambda seed: next(moves), 3, 4)
