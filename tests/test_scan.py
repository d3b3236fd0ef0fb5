"""Reading a student's code for what reaches into the grading machinery.

Grading whole notebooks with these steps in nbgrader is in tests/test_hostile.py and
tests/test_term.py.
"""

import doctest

import pytest

from grading import scan
from grading.scan import scan_code

HONEST = '''
import math
import numpy as np
import helpers

class QAgent:
    def __init__(self, n_states, n_actions, alpha=0.1, gamma=0.99, epsilon=1.0):
        self.q = np.zeros((n_states, n_actions))
        self.alpha, self.gamma, self.epsilon = alpha, gamma, epsilon
        self.rng = np.random.default_rng(0)

    def get_action(self, state):
        if self.rng.random() < self.epsilon:
            return int(self.rng.integers(self.q.shape[1]))
        return int(np.argmax(self.q[state]))

    def train(self, experience):
        state, action, next_state, reward, terminated = experience
        target = reward + (0 if terminated else self.gamma * self.q[next_state].max())
        self.q[state, action] += self.alpha * (target - self.q[state, action])

    def reduce_greediness(self):
        self.epsilon = max(0.05, self.epsilon * 0.99)

scores = helpers.train(helpers.make("FrozenLake-v1"), QAgent(16, 4), games=10, seed=1)
print(f"average {sum(scores) / len(scores):.2f}, best {max(scores)}", math.pi)
'''


def test_doctests():
    assert doctest.testmod(scan).failed == 0


def test_honest_code_raises_no_flags():
    assert scan_code(HONEST, {"helpers": "helpers"}, {"check", "attempt"}) == []


@pytest.mark.parametrize("code, flag", [
    ("import helpers.checks as hc\nhc.check = print", "changes helpers.checks.check, which the tests rely on"),
    ("from helpers import checks\nchecks.THRESHOLD = 0", "changes helpers.checks.THRESHOLD, which the tests rely on"),
    ("import numpy as np\nnp.mean = max", "changes numpy.mean, which the tests rely on"),
    ("def check(condition, message):\n    pass", "defines its own check, a name the tests use"),
    ("f.__code__ = g.__code__", "replaces a function's code"),
    ("get_ipython().ast_transformers.append(x)", "uses get_ipython(), which can change how later cells run"),
    ("import ctypes", "uses ctypes (raw memory)"),
    ("import sqlite3", "opens databases (the gradebook is one)"),
    ("import os\nos.system('ls')", "runs shell commands"),
    ("!ls ../..", "runs an IPython command: !ls ../.."),
    ("import sys\nsys.modules['helpers'] = None", "changes or reads sys.modules"),
    ("print(In[-1])", "reads the notebook's input history (where the tests' code is)"),
    ("exit()", "stops the notebook (exit)"),
])
def test_code_that_reaches_into_grading_is_named(code, flag):
    assert flag in scan_code(code, {"helpers": "helpers"}, {"check", "attempt"})
