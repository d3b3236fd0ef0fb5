"""Lesson 10 (tic-tac-toe, trained): how trained agents fare in Exercise 4's check, and what the wrong ones do.

Run from the repository root:  python benchmarks/grading_thresholds.py --lesson 10 [--seeds 30] [--games 300]

1. The reference agent (the solution notebook's ``TicTacToeAgent``) is trained with the lesson's
   settings (``GAMES`` games against the random player) once per agent seed; each trained agent
   then plays the check's games, exactly as graded (``tictactoe_q.TrainedAgent``), on the visible
   seed (0), the hidden one (2027) and a fresh one never graded. The table gives the fewest wins,
   the most losses, and how many agents fail (below 90% wins or above 3% losses).
2. Wrong answers: an agent that ignores the action mask, one whose table mixes up X and O (it
   learns under the board seen from the opponent's side but plays from its own), and one that
   never trains: which check stops each.
"""

from __future__ import annotations

import time

import numpy as np

import helpers
from judge.session import LocalStudent, judge_session
from judge.lessons.tictactoe_q import MAX_LOSSES, MIN_WINS, AgentClass, TrainedAgent
from helpers.checks.tictactoe_q import agent_adapters
from solutions import reference_answers

LESSON = "10-tic-tac-toe-training"
SEEDS = {"visible (seed 0)": 0, "hidden (seed 2027)": 2027, "fresh (seed 555)": 555}


def _play(agent, seed: int, games: int) -> tuple[str, float, float]:
    """The check's verdict, and the share of wins and losses it reported."""
    def move(state):
        with helpers.greedy(agent):
            value = agent.get_action(np.array(state))
        return int(value) if isinstance(value, (int, np.integer)) else value

    reply = judge_session(TrainedAgent(seed=seed, games=games), LocalStudent({"move": move}), "Exercise 4")
    words = reply["message"]
    try:
        won = float(words.split("won ")[1].split("%")[0]) / 100
        lost = float(words.split("lost ")[1].split("%")[0]) / 100
    except (IndexError, ValueError):
        won = lost = float("nan")
    return reply["verdict"], won, lost


def _trained(agent_class, seed: int, games: int):
    agent = agent_class(seed=seed)
    helpers.train(helpers.make("TicTacToe-v0"), agent, games=games, seed=seed, progress=False)
    return agent


GRADED_GAMES = 300  # what check_trained_agent plays, visible and hidden


def measure(seeds: int = 30, games: int = 300) -> None:
    """``seeds`` agent seeds; the fresh check plays ``games`` games (at least GRADED_GAMES)."""
    answers = reference_answers(LESSON)
    agent_class, board_key, legal_actions = answers["TicTacToeAgent"], answers["board_key"], answers["legal_actions"]
    training = 8000  # GAMES in the lesson's training cell
    print(f"Lesson 10, Exercise 4: reference agent, {training} training games, agent seeds 0-{seeds - 1}, "
          f"{GRADED_GAMES} games per check ({max(games, GRADED_GAMES)} fresh); "
          f"pass = at least {MIN_WINS:.0%} wins and at most {MAX_LOSSES:.0%} losses")
    results = {name: [] for name in SEEDS}
    started = time.time()
    for agent_seed in range(seeds):
        agent = _trained(agent_class, agent_seed, training)
        for name, seed in SEEDS.items():
            results[name].append(_play(agent, seed, GRADED_GAMES if seed != 555 else max(games, GRADED_GAMES)))
    print(f"  ({time.time() - started:.0f} s)")
    print(f"  {'games':20} {'fewest wins':>12} {'mean wins':>10} {'most losses':>12} {'mean losses':>12} {'failed':>8}")
    for name, rows in results.items():
        wins = np.array([w for _, w, _ in rows])
        losses = np.array([lo for _, _, lo in rows])
        failed = sum(verdict != "pass" for verdict, _, _ in rows)
        print(f"  {name:20} {wins.min():12.1%} {wins.mean():10.1%} {losses.max():12.1%} {losses.mean():12.2%} "
              f"{failed:5}/{len(rows)}")

    class IgnoresTheMask(agent_class):
        def get_action(self, state):
            if self.rng.random() < self.epsilon:
                return int(self.rng.integers(9))
            values = self.q[board_key(state)]
            return int(self.rng.choice(np.flatnonzero(values == np.max(values))))

    def swapped(board):
        return board_key(np.array([0, 2, 1])[np.asarray(board)])

    class MixesUpXAndO(agent_class):
        def train(self, experience):
            state, action, next_state, reward, terminated = experience
            target = reward
            if not terminated:
                target += self.discount * np.max(self.q[swapped(next_state)][legal_actions(next_state == 0)])
            self.q[swapped(state), action] += self.learning_rate * (target - self.q[swapped(state), action])

    class NeverTrains(agent_class):
        def train(self, experience):
            pass

    print("  wrong answers (agent seed 0), the check of Exercise 3 and of Exercise 4 (visible seed):")
    for name, wrong in (("ignores the action mask", IgnoresTheMask), ("mixes up X and O", MixesUpXAndO),
                        ("never trains", NeverTrains)):
        ex3 = judge_session(AgentClass(seed=0), LocalStudent(agent_adapters(wrong)), "Exercise 3")
        verdict, won, lost = _play(_trained(wrong, 0, training), 0, GRADED_GAMES)
        print(f"  {name:24} Exercise 3: {ex3['verdict']:5} ({ex3['message'][:90]}...)")
        print(f"  {'':24} Exercise 4: {verdict:5} wins {won:.1%}, losses {lost:.1%}")
