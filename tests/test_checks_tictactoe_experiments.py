"""The experiment checker passes a right run_experiment, fails a stub kindly, and names each usual mistake.

Its thresholds (benchmarks/thresholds_11.py, 100 agent seeds each with the lesson's answer) are in
judge/lessons/tictactoe_experiments.py, their figures in benchmarks/README.md. A run that seeds
the agent but trains every seed on the same games (helpers.train(..., seed=0)) is not caught: the
judge sees only the results, and the agent's and the opponent's random numbers mix in every game.
"""

import re

import numpy as np
import pytest

import helpers
from helpers.checks import CheckFailed
from helpers.checks.tictactoe_experiments import check_run_experiment
from helpers.experiments import outcome_shares


def board_key(board):
    return int(np.asarray(board, dtype=np.int64) @ (3 ** np.arange(9)))


class TicTacToeAgent:
    def __init__(self, learning_rate=0.5, discount=0.9, epsilon=1.0, epsilon_decay=0.999, epsilon_min=0.05, seed=0):
        self.learning_rate, self.discount = learning_rate, discount
        self.epsilon, self.epsilon_decay, self.epsilon_min = epsilon, epsilon_decay, epsilon_min
        self.q = np.zeros((3 ** 9, 9))
        self.rng = np.random.default_rng(seed)

    def get_action(self, state):
        legal = [int(s) for s in np.flatnonzero(state == 0)]
        if self.rng.random() < self.epsilon:
            return int(self.rng.choice(legal))
        values = self.q[board_key(state)][legal]
        return legal[int(self.rng.choice(np.flatnonzero(values == np.max(values))))]

    def train(self, experience):
        state, action, next_state, reward, terminated = experience
        target = reward
        if not terminated:
            target += self.discount * np.max(self.q[board_key(next_state)][np.flatnonzero(next_state == 0)])
        row = self.q[board_key(state)]
        row[action] += self.learning_rate * (target - row[action])

    def reduce_greediness(self):
        self.epsilon = max(self.epsilon * self.epsilon_decay, self.epsilon_min)


def experiment(settings, seeds, games, opponent="random", first_player="agent", *, agent_seed=None,
               train_seed=None, shared_agent=False, make_agent=None, use_opponent=True, use_first=True,
               test_first=True, test_new=False, keep=None, counts=False, fixed_games=None, test_opponent=False):
    """The lesson's answer, with switches that turn it into a usual wrong one."""
    results, agent = [], None
    for seed in seeds:
        if agent is None or not shared_agent:
            agent = make_agent(seed) if make_agent else TicTacToeAgent(
                **settings, seed=seed if agent_seed is None else agent_seed)
        against = (agent if opponent == "itself" else opponent) if use_opponent else "random"
        env = helpers.make("TicTacToe-v0", opponent=against, first_player=first_player if use_first else "agent")
        n = fixed_games or games
        scores = helpers.train(env, agent, games=n, seed=seed if train_seed is None else train_seed, progress=False)
        tested = TicTacToeAgent(**settings, seed=seed) if test_new else agent
        if test_opponent:  # tests against the training opponent too (the exercise says: the random player)
            shares = outcome_shares(tested, seed=seed, opponent=opponent, first_player=first_player)
        else:
            shares = outcome_shares(tested, seed=seed, first_player=first_player if test_first else "agent")
        if counts:
            shares = {k: v * 200 for k, v in shares.items()}
        result = {**shares, "scores": scores}
        results.append({k: result[k] for k in keep} if keep else result)
    return results


def wrong(**switches):
    def run_experiment(settings, seeds, games, opponent="random", first_player="agent"):
        return experiment(settings, seeds, games, opponent, first_player, **switches)
    return run_experiment


def right(settings, seeds, games, opponent="random", first_player="agent"):
    return experiment(settings, seeds, games, opponent, first_player)


def stub(settings, seeds, games, opponent="random", first_player="agent"):
    raise NotImplementedError()


def test_the_right_answer_passes(capsys):
    check_run_experiment(right)
    check_run_experiment(right, seed=1111)
    out = capsys.readouterr().out
    assert "one result per seed" in out and "learning_rate 0 tested" in out


def test_a_stub_is_not_done():
    with pytest.raises(CheckFailed, match="isn't done yet"):
        check_run_experiment(stub)


def _fails(answer, *words):
    with pytest.raises(CheckFailed) as failure:
        check_run_experiment(answer)
    message = str(failure.value)
    for word in words:
        assert word in message, message
    assert not re.search(r"(?<!\.)\.\.(?!\.)", message), message  # no double full stop (an ellipsis is fine)
    assert "'discount': 0.9" not in message, message  # the settings that matter, not the whole dictionary
    return message


def test_usual_mistakes_are_named():
    _fails(lambda settings, seeds, games, opponent="random", first_player="agent": None, "forget `return results`")
    _fails(wrong(agent_seed=0, train_seed=0), "trained exactly the same way")
    _fails(wrong(shared_agent=True), "must make a new agent for each seed", "was reused")
    _fails(wrong(agent_seed=0), "agent's own random numbers")  # only the games are seeded, not the agent
    _fails(wrong(make_agent=lambda seed: TicTacToeAgent(seed=seed)), "always moves at", "**settings")
    _fails(wrong(counts=True), "between 0 and 1")
    _fails(wrong(keep=("win", "loss", "scores")), "no 'draw'")
    _fails(wrong(fixed_games=50), "games=100")
    _fails(wrong(test_new=True), "clearly better")  # tests a new agent, not the trained one
    _fails(wrong(use_opponent=False), "perfect player never loses")
    _fails(wrong(use_first=False, test_first=False), "first_player=first_player")


def test_a_seedless_or_word_passing_answer_is_named():
    def unseeded(settings, seeds, games, opponent="random", first_player="agent"):
        return experiment(settings, seeds, games, opponent, first_player,
                          make_agent=lambda seed: TicTacToeAgent(**settings, seed=None))
    _fails(unseeded, "ran a second time")

    def passes_the_word(settings, seeds, games, opponent="random", first_player="agent"):
        results = []
        for seed in seeds:
            agent = TicTacToeAgent(**settings, seed=seed)
            scores = helpers.train(helpers.make("TicTacToe-v0", opponent=opponent, first_player=first_player),
                                   agent, games=games, seed=seed, progress=False)
            results.append({**outcome_shares(agent, seed=seed, first_player=first_player), "scores": scores})
        return results
    _fails(passes_the_word, "opponent=agent")


def test_each_side_is_tested_where_it_trained():
    # Trained as O but tested as X (outcome_shares(agent, seed=seed)): learning_rate 0 then wins like a random X.
    _fails(wrong(test_first=False), "about 29%", "the test was played as X", "first_player=first_player")
    # Tested as O but trained as X.
    _fails(wrong(use_first=False), "still played X in training", "first_player=first_player")


def test_the_test_is_against_the_random_player():
    _fails(wrong(test_opponent=True), "won none of its test games", "with no")  # tested against the perfect player

    def tests_against_itself(settings, seeds, games, opponent="random", first_player="agent"):
        return experiment(settings, seeds, games, opponent, first_player, test_opponent=opponent != "perfect")
    _fails(tests_against_itself, "crashed with ValueError", "always 200 games against the random player")
