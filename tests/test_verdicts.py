"""A crash in the student's code reads the same in every lesson: which call, the error, the line, what to do.

Every judged checker of every lesson is given student code that divides by zero; each must fail
with the one crash sentence of :mod:`judge.verdicts`, naming the student's line. The list below
must name every judged checker: a new one fails :func:`test_every_judged_checker_is_here`.
"""

from __future__ import annotations

import importlib
import re

import numpy as np
import pytest

from helpers.checks import CheckFailed, render_failure
from judge.toolkit import StudentError
from judge.verdicts import FIX_AND_RERUN, crash_message, hint_for, unfinished_message

LESSONS = ("setup", "quiz", "mltheory", "cartpole", "network", "mountaincar", "mountaincar_q", "qlearning",
           "tictactoe", "tictactoe_experiments", "tictactoe_q", "lunar")

CRASH = re.compile(r"^(?P<label>\S.*?) crashed with ZeroDivisionError: division by zero "
                   r"\(line \d+, in (?P<function>\w+): `(?P<line>[^`]+)`\)\.(?P<hint> .+)? "
                   + re.escape(FIX_AND_RERUN) + "$")


def crash(*args, **kwargs):
    return 1 / 0


class CrashingAgent:
    """An agent whose __init__ crashes, however it is made."""

    def __init__(self, *args, **kwargs):
        self.made = 1 / 0


class CrashingPlayer:
    """An agent that is made fine but crashes when asked for an action."""

    def __init__(self, env=None, **settings):
        self.env, self.epsilon = env, 0.0

    def get_action(self, state):
        return 1 / 0


class CrashingCar(CrashingPlayer):
    """A trained Mountain Car agent (boxes, actions, a table that has learned) whose get_action crashes."""

    def __init__(self):
        self.boxes, self.actions, self.epsilon = 2, (0, 2), 0.0
        self.q = np.ones((4, 2))


class CrashingLander(CrashingPlayer):
    def __init__(self):
        self.epsilon = 0.0
        self.q = np.ones((6, 4))


WEIGHTS = {"hidden": np.zeros((8, 4)), "output": np.zeros(8)}

# lesson -> checker -> (the student's answers, keyword arguments); None: its answers are data, not code.
CALLS = {
    "setup": {"check_average_score": ((crash, [[10, 20, 30], [7, 8]]), {})},
    "quiz": {"check_diagnose_fit": ((crash, [(95, 60), (55, 50)]), {}), "check_learning_kinds": None,
             "check_workflow": None, "check_fit_labels": None},
    "mltheory": {name: ((crash,), {}) for name in ("check_train_test_split", "check_mean_squared_error",
                                                    "check_gradient_step", "check_choose_degree", "check_neuron")},
    "cartpole": {"check_random_agent": ((CrashingPlayer,), {}), "check_play_game": ((crash,), {}),
                 "check_leaning_agent": ((CrashingAgent,), {}), "check_better_agent": ((CrashingPlayer,), {}),
                 "check_solved": ((CrashingAgent,), {})},
    "network": {"check_forward": ((crash,), {}), "check_choose_action": ((crash,), {}),
                "check_gradient_step": ((crash,), {}), "check_network_agent": ((crash, WEIGHTS), {}),
                "check_network_solved": ((crash, WEIGHTS), {})},
    "mountaincar": {"check_random_agent": ((CrashingPlayer,), {}), "check_continuous_random_agent":
                    ((CrashingAgent,), {}), "check_swing_agent": ((CrashingPlayer,), {}),
                    "check_to_box": ((crash,), {})},
    "mountaincar_q": {"check_state_of": ((crash,), {}), "check_car_update": ((crash,), {}),
                      "check_car_agent": ((CrashingAgent,), {}),
                      "check_trained_agent": ((CrashingCar(), CrashingCar), {})},
    "qlearning": {"check_q_update": ((crash,), {}), "check_epsilon_greedy": ((crash,), {}),
                  "check_decay_epsilon": ((crash,), {}), "check_q_learning_agent": ((CrashingAgent,), {})},
    "tictactoe": {"check_three_in_a_row": ((crash,), {}), "check_rule_player_moves": ((crash,), {}),
                  "check_rule_player_games": ((crash,), {})},
    "tictactoe_experiments": {"check_run_experiment": ((crash,), {})},
    "tictactoe_q": {"check_board_key": ((crash,), {}), "check_legal_actions": ((crash,), {}),
                    "check_agent_class": ((CrashingAgent,), {}),
                    "check_lesson_10_answers": ((crash, crash, CrashingAgent), {}),
                    "check_trained_agent": ((CrashingPlayer(), CrashingPlayer), {})},
    "lunar": {"check_pilot": ((CrashingPlayer,), {}), "check_pilot_positive": ((CrashingAgent,), {}),
              "check_pilot_solved": ((CrashingPlayer,), {}), "check_lander_update": ((crash,), {}),
              "check_lander_agent": ((CrashingAgent, crash), {}),
              "check_trained_lander": ((CrashingLander(), CrashingLander), {})},
}


def judged_checkers(lesson: str) -> dict:
    module = importlib.import_module(f"helpers.checks.{lesson}")
    return {name: value for name, value in vars(module).items()
            if getattr(value, "judged", False) and value.__module__ == module.__name__}


def test_every_judged_checker_is_here():
    for lesson in LESSONS:
        assert set(CALLS[lesson]) == set(judged_checkers(lesson)), lesson


CASES = [pytest.param(lesson, name, id=f"{lesson}.{name}")
         for lesson in LESSONS for name, call in CALLS[lesson].items() if call is not None]


@pytest.mark.parametrize("lesson, name", CASES)
def test_a_crash_reads_the_same_in_every_lesson(lesson, name):
    args, kwargs = CALLS[lesson][name]
    with pytest.raises(CheckFailed) as failed:
        judged_checkers(lesson)[name](*args, **kwargs)
    message = str(failed.value)
    said = CRASH.match(message)
    assert said, message
    assert not said["label"].startswith("Your code"), message  # the check says which call crashed
    assert "1 / 0" in said["line"], message  # the student's own line
    assert not failed.value.not_done
    block = render_failure(message, "Exercise 1", not_done=failed.value.not_done)
    assert block.startswith("❌") and "Change your answer" not in block  # the sentence says what to do


# -- the wording itself ---------------------------------------------------------------------------

def test_a_crash_without_a_line_or_a_label_still_says_what_to_do():
    assert crash_message(StudentError("KeyError", "'q'")) == f"Your code crashed with KeyError: 'q'. {FIX_AND_RERUN}"
    assert crash_message(StudentError("ValueError", "Too big.")) == f"Your code crashed with ValueError: Too big. " \
        f"{FIX_AND_RERUN}"  # one full stop


def test_a_hint_is_a_string_a_dict_by_kind_or_a_function():
    error = StudentError("IndexError", "out of range", label="train(experience)")
    assert hint_for("Rows start at 0.", error) == "Rows start at 0."
    assert hint_for({"IndexError": "Rows start at 0.", "KeyError": "no"}, error) == "Rows start at 0."
    assert hint_for({"KeyError": "no"}, error) == ""
    assert hint_for(lambda e: f"({e.kind})", error) == "(IndexError)"
    assert hint_for(None, error) == ""


def test_the_hint_of_the_ask_comes_before_the_tasks():
    error = StudentError("IndexError", "out of range", label="train(experience)", hint="The ask's.")
    assert "The ask's." in crash_message(error, hint="The task's.")
    assert "task's" not in crash_message(error, "The task's.")


def test_not_done_words_come_from_the_error_then_the_task_then_the_usual_sentence():
    from judge.toolkit import NotDone

    assert unfinished_message(NotDone("agent is None."), "Exercise 3", "{exercise} has a stub.") == "agent is None."
    assert unfinished_message(NotDone(), "Exercise 3", "{exercise} has a stub.") == "Exercise 3 has a stub."
    assert unfinished_message(NotDone(), "Exercise 3").startswith("Exercise 3 isn't done yet: its cell still says")
