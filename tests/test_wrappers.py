"""ValidateAction and make: invalid actions get a message a beginner can act on."""

import gymnasium as gym
import numpy as np
import pytest

import helpers
from helpers.wrappers import InvalidActionError, ValidateAction, make


def test_make_renders_images_and_validates():
    env = make("CartPole-v1")
    assert env.render_mode == "rgb_array"
    assert isinstance(env, ValidateAction)
    env.reset(seed=0)
    env.step(np.int64(1))  # numpy whole numbers are fine


@pytest.mark.parametrize(
    "action, words",
    [
        (2, "2 (a whole number), which is out of range"),
        (-1, "out of range"),
        ([1, 0], "[1, 0] (a list)"),
        (0.5, "0.5 (a decimal number)"),
        (True, "True/False"),
        (None, "forget to `return`"),
        ("left", "'left' (a str)"),
    ],
)
def test_cartpole_messages_name_the_action_and_the_valid_ones(action, words):
    env = make("CartPole-v1")
    env.reset(seed=0)
    with pytest.raises(InvalidActionError) as error:
        env.step(action)
    message = str(error.value)
    assert message.startswith("CartPole-v1: your agent returned")
    assert words in message
    assert "0 (push left) or 1 (push right)" in message


def test_lunar_lander_gets_our_message_not_a_box2d_traceback():
    env = make("LunarLander-v3")
    env.reset(seed=0)
    with pytest.raises(InvalidActionError, match="fire main engine"):
        env.step(4)


def test_continuous_actions():
    env = make("MountainCarContinuous-v0")
    env.reset(seed=0)
    env.step([0.5])
    env.step(np.array([-1.0], dtype=np.float32))
    with pytest.raises(InvalidActionError, match=r"0.5 \(a decimal number\).*a list of 1 decimal number"):
        env.step(0.5)
    with pytest.raises(InvalidActionError, match="out of range"):
        env.step([3.0])
    with pytest.raises(InvalidActionError, match="nan"):
        env.step([float("nan")])


def test_a_game_with_many_actions_lists_the_range():
    env = make("FrozenLake-v1")
    env.reset(seed=0)
    with pytest.raises(InvalidActionError, match="one whole number: 0 \\(left\\), 1 \\(down\\)"):
        env.step(7)
    assert helpers.spaces.describe_discrete(gym.spaces.Discrete(9)) == "one whole number from 0 to 8"


def test_wrapping_an_env_without_spec_uses_its_class_name():
    from gymnasium.envs.classic_control import CartPoleEnv

    env = ValidateAction(CartPoleEnv())
    env.reset(seed=0)
    with pytest.raises(InvalidActionError, match="^CartPoleEnv: "):
        env.step(5)


def test_valid_actions_pass_through_unchanged():
    plain, checked = gym.make("CartPole-v1"), make("CartPole-v1")
    a, _ = plain.reset(seed=4)
    b, _ = checked.reset(seed=4)
    for action in (0, 1, 1, 0):
        a = plain.step(action)[0]
        b = checked.step(action)[0]
    np.testing.assert_array_equal(a, b)


def test_the_quick_path_gives_the_same_messages():
    """Actions that skip the full check and actions that do not are told apart exactly as before."""
    env = make("MountainCarContinuous-v0")
    env.reset(seed=0)
    env.step(np.array([0.25], dtype=np.float32))  # plainly valid: the quick path
    for bad, words in [(np.array([np.nan], dtype=np.float32), "nan"),
                       (np.array([2.0], dtype=np.float32), "out of range"),
                       (np.array([0.1, 0.2], dtype=np.float32), "a list of 1 decimal number")]:
        with pytest.raises(InvalidActionError, match=words):
            env.step(bad)
    lake = make("FrozenLake-v1")
    lake.reset(seed=0)
    lake.step(np.int64(1))
    for bad in (True, np.bool_(False), 4, np.uint8(9), 1.0):
        with pytest.raises(InvalidActionError, match="^FrozenLake-v1: your agent returned"):
            lake.step(bad)


def test_a_changed_action_space_is_checked_against_the_new_one():
    env = make("CartPole-v1")
    env.reset(seed=0)
    env.step(1)
    env.action_space = gym.spaces.Discrete(1)
    with pytest.raises(InvalidActionError, match="out of range"):
        env.step(1)


def test_the_spec_makes_the_same_game_again():
    """ValidateAction records its arguments, so Gymnasium can remake a course game from its spec."""
    env = gym.make(make("FrozenLake-v1").spec)
    assert isinstance(env, ValidateAction) and env.render_mode == "rgb_array"
    env.reset(seed=0)
    with pytest.raises(InvalidActionError, match="^FrozenLake-v1: "):
        env.step(7)
    names = {0: "stay", 1: "move"}
    again = gym.make(ValidateAction(gym.make("CartPole-v1"), action_names=names).spec)
    again.reset(seed=0)
    with pytest.raises(InvalidActionError, match=r"0 \(stay\) or 1 \(move\)"):
        again.step(2)
