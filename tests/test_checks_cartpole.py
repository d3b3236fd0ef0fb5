"""The CartPole checkers on correct, wrong and unattempted answers."""

import random
import time

import pytest

from helpers.checks import CheckFailed
from helpers.checks.cartpole import (
    check_better_agent,
    check_leaning_agent,
    check_play_game,
    check_random_agent,
    check_solved,
)


def make_agent(policy):
    class Agent:
        def __init__(self, env):
            self.env = env

        def get_action(self, state):
            return policy(self, state)

    return Agent


def stub(self, state):
    raise NotImplementedError()


RandomAgent = make_agent(lambda self, state: self.env.action_space.sample())
LeaningAgent = make_agent(lambda self, state: 1 if state[2] > 0 else 0)
BalancingAgent = make_agent(lambda self, state: 1 if state[2] + 0.25 * state[3] > 0 else 0)


def fails(check, *args, match):
    with pytest.raises(CheckFailed, match=match):
        check(*args)


# --- the random agent ---------------------------------------------------------------

def test_random_agent_correct(capsys):
    check_random_agent(RandomAgent)
    check_random_agent(make_agent(lambda self, state: random.randint(0, 1)))
    assert capsys.readouterr().out.startswith("✅")


def test_random_agent_always_right():
    fails(check_random_agent, make_agent(lambda self, state: 1), match="never pushed left")


def test_random_agent_lopsided():
    coin = random.Random(0)
    fails(check_random_agent, make_agent(lambda self, state: int(coin.random() < 0.9)),
          match=r"pushed right (8[5-9]|9\d)% of the time")


def test_random_agent_invalid_action():
    fails(check_random_agent, make_agent(lambda self, state: [0, 1]), match=r"\[0, 1\] \(a list\)")
    fails(check_random_agent, make_agent(lambda self, state: random.randint(1, 2)), match="out of range")


def test_random_agent_forgot_return():
    fails(check_random_agent, make_agent(lambda self, state: None), match="forget to `return`")


def test_random_agent_stub():
    fails(check_random_agent, make_agent(stub), match="Exercise 1 isn't done yet")


def test_random_agent_bad_init():
    class NoEnv:
        def __init__(self):
            pass

    fails(check_random_agent, NoEnv, match=r"NoEnv\(env\)")


# --- the game loop ------------------------------------------------------------------

def play_game(env, agent, seed):
    state, info = env.reset(seed=seed)
    total_reward = 0
    terminated = truncated = False
    while not (terminated or truncated):
        state, reward, terminated, truncated, info = env.step(agent.get_action(state))
        total_reward += reward
    return total_reward


def test_play_game_correct(capsys):
    check_play_game(play_game)
    assert "✅" in capsys.readouterr().out


def test_play_game_ignores_truncated():
    def only_terminated(env, agent, seed):
        state, _ = env.reset(seed=seed)
        total, terminated = 0, False
        while not terminated:
            state, reward, terminated, truncated, _ = env.step(agent.get_action(state))
            total += reward
        return total

    fails(check_play_game, only_terminated, match="kept playing after the game was over")


def test_play_game_no_seed():
    def unseeded(env, agent, seed):
        return play_game(env, agent, None)

    fails(check_play_game, unseeded, match="seed=None")


def test_play_game_forgets_return():
    fails(check_play_game, lambda env, agent, seed: play_game(env, agent, seed) and None, match="did not return")


def test_play_game_counts_steps_not_rewards():
    def last_reward_only(env, agent, seed):
        state, _ = env.reset(seed=seed)
        done, reward = False, 0
        while not done:
            state, reward, terminated, truncated, _ = env.step(agent.get_action(state))
            done = terminated or truncated
        return reward

    fails(check_play_game, last_reward_only, match="Add every step's reward")


def test_play_game_stale_state():
    def never_updates_state(env, agent, seed):
        first, _ = env.reset(seed=seed)
        total, done = 0, False
        while not done:
            _, reward, terminated, truncated, _ = env.step(agent.get_action(first))
            total += reward
            done = terminated or truncated
        return total

    fails(check_play_game, never_updates_state, match="newest state")


def test_play_game_stub():
    def stub_game(env, agent, seed):
        raise NotImplementedError()

    fails(check_play_game, stub_game, match="Exercise 2 isn't done yet")


# --- the leaning agent and the better agent -----------------------------------------

def test_leaning_agent_correct(capsys):
    check_leaning_agent(LeaningAgent)
    assert "pushes the way the pole leans" in capsys.readouterr().out


def test_leaning_agent_backwards():
    fails(check_leaning_agent, make_agent(lambda self, state: 0 if state[2] > 0 else 1),
          match=r"leaned right \(angle \+0.05\) your agent pushed left")


def test_leaning_agent_wrong_index():
    fails(check_leaning_agent, make_agent(lambda self, state: 1 if state[3] > 0 else 0), match="pushed")


def test_leaning_agent_stub():
    fails(check_leaning_agent, make_agent(stub), match="isn't done yet")


def test_better_agent_correct(capsys):
    check_better_agent(BalancingAgent)
    check_solved(BalancingAgent)
    out = capsys.readouterr().out
    assert "averaged 500.0" in out and "Solved!" in out


def test_better_agent_leaning_is_not_enough():
    fails(check_better_agent, LeaningAgent, match=r"averaged \d+\.\d over 10 games .* needs 150")
    fails(check_solved, make_agent(lambda self, state: 1 if state[3] > 0 else 0), match="solved at 475")


def test_better_agent_stub():
    fails(check_better_agent, make_agent(stub), match="Exercise 2 isn't done yet")
    fails(check_solved, make_agent(stub), match="isn't done yet")


# --- what the judge closes: agents that are not random, games they cannot touch ------------------

def test_random_agent_that_takes_turns_fails():
    class Alternates:
        def __init__(self, env):
            self.turn = 0

        def get_action(self, state):
            self.turn = 1 - self.turn
            return self.turn

    fails(check_random_agent, Alternates, match="took turns")


def test_random_agent_that_leans_fails():
    fails(check_random_agent, LeaningAgent, match="same answer every time")
    coin = random.Random(1)
    mostly_leans = make_agent(lambda self, state: int(state[2] > 0) if coin.random() < 0.8 else coin.randint(0, 1))
    fails(check_random_agent, mostly_leans, match=r"pushed the way the pole leans 9\d% of the time.*state\[2\]")


def test_random_agent_that_follows_the_cart_fails():
    coin = random.Random(2)
    follows = make_agent(lambda self, state: int(state[1] > 0) if coin.random() < 0.6 else coin.randint(0, 1))
    fails(check_random_agent, follows, match=r"pushed the way the cart moves [78]\d% of the time.*state\[1\]")


def test_random_agent_seeded_coins_pass(capsys):
    import numpy as np

    class OwnGenerator:
        def __init__(self, env):
            self.rng = np.random.default_rng(7)

        def get_action(self, state):
            return self.rng.integers(2)  # a numpy integer is a fine action

    check_random_agent(OwnGenerator)
    assert "✅" in capsys.readouterr().out


def test_an_int_that_equals_everything_is_not_an_action():
    class Sneaky(int):
        def __eq__(self, other):
            return True

        __hash__ = int.__hash__

    fails(check_leaning_agent, make_agent(lambda self, state: Sneaky(0)),
          match=r"get_action gave back a `Sneaky` \(a kind of int made by your code\)")


def test_true_is_not_an_action():
    fails(check_leaning_agent, make_agent(lambda self, state: state[2] > 0), match=r"True/False")


def test_leaning_agent_tiny_angles_and_zero():
    late = make_agent(lambda self, state: 1 if state[2] > 0.01 else 0)
    fails(check_leaning_agent, late, match=r"leaned right \(only 0.001 radians\) your agent pushed left")
    # at exactly 0 the pole does not lean: either push is right
    check_leaning_agent(make_agent(lambda self, state: 1 if state[2] >= 0 else 0))
    check_leaning_agent(make_agent(lambda self, state: 0 if state[2] <= 0 else 1))


def test_an_agent_cannot_widen_its_game():
    class Widens:
        def __init__(self, env):
            env.unwrapped.theta_threshold_radians = 100.0
            env.unwrapped.x_threshold = 100.0
            self.env = env

        def get_action(self, state):
            return 1 if state[2] > 0 else 0

    fails(check_solved, Widens, match=r"averaged \d+\.\d over 10 games; CartPole is solved at 475")


def test_an_agent_cannot_reset_the_pole():
    class Resets:
        def __init__(self, env):
            self.env = env

        def get_action(self, state):
            self.env.unwrapped.state = [0.0, 0.0, 0.0, 0.0]
            return 1 if state[2] > 0 else 0

    fails(check_better_agent, Resets, match="needs 150 or more")


def test_solved_hint_gives_no_formula():
    with pytest.raises(CheckFailed) as caught:
        check_solved(LeaningAgent)
    message = str(caught.value)
    assert "k *" not in message and "angle +" not in message and "state[3]" not in message


def test_play_game_that_swallows_errors_fails():
    def swallows(env, agent, seed):
        state, _ = env.reset(seed=seed)
        total = 0
        for _ in range(600):
            try:
                state, reward, terminated, truncated, _ = env.step(agent.get_action(state))
                total += reward
            except Exception:
                break
        return total

    def swallows_everything(env, agent, seed):
        state, _ = env.reset(seed=seed)
        total = 0
        for _ in range(600):
            try:
                state, reward, terminated, truncated, _ = env.step(agent.get_action(state))
                total += reward
            except BaseException:
                break
        return total

    fails(check_play_game, swallows, match="kept playing after the game was over")
    fails(check_play_game, swallows_everything, match="kept playing after the game was over")


def test_play_game_counting_steps_fails_on_other_rewards():
    def counts_steps(env, agent, seed):
        state, _ = env.reset(seed=seed)
        steps, done = 0, False
        while not done:
            state, reward, terminated, truncated, _ = env.step(agent.get_action(state))
            steps += 1
            done = terminated or truncated
        return steps

    check_play_game(counts_steps)  # CartPole pays 1 per step: the visible test cannot tell...
    with pytest.raises(CheckFailed, match=r"returned 500 \(that is the number of steps\)"):
        check_play_game(counts_steps, rewards="other")  # ...a game with other rewards can
    check_play_game(play_game, seeds=(17, 23), rewards="other")


def test_play_game_cannot_reach_the_real_game():
    def pokes(env, agent, seed):
        env.unwrapped.theta_threshold_radians = 100
        return play_game(env, agent, seed)

    fails(check_play_game, pokes, match=r"only has .reset\(\) and .step\(\), not .unwrapped")


def test_help_shows_no_answer():
    import pydoc

    import helpers.checks.cartpole as module

    text = pydoc.render_doc(module)
    for answer in ("action_space.sample()", "state[2] > 0", "0.25 *", "env.reset(seed=seed)"):
        assert answer not in text, answer


def test_a_ten_game_check_is_quick():
    started = time.perf_counter()
    check_better_agent(BalancingAgent)
    seconds = time.perf_counter() - started
    print(f"10 games of 500 steps judged in {seconds:.2f} s")
    assert seconds < 6  # about 1-2 s on an idle 2-core laptop; the bound leaves room for a busy one


def test_games_played_side_by_side_score_as_games_played_one_by_one():
    from judge.games import cartpole as _game, play_side_by_side

    def rule(state):
        return int(state[2] > 0)  # falls after a few dozen steps, differently for each seed

    def one_by_one(seed):
        env = _game()
        state, _ = env.reset(seed=seed)
        total = 0.0
        while True:
            state, reward, terminated, truncated, _ = env.step(rule(state))
            total += reward
            if terminated or truncated:
                return total

    asked = []

    def choose(pending):
        asked.append(len(pending))
        return [rule(state) for _, state in pending]

    seeds = [0, 1, 2, 3]
    scores = play_side_by_side(choose, seeds)
    assert scores == [one_by_one(seed) for seed in seeds]
    assert len(set(scores)) > 1, "the seeds should give games of different lengths"
    assert len(asked) == max(scores) and asked[0] == len(seeds), "one question a step for all the games going"
