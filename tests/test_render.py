"""Episode recording and inline GIFs."""

import base64
import io
import re

import gymnasium as gym
import numpy as np
import pytest
from PIL import Image

import helpers
from helpers.render import (HOLD_SECONDS, MAX_FRAMES, MIN_SECONDS, GifDisplay, _record, frames_to_gif, record_episode,
                            show_episode)


def balance(state):
    return int(state[2] + 0.25 * state[3] > 0)


def decode(html):
    data = re.search(r'src="data:image/gif;base64,([^"]+)"', html).group(1)
    return base64.b64decode(data)


def durations(image):
    """Seconds each frame of a GIF is shown."""
    shown = []
    for index in range(image.n_frames):
        image.seek(index)
        shown.append(image.info["duration"] / 1000)
    return shown


def test_a_full_cartpole_game_makes_a_gif_under_one_megabyte():
    shown = show_episode(helpers.make("CartPole-v1"), balance, seed=0)
    gif = decode(shown._repr_html_())
    assert len(gif) < 1_000_000
    image = Image.open(io.BytesIO(gif))
    assert image.format == "GIF" and image.is_animated
    assert image.size == (480, 320)  # 600 x 400 shrunk to GIF_WIDTH
    assert 240 <= image.n_frames <= 251  # one step in two (the encoder merges frames that repeat)
    seconds = durations(image)
    assert min(seconds) == pytest.approx(0.04)  # the game's 50 steps a second, one frame in two
    assert sum(seconds) == pytest.approx(251 * 0.04 + HOLD_SECONDS)  # 10 s, then the last frame is held
    assert seconds[-1] >= HOLD_SECONDS
    assert "Score 500 in 500 steps (time ran out)" in shown._repr_html_()


def test_a_short_game_is_slowed_down_to_be_watched():
    always_right = show_episode(helpers.make("CartPole-v1"), lambda state: 1, seed=0)
    image = Image.open(io.BytesIO(decode(always_right._repr_html_())))
    seconds = durations(image)
    assert image.size[0] >= 450
    assert image.n_frames >= 8  # every step of an 8-step game (identical frames merge)
    assert sum(seconds) >= MIN_SECONDS + HOLD_SECONDS - 0.05
    assert seconds[-1] >= HOLD_SECONDS
    assert max(seconds[:-1]) <= 1.0  # slower, but still moving


def test_a_long_game_keeps_at_most_max_frames():
    frames, result = _record(helpers.make("CartPole-v1"), balance, seed=0, every=None, stride=1, max_steps=None,
                             width=None)
    assert result.steps == 500 and len(frames) <= MAX_FRAMES
    env = helpers.make("CartPole-v1")
    short, _ = _record(env, lambda state: 1, seed=0, every=None, stride=1, max_steps=None, width=None)
    assert len(short) == helpers.run_episode(env, lambda state: 1, seed=0).steps + 1


def test_the_lake_is_drawn_bigger_and_a_fall_stays_visible():
    env = helpers.make("FrozenLake-v1", is_slippery=False)
    into_hole = iter([1, 2])  # down, then right into the hole at square 5
    shown = show_episode(env, lambda state: next(into_hole), seed=0)
    assert "fell into a hole" in shown._repr_html_()
    image = Image.open(io.BytesIO(decode(shown._repr_html_())))
    assert image.size == (512, 512)  # 256 x 256 drawn twice as big
    image.seek(image.n_frames - 1)
    last = np.asarray(image.convert("RGB"))
    hole = last[128:256, 128:256]  # square 5: row 1, column 1, 128 pixels a side
    assert (np.abs(hole.astype(int) - [220, 30, 30]).sum(axis=2) < 30).mean() > 0.05, "no red square at the fall"
    gone = env.render()[64:128, 64:128]  # FrozenLake itself draws an empty hole there
    sprite_colours = {tuple(c) for c in hole.reshape(-1, 3)} - {tuple(c) for c in gone.reshape(-1, 3)}
    assert len(sprite_colours) > 2, "the fallen agent is not drawn in the hole"

    to_goal = iter([1, 1, 2, 1, 2, 2])
    assert "reached the goal" in show_episode(env, lambda state: next(to_goal), seed=0)._repr_html_()


def test_every_and_stride_thin_the_frames():
    env = helpers.make("CartPole-v1")
    full = record_episode(env, balance, seed=0, max_steps=40)
    thin = record_episode(env, balance, seed=0, max_steps=40, every=4, stride=3)
    assert len(full) == 41  # the reset frame and one per step
    assert len(thin) == 11
    assert full[0].shape == (400, 600, 3) and thin[0].shape == (134, 200, 3)
    np.testing.assert_array_equal(thin[1], full[4][::3, ::3])  # slicing keeps exact colours


def test_the_last_frame_is_always_kept():
    env = helpers.make("CartPole-v1")
    frames = record_episode(env, lambda s: 1, seed=0, every=3)
    steps = helpers.run_episode(env, lambda s: 1, seed=0).steps
    last = env.render()
    np.testing.assert_array_equal(frames[-1], last)
    assert len(frames) == steps // 3 + 1 + (steps % 3 != 0)


def test_gif_has_one_image_per_distinct_frame_and_loops():
    frames = [np.full((10, 12, 3), value, dtype=np.uint8) for value in (0, 120, 250)]
    image = Image.open(io.BytesIO(frames_to_gif(frames, fps=10)))
    assert image.n_frames == 3
    assert image.info["loop"] == 0
    assert image.info["duration"] == 100
    image.seek(2)
    assert image.convert("RGB").getpixel((0, 0)) == (250, 250, 250)
    held = Image.open(io.BytesIO(frames_to_gif(frames, fps=10, hold=2, scale=3)))
    assert durations(held) == [0.1, 0.1, 2.1] and held.size == (36, 30)


def test_gif_needs_frames():
    with pytest.raises(ValueError, match="no frames"):
        frames_to_gif([])


def test_recording_needs_rgb_array():
    with pytest.raises(ValueError, match='render_mode="rgb_array"'):
        record_episode(gym.make("CartPole-v1"), balance)
    with pytest.raises(ValueError, match="at least 1"):
        record_episode(helpers.make("CartPole-v1"), balance, every=0)


def test_works_for_toy_text_and_box2d_games():
    lake = show_episode(helpers.make("FrozenLake-v1", is_slippery=False), lambda s: 2, seed=0, width=None)
    assert Image.open(io.BytesIO(decode(lake._repr_html_()))).size == (256, 256)
    lander = record_episode(helpers.make("LunarLander-v3"), lambda s: 0, seed=0, max_steps=5)
    assert lander[0].shape == (400, 600, 3)


def test_display_is_html_with_caption():
    html = GifDisplay(b"GIF89a", caption="hello")._repr_html_()
    assert html.startswith("<figure><img") and "<figcaption>hello</figcaption>" in html


def test_an_unfinished_agent_gets_a_friendly_line_not_a_traceback(capsys):
    class Stub:
        def get_action(self, state):
            raise NotImplementedError()

    assert show_episode(helpers.make("CartPole-v1"), Stub()) is None
    assert "waiting for the exercise above" in capsys.readouterr().out


def test_mountain_car_caption_says_it_reached_the_flag():
    env = helpers.make("MountainCar-v0")
    swings = show_episode(env, lambda state: 2 if state[1] >= 0 else 0, seed=0, every=8, width=None, stride=4)
    assert "it reached the flag" in swings.caption
    stalls = show_episode(env, lambda state: 1, seed=0, every=8, width=None, stride=4)
    assert "time ran out" in stalls.caption


def test_a_graded_copy_plays_the_game_but_draws_no_gif(monkeypatch):
    from helpers.render import NO_ANIMATIONS_VARIABLE, GameSummary

    env = helpers.make("CartPole-v1")
    drawn = []
    monkeypatch.setattr(env, "render", lambda: drawn.append(1))
    monkeypatch.setenv(NO_ANIMATIONS_VARIABLE, "1")
    shown = show_episode(env, lambda state: int(state[2] > 0), seed=0)
    assert isinstance(shown, GameSummary) and not drawn
    played = helpers.run_episode(env, lambda state: int(state[2] > 0), seed=0)
    assert shown.caption == f"Score {played.total_reward:g} in {played.steps} steps (the game ended)."
    assert "not drawn when the notebook is graded" in shown._repr_html_()
    monkeypatch.setenv(NO_ANIMATIONS_VARIABLE, "0")
    monkeypatch.undo()
    assert isinstance(show_episode(env, lambda state: 0, seed=0), GifDisplay)


def test_each_game_is_drawn_at_about_the_gif_width():
    # Tic-tac-toe's pictures are 360 pixels wide: they were drawn twice as big (720 x 864 pixels, taller
    # than a laptop's screen) when every game narrower than 480 pixels was scaled up. Now the whole
    # scale closest to 480 is used: tic-tac-toe stays 360 wide (the size of the Board's picture), the
    # 256-pixel lake is still drawn at 512, and wider games are still shrunk to 480.
    from helpers.envs import perfect_policy

    def size(env, policy, **options):
        gif = show_episode(env, policy, **options).gif
        assert len(gif) < 1_000_000
        return Image.open(io.BytesIO(gif)).size

    assert size(helpers.make("TicTacToe-v0", first_player="opponent"), perfect_policy, seed=2) == (360, 432)
    assert size(helpers.make("TicTacToe-v0"), perfect_policy, seed=4) == (360, 432)
    assert size(helpers.make("FrozenLake-v1", is_slippery=False), lambda s: 2, seed=0) == (512, 512)
    assert size(helpers.make("CartPole-v1"), balance, seed=0, max_steps=20) == (480, 320)
