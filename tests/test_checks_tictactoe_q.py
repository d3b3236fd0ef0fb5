"""The tic-tac-toe Q-learning checkers pass right answers, fail stubs kindly, and name each usual mistake.

Exercise 4's thresholds (at least 90% wins, at most 3% losses, moving first against the random
player) were measured for the lesson's reference agent trained 8000 games (epsilon decay 0.999):
28 agent seeds, 1000 fresh games each, won 94.1% at the fewest (96.4% on average) and lost 1.4% at
the most (0.14% on average); none failed. A 300-game check of the weakest of them falls below 90%
wins about 0.1% of the time, and the one that lost 1.4% passes the 3% loss limit about 99% of the
time (binomial estimates, not measured runs). With 4000 training games, 40 agents through the real
check (``python benchmarks/grading_thresholds.py --lesson 10 --seeds 40``): 4, 3 and 3 of 40 failed
on the visible, hidden and fresh seeds, so the lesson trains 8000. With 8000, 10 agents through the
real check: 0 of 10 failed on each of the visible, hidden and fresh seeds (wins 92.7% at the fewest,
losses 1.0% at the most). The wrong answers below fail: the agent that ignores the mask plays a
taken square; the one whose table mixes up X and O updates the wrong row (trained 8000 games that
way it wins only 79.7% and loses 10.3%).
"""

import numpy as np
import pytest

from helpers.checks import CheckFailed
from helpers.checks.tictactoe_q import (check_agent_class, check_board_key, check_legal_actions,
                                       check_lesson_10_answers, check_trained_agent)
from helpers.envs.tictactoe import perfect_policy


def stub(*args, **kwargs):
    raise NotImplementedError()


# ---------------------------------------------------------------- right answers (the lesson's)

def board_key(board):
    key = 0
    for square in range(9):
        key += int(board[square]) * 3 ** square
    return key


def legal_actions(mask):
    return [int(square) for square in np.flatnonzero(mask)]


class TicTacToeAgent:
    def __init__(self, learning_rate=0.5, discount=0.9, epsilon=1.0, epsilon_decay=0.999, epsilon_min=0.05, seed=0):
        self.learning_rate, self.discount = learning_rate, discount
        self.epsilon, self.epsilon_decay, self.epsilon_min = epsilon, epsilon_decay, epsilon_min
        self.q = np.zeros((3 ** 9, 9))
        self.rng = np.random.default_rng(seed)

    def key(self, board):  # the pasted functions (agent_using swaps them)
        return board_key(board)

    def legal(self, mask):
        return legal_actions(mask)

    def moves(self, state):
        return self.legal(state == 0)

    def get_action(self, state):
        legal = self.moves(state)
        if self.rng.random() < self.epsilon:
            return int(self.rng.choice(legal))
        values = self.q[self.key(state)][legal]
        best = np.flatnonzero(values == np.max(values))
        return legal[int(self.rng.choice(best))]

    def train(self, experience):
        state, action, next_state, reward, terminated = experience
        target = reward
        if not terminated:
            target += self.discount * np.max(self.q[self.key(next_state)][self.legal(next_state == 0)])
        row = self.q[self.key(state)]
        row[action] += self.learning_rate * (target - row[action])

    def reduce_greediness(self):
        self.epsilon = max(self.epsilon * self.epsilon_decay, self.epsilon_min)


def test_right_answers_pass(capsys):
    check_board_key(board_key)
    check_board_key(board_key, seed=9, cases=40)
    check_legal_actions(legal_actions)
    check_legal_actions(legal_actions, seed=5)
    check_agent_class(TicTacToeAgent)
    check_agent_class(TicTacToeAgent, seed=3)
    out = capsys.readouterr().out
    assert "19682" not in out and "right row number" in out and "only ever plays empty squares" in out


@pytest.mark.parametrize("check", [check_board_key, check_legal_actions, check_agent_class])
def test_stubs_are_not_done(check):
    with pytest.raises(CheckFailed, match="isn't done yet"):
        check(stub)


# ---------------------------------------------------------------- Exercise 1

@pytest.mark.parametrize("wrong, words", [
    (lambda b: sum(int(c) * 3 ** (8 - i) for i, c in enumerate(b)), "wrong way round"),
    (lambda b: sum(int(c) * 10 ** i for i, c in enumerate(b)), "base 10"),
    (lambda b: board_key([(0, 2, 1)[int(c)] for c in b]), "swapped the two players"),
    (lambda b: int(sum(b)), "only added up"),
    (lambda b: tuple(int(c) for c in b), "one whole number"),
    (lambda b: float(board_key(b)), "decimal number"),
    (lambda b: None, "forget to `return`"),
])
def test_board_key_names_the_mistake(wrong, words):
    with pytest.raises(CheckFailed, match=words):
        check_board_key(wrong)


# ---------------------------------------------------------------- Exercise 2

@pytest.mark.parametrize("wrong, words", [
    (lambda mask: mask, "mask itself"),
    (lambda mask: [int(i) for i in np.flatnonzero(mask == 0)], "TAKEN squares"),
    (lambda mask: [int(i) + 1 for i in np.flatnonzero(mask)], "numbered from 0"),
    (lambda mask: [int(i) for i in np.flatnonzero(mask)][::-1], "smallest first"),
    (lambda mask: np.flatnonzero(mask).tolist() if mask.fill(0) is None else 0, "changed the mask"),
])
def test_legal_actions_names_the_mistake(wrong, words):
    with pytest.raises(CheckFailed, match=words):
        check_legal_actions(wrong)


def test_legal_actions_may_return_an_array(capsys):
    check_legal_actions(np.flatnonzero)
    assert "empty squares" in capsys.readouterr().out


# ---------------------------------------------------------------- Exercise 3

class IgnoresTheMask(TicTacToeAgent):
    """Chooses among all 9 squares, as if taken squares could be played."""

    def moves(self, state):
        return list(range(9))


class WrongSide(TicTacToeAgent):
    """Keys every board as the opponent would see it: X and O confused."""

    def key(self, board):
        return board_key(np.array([0, 2, 1])[np.asarray(board)])

    def get_action(self, state):
        legal = self.moves(state)
        values = self.q[self.key(state)][legal]
        if self.rng.random() < self.epsilon:
            return int(self.rng.choice(legal))
        return legal[int(self.rng.choice(np.flatnonzero(values == values.max())))]

    def train(self, experience):
        state, action, next_state, reward, terminated = experience
        target = reward if terminated else reward + self.discount * np.max(
            self.q[self.key(next_state)][legal_actions(next_state == 0)])
        self.q[self.key(state), action] += self.learning_rate * (target - self.q[self.key(state), action])


class LooksAheadAtTheEnd(TicTacToeAgent):
    def train(self, experience):
        state, action, next_state, reward, terminated = experience
        ahead = self.q[board_key(next_state)][legal_actions(next_state == 0)]
        target = reward + self.discount * (np.max(ahead) if len(ahead) else 0.0)
        self.q[board_key(state), action] += self.learning_rate * (target - self.q[board_key(state), action])


class LooksAheadAtTakenSquares(TicTacToeAgent):
    def train(self, experience):
        state, action, next_state, reward, terminated = experience
        target = reward if terminated else reward + self.discount * np.max(self.q[board_key(next_state)])
        self.q[board_key(state), action] += self.learning_rate * (target - self.q[board_key(state), action])


class NoLearningRate(TicTacToeAgent):
    def train(self, experience):
        state, action, next_state, reward, terminated = experience
        target = reward if terminated else reward + self.discount * np.max(
            self.q[board_key(next_state)][legal_actions(next_state == 0)])
        self.q[board_key(state), action] = target


class NoDiscount(TicTacToeAgent):
    def train(self, experience):
        state, action, next_state, reward, terminated = experience
        if terminated:
            target = reward
        else:
            target = reward + np.max(self.q[board_key(next_state)][legal_actions(next_state == 0)])
        self.q[board_key(state), action] += self.learning_rate * (target - self.q[board_key(state), action])


class LooksAheadFromTheBoardItMovedOn(TicTacToeAgent):
    def train(self, experience):
        state, action, next_state, reward, terminated = experience
        target = reward if terminated else reward + self.discount * np.max(
            self.q[board_key(state)][legal_actions(state == 0)])
        self.q[board_key(state), action] += self.learning_rate * (target - self.q[board_key(state), action])


class NoTieBreaking(TicTacToeAgent):
    def get_action(self, state):
        legal = self.moves(state)
        if self.rng.random() < self.epsilon:
            return int(self.rng.choice(legal))
        return legal[int(np.argmax(self.q[board_key(state)][legal]))]


class NoFloor(TicTacToeAgent):
    def reduce_greediness(self):
        self.epsilon *= self.epsilon_decay


class DictTable(TicTacToeAgent):
    def __init__(self, **settings):
        super().__init__(**settings)
        self.q = {}


@pytest.mark.parametrize("wrong, words", [
    (IgnoresTheMask, "taken"),
    (WrongSide, "swapped 1 and 2"),
    (LooksAheadAtTheEnd, "game is over"),
    (LooksAheadAtTakenSquares, "TAKEN square"),
    (NoLearningRate, "all the way"),
    (NoDiscount, "forgot the discount"),
    (LooksAheadFromTheBoardItMovedOn, "looked ahead from the wrong board"),
    (NoTieBreaking, "break ties at random"),
    (NoFloor, "floor"),
    (DictTable, r"np.zeros\(\(3 \*\* 9, 9\)\)"),
])
def test_agent_class_names_the_mistake(wrong, words):
    with pytest.raises(CheckFailed, match=words):
        check_agent_class(wrong)


# ---------------------------------------------------------------- Exercise 4

class Perfect:
    """Never loses: wins 99.5% against the random player when it moves first."""

    epsilon = 0.0

    def get_action(self, state):
        return perfect_policy(state)


def test_a_perfect_player_passes(capsys):
    check_trained_agent(Perfect(), games=200)
    assert "lost 0.0%" in capsys.readouterr().out


def test_an_untrained_agent_fails():
    with pytest.raises(CheckFailed, match="at least 90% wins"):
        check_trained_agent(TicTacToeAgent(), games=200)


def test_an_agent_that_plays_taken_squares_fails():
    with pytest.raises(CheckFailed, match="which is taken"):
        check_trained_agent(IgnoresTheMask(epsilon=0.0), games=50)


def test_a_thing_that_is_not_an_agent_fails_kindly():
    with pytest.raises(CheckFailed, match="epsilon"):
        check_trained_agent(lambda state: 0, games=5)


def test_no_agent_or_a_class_is_named():
    with pytest.raises(CheckFailed, match="isn.t done yet: there is no trained agent"):
        check_trained_agent(None)
    with pytest.raises(CheckFailed, match="not its class"):
        check_trained_agent(TicTacToeAgent)


def test_an_agent_of_an_older_class_is_refused():
    with pytest.raises(CheckFailed, match="Run the training cell again"):
        check_trained_agent(Perfect(), TicTacToeAgent, games=5)


# ---------------------------------------------------------------- Lesson 11, Exercise 1: the three pasted together

def agent_using(key, legal):
    """The right agent class, but one that uses the pasted ``key`` and ``legal`` functions (as a notebook's does)."""

    class Pasted(TicTacToeAgent):
        def key(self, board):
            return key(board)

        def legal(self, mask):
            return legal(mask)

    return Pasted


def shifted_key(board):
    return sum(int(board[square]) * 3 ** (square + 1) for square in range(9))


def small_shifted_key(board):  # a wrong row number that still fits in the table
    return shifted_key(board) % 3 ** 9


def test_lesson_10_answers_pass_together(capsys):
    check_lesson_10_answers(board_key, legal_actions, TicTacToeAgent, exercise="Exercise 1")
    check_lesson_10_answers(board_key, legal_actions, TicTacToeAgent, seed=1111, exercise="Exercise 1")
    out = capsys.readouterr().out
    assert "right row number" in out and "empty squares" in out and "only ever plays empty squares" in out


def test_lesson_10_answers_not_done():
    with pytest.raises(CheckFailed, match="Exercise 1 isn't done yet"):
        check_lesson_10_answers(stub, stub, TicTacToeAgent)


@pytest.mark.parametrize("key", [shifted_key, small_shifted_key])
def test_a_wrong_board_key_is_named_as_board_key(key):
    # The agent check alone blames train for it ("q[2] should become ..."): the board_key check comes first.
    with pytest.raises(CheckFailed) as failure:
        check_lesson_10_answers(key, legal_actions, agent_using(key, legal_actions), exercise="Exercise 1")
    message = str(failure.value)
    assert message.startswith("board_key(") and "3 ** (its number)" in message and "train" not in message, message


def test_legal_actions_that_return_the_mask_are_named_as_legal_actions():
    # The agent check alone says "get_action returned False".
    with pytest.raises(CheckFailed) as failure:
        check_lesson_10_answers(board_key, lambda mask: mask, agent_using(board_key, lambda mask: mask))
    message = str(failure.value)
    assert "legal_actions" in message and "mask itself" in message and "get_action" not in message, message
