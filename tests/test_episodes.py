"""run_episode, train, evaluate and greedy: the loops every lesson uses."""

import gymnasium as gym
import numpy as np
import pytest

import helpers
from helpers.episodes import Experience, evaluate, greedy, run_episode, train


def balance(state):
    return int(state[2] + 0.25 * state[3] > 0)


def always_right(state):
    return 1


class Recorder:
    """A learning agent that records everything the loop tells it."""

    def __init__(self, env, seed=0):
        self.env = env
        self.rng = np.random.default_rng(seed)
        self.experiences = []
        self.games = 0
        self.epsilon = 1.0

    def get_action(self, state):
        return int(self.rng.integers(self.env.action_space.n))

    def train(self, experience):
        self.experiences.append(experience)

    def reduce_greediness(self):
        self.games += 1
        self.epsilon *= 0.5


def test_run_episode_adds_up_rewards_and_steps():
    env = helpers.make("CartPole-v1")
    result = run_episode(env, always_right, seed=3)
    assert result.terminated and not result.truncated
    assert result.total_reward == result.steps  # CartPole pays 1 per step
    assert run_episode(env, always_right, seed=3).steps == result.steps


def test_time_limit_is_truncated_not_terminated():
    env = helpers.make("CartPole-v1")
    result = run_episode(env, balance, seed=0)
    assert (result.steps, result.truncated, result.terminated) == (500, True, False)


def test_experience_marks_only_real_endings_as_terminal():
    env = helpers.make("CartPole-v1", max_episode_steps=20)
    cut = Recorder(env)
    run_episode(env, _Scripted(cut, balance), seed=0, learn=True)
    assert len(cut.experiences) == 20
    assert not any(e.terminated for e in cut.experiences)  # the time limit is not a real ending

    fell = Recorder(env)
    result = run_episode(env, _Scripted(fell, always_right), seed=0, learn=True)
    assert result.terminated
    assert [e.terminated for e in fell.experiences] == [False] * (result.steps - 1) + [True]


def test_experiences_chain_states_in_course_order():
    env = helpers.make("CartPole-v1")
    agent = Recorder(env)
    run_episode(env, agent, seed=1, learn=True)
    first, second = agent.experiences[:2]
    assert isinstance(first, Experience)
    state, action, next_state, reward, terminated = first  # the order the course unpacks
    np.testing.assert_array_equal(next_state, second.state)
    assert reward == 1.0 and terminated is False and action in (0, 1)


def test_train_calls_reduce_greediness_once_per_game_and_returns_scores():
    env = helpers.make("CartPole-v1")
    agent = Recorder(env)
    scores = train(env, agent, 7, seed=0, progress=False)
    assert agent.games == 7
    assert len(scores) == 7
    assert sum(scores) == len(agent.experiences)  # one point per step in CartPole


def test_train_is_reproducible_with_a_seed():
    env = helpers.make("CartPole-v1")
    first = train(env, Recorder(env, seed=5), 5, seed=11, progress=False)
    again = train(env, Recorder(env, seed=5), 5, seed=11, progress=False)
    other = train(env, Recorder(env, seed=5), 5, seed=12, progress=False)
    assert first == again
    assert first != other


def test_train_reports_each_game():
    env = helpers.make("CartPole-v1")
    seen = []
    scores = train(env, Recorder(env), 4, seed=0, progress=False, on_game=lambda i, s: seen.append((i, s)))
    assert seen == list(enumerate(scores))


def test_progress_bar_writes_to_stdout_only(capfd):
    env = helpers.make("CartPole-v1")
    train(env, Recorder(env), 3, seed=0, progress=True)
    out, err = capfd.readouterr()
    assert "Training" in out and "3/3" in out
    assert err == ""


def test_train_explains_an_agent_that_cannot_learn():
    env = helpers.make("CartPole-v1")
    with pytest.raises(TypeError, match="train\\(experience\\) method"):
        train(env, always_right, 3)
    with pytest.raises(ValueError, match="at least 1"):
        train(env, Recorder(env), 0)


def test_evaluate_is_reproducible_for_sampling_agents():
    env = helpers.make("CartPole-v1")

    def sampler(state):
        return env.action_space.sample()

    first = evaluate(env, sampler, seeds=range(5))
    assert isinstance(first, np.ndarray) and first.shape == (5,)
    np.testing.assert_array_equal(first, evaluate(env, sampler, seeds=range(5)))
    assert not np.array_equal(first, evaluate(env, sampler, seeds=range(5, 10)))


def test_evaluate_does_not_train():
    env = helpers.make("CartPole-v1")
    agent = Recorder(env)
    evaluate(env, agent, seeds=[0, 1])
    assert agent.experiences == [] and agent.games == 0


def test_evaluate_needs_seeds():
    with pytest.raises(ValueError, match="at least one seed"):
        evaluate(helpers.make("CartPole-v1"), always_right, seeds=[])


def test_greedy_switches_epsilon_off_and_restores_it():
    agent = Recorder(helpers.make("CartPole-v1"))
    agent.epsilon = 0.3
    with pytest.raises(RuntimeError):
        with greedy(agent):
            assert agent.epsilon == 0
            raise RuntimeError
    assert agent.epsilon == 0.3
    with pytest.raises(AttributeError, match="no epsilon"):
        with greedy(always_right):
            pass


def test_not_an_agent():
    with pytest.raises(TypeError, match="get_action"):
        run_episode(helpers.make("CartPole-v1"), object())


def test_max_steps_stops_early():
    result = run_episode(gym.make("CartPole-v1"), balance, seed=0, max_steps=12)
    assert result.steps == 12 and not (result.terminated or result.truncated)


class _Scripted:
    """Delegates learning to ``learner`` but acts with ``policy``."""

    def __init__(self, learner, policy):
        self.learner, self.get_action = learner, policy

    def train(self, experience):
        self.learner.train(experience)
