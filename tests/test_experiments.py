"""Test games give comparable shares, and several experiments' curves share one plot."""

import numpy as np
import pytest

from helpers.envs import perfect_policy
from helpers.experiments import experiment_table, format_shares, mean_curve, outcome_shares, plot_experiments


def first_empty(board):
    return int(np.flatnonzero(board == 0)[0])


class Greedy:
    """Plays the first empty square; remembers the epsilon it was asked to play with."""

    def __init__(self):
        self.epsilon, self.seen = 0.7, []

    def get_action(self, state):
        self.seen.append(self.epsilon)
        return first_empty(state)


def test_shares_add_up_and_repeat_with_the_seed():
    shares = outcome_shares(first_empty, games=50, seed=3)
    assert set(shares) == {"win", "draw", "loss"} and sum(shares.values()) == pytest.approx(1)
    assert outcome_shares(first_empty, games=50, seed=3) == shares
    assert outcome_shares(first_empty, games=50, seed=4) != shares


def test_the_perfect_player_never_loses_and_draws_itself():
    assert outcome_shares(perfect_policy, games=60, seed=1)["loss"] == 0
    assert outcome_shares(perfect_policy, games=20, opponent="perfect", first_player="opponent")["draw"] == 1


def test_an_agent_plays_its_best_moves_and_gets_its_epsilon_back():
    agent = Greedy()
    outcome_shares(agent, games=5)
    assert set(agent.seen) == {0} and agent.epsilon == 0.7


def test_an_illegal_move_is_a_loss():
    assert outcome_shares(lambda board: 0, games=20)["loss"] > 0.5  # square 0 again on the second move


def test_bad_arguments_are_explained():
    with pytest.raises(ValueError, match="at least 1"):
        outcome_shares(first_empty, games=0)
    with pytest.raises(ValueError, match='opponent="random"'):
        outcome_shares(first_empty, opponent="itself")
    with pytest.raises(ValueError, match="first_player"):
        outcome_shares(first_empty, first_player="me")
    with pytest.raises(ValueError, match="no 'scores'"):
        plot_experiments({"a": [{"win": 1, "draw": 0, "loss": 0}]})
    with pytest.raises(ValueError, match="dictionary"):
        plot_experiments([])


def results(*wins, games=40):
    rng = np.random.default_rng(len(wins))
    return [{"win": w, "draw": 0.0, "loss": 1 - w, "scores": rng.choice([20.0, 10.0, -20.0], size=games).tolist()}
            for w in wins]


def test_one_line_per_experiment_with_its_test_in_the_legend():
    fig = plot_experiments({"fast": results(0.9, 0.8), "slow": results(0.5, games=30)}, window=5)
    ax = fig.axes[0]
    labels = [text.get_text() for text in ax.get_legend().get_texts()]
    assert labels == ["fast: tested 85% wins, 15% losses", "slow: tested 50% wins, 50% losses"]
    assert len(ax.lines[0].get_xdata()) == 40 and len(ax.lines[1].get_xdata()) == 30
    assert len(ax.collections) == 1  # a band for the experiment with two seeds only


def test_the_table_and_the_curve_sum_up_the_seeds():
    table = experiment_table({"fast": results(0.9, 0.8)})
    assert "fast" in table and "85%" in table and "(80%-90%)" in table
    assert format_shares({"win": 0.5, "draw": 0.25, "loss": 0.25}) == "wins 50%, draws 25%, losses 25%"
    curve = mean_curve(results(0.9, 0.8), every=10)
    assert len(curve) == 4 and all(-20 <= value <= 20 for value in curve)
