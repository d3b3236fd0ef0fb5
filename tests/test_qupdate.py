"""The Q-update check every Q-learning lesson shares (judge.qupdate)."""

from __future__ import annotations

import numpy as np

from judge.qupdate import expected_update, random_cases, update_mistakes, which_mistake


def test_the_update_moves_a_learning_rate_of_the_way_to_its_target():
    q = np.zeros((2, 2))
    q[1] = [1.0, 3.0]
    assert expected_update(q, (0, 0, 1, 1.0, False), 0.5, 0.9) == 0.5 * (1.0 + 0.9 * 3.0)
    assert expected_update(q, (0, 0, 1, 1.0, True), 0.5, 0.9) == 0.5  # nothing after the last step


def test_random_cases_repeat_with_their_seed_and_hold_their_answers():
    def step(rng, state, next_state):
        return state, int(rng.integers(2)), next_state, -1.0, bool(rng.random() < 0.5)

    def table(rng):
        return rng.uniform(-1, 0, size=(5, 2))

    first, again = (random_cases(np.random.default_rng(7), 4, "a step", table, step, (0.8, 1.0)) for _ in range(2))
    assert [case[2] for case in first] == [case[2] for case in again]
    for name, q, one_step, lr, gamma, right in first:
        assert name == "a step" and one_step[0] != one_step[2] and 0.8 <= gamma <= 1.0
        assert right == expected_update(q, one_step, lr, gamma)


def test_a_usual_mistake_is_found_when_it_gives_every_answer():
    rng = np.random.default_rng(1)
    cases = [(rng.uniform(-1, 1, size=(4, 2)), (0, 1, 2, 1.0, False), 0.3, 0.9) for _ in range(3)]
    forgot_rate = [(case, case[1][3] + 0.9 * float(np.max(case[0][2]))) for case in cases]
    assert which_mistake(forgot_rate, update_mistakes).startswith("it forgot the learning rate")
    assert which_mistake([(case, 123.0) for case in cases], update_mistakes) is None
