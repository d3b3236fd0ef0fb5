"""Record a game as an animated GIF and show it inside the notebook.

The GIF is embedded in the cell's output (as a ``data:`` URL), so it survives saving the
notebook and shows on the course website. Any environment made with ``render_mode="rgb_array"``
works, with any agent or policy function.

:func:`show_episode` makes GIFs a class can follow: about 480 pixels wide, a short game slowed
down to last a few seconds, and the last picture held for a moment before the game starts again.

>>> import helpers
>>> env = helpers.make("CartPole-v1")
>>> frames = record_episode(env, lambda state: 0, seed=0, every=2, stride=4)
>>> frames[0].shape
(100, 150, 3)
>>> gif = frames_to_gif(frames, fps=15, hold=1.0)
>>> gif[:6]
b'GIF89a'
"""

from __future__ import annotations

import base64
import html
import io
import math
import os
from typing import Sequence

import numpy as np
from PIL import Image

from helpers.demos import not_done_message, stopped_message
from helpers.episodes import EpisodeResult, run_episode

GIF_WIDTH = 480  # pixels: big enough to see the pole's angle or the lake's holes from a desk
MAX_FRAMES = 300  # a longer game keeps one frame in 2 (then 4, ...), so its GIF stays small
MIN_SECONDS = 3.0  # a shorter game is slowed down to last this long (one frame a second at most)
HOLD_SECONDS = 1.5  # how long the last picture stays before the GIF starts again
# Set to "1" by the grader (c.GuardedExecute.draw_animations = False): a graded copy plays each
# demo game but does not draw it, which saves a class of 30 a minute or more of grading.
NO_ANIMATIONS_VARIABLE = "INTRO_AI_NO_ANIMATIONS"


def record_episode(
    env,
    agent,
    *,
    seed: int | None = None,
    every: int = 1,
    stride: int = 1,
    max_steps: int | None = None,
) -> list[np.ndarray]:
    """Play one game and return its frames as RGB arrays.

    Args:
        every: keep one frame in ``every`` (2 halves the GIF's size and length in frames).
        stride: keep one pixel in ``stride`` along each side (2 makes the picture a quarter of
            the size). Slicing keeps the game's exact colours, which keeps GIFs small.
    """
    frames, result = _record(env, agent, seed=seed, every=every, stride=stride, max_steps=max_steps)
    return frames


def _record(env, agent, *, seed, every, stride, max_steps, width=None) -> tuple[list[np.ndarray], EpisodeResult]:
    """Frames and result of one game. ``every=None`` keeps every frame of a short game and thins a
    long one to at most MAX_FRAMES; ``width`` shrinks wider frames to it (nearest pixel)."""
    if getattr(env, "render_mode", None) != "rgb_array":
        raise ValueError(
            f"This environment draws with render_mode={env.render_mode!r}. To record it, make it with "
            'render_mode="rgb_array", for example helpers.make("CartPole-v1").'
        )
    if (every is not None and every < 1) or stride < 1:
        raise ValueError(f"every and stride must be whole numbers of at least 1 (got every={every}, stride={stride}).")
    adaptive = every is None
    keep_every = 1 if adaptive else every
    frames: list[np.ndarray] = []
    count = 0

    def picture(e) -> np.ndarray:
        return _shrink(np.ascontiguousarray(e.render()[::stride, ::stride]), width)

    def grab(e) -> None:
        nonlocal count, keep_every
        if count % keep_every == 0:
            frames.append(picture(e))
            if adaptive and len(frames) > MAX_FRAMES:
                del frames[1::2]  # the frames left are those of one step in 2 * keep_every
                keep_every *= 2
        count += 1

    result = run_episode(env, agent, seed=seed, max_steps=max_steps, on_step=grab)
    if count > 1 and (count - 1) % keep_every != 0:  # always show how the game ended
        frames.append(picture(env))
    if frames:
        frames[-1] = _shrink(_show_fallen_agent(env, env.render())[::stride, ::stride], width)
    return frames, result


def _shrink(frame: np.ndarray, width: int | None) -> np.ndarray:
    if width is None or frame.shape[1] <= width:
        return frame
    height = max(1, round(frame.shape[0] * width / frame.shape[1]))
    # The nearest pixel, as stride does: the game's exact colours, which keeps GIFs small.
    return np.asarray(Image.fromarray(frame).resize((width, height), Image.Resampling.NEAREST))


def _fallen_square(env) -> tuple[int, int] | None:
    """(row, column) of the hole a grid-world agent fell into, or None (FrozenLake hides it there)."""
    game = getattr(env, "unwrapped", env)
    desc, square = getattr(game, "desc", None), getattr(game, "s", None)
    if desc is None or square is None or not hasattr(game, "ncol"):
        return None
    row, col = divmod(int(square), int(game.ncol))
    return (row, col) if desc[row][col] in (b"H", "H") else None


def _show_fallen_agent(env, frame: np.ndarray) -> np.ndarray:
    """Draw the agent, faded, in the hole it fell into, inside a red square, so the last picture
    shows where the game ended instead of an empty hole."""
    where = _fallen_square(env)
    cell = getattr(getattr(env, "unwrapped", env), "cell_size", None)
    if where is None or cell is None:
        return frame
    frame = frame.copy()
    (row, col), (cell_w, cell_h) = where, (int(cell[0]), int(cell[1]))
    top, left = row * cell_h, col * cell_w
    sprite = getattr(env.unwrapped, "agent_img", None)
    if sprite is not None:
        try:
            import pygame

            rgb = pygame.surfarray.array3d(sprite).transpose(1, 0, 2).astype(float)
            alpha = pygame.surfarray.array_alpha(sprite).T[..., None] / 255 * 0.6
            h, w = rgb.shape[:2]
            y, x = top + (cell_h - h) // 2, left + (cell_w - w) // 2
            if y >= 0 and x >= 0 and y + h <= frame.shape[0] and x + w <= frame.shape[1]:
                area = frame[y:y + h, x:x + w].astype(float)
                frame[y:y + h, x:x + w] = (area * (1 - alpha) + rgb * alpha).astype(np.uint8)
        except Exception:  # a game without pygame sprites still gets the red square
            pass
    edge = max(2, cell_w // 20)
    red = np.array([220, 30, 30], dtype=np.uint8)
    frame[top:top + edge, left:left + cell_w] = red
    frame[top + cell_h - edge:top + cell_h, left:left + cell_w] = red
    frame[top:top + cell_h, left:left + edge] = red
    frame[top:top + cell_h, left + cell_w - edge:left + cell_w] = red
    return frame


def frames_to_gif(frames: Sequence[np.ndarray], fps: float = 30, *, hold: float = 0.0, scale: int = 1) -> bytes:
    """Encode RGB frames as a looping animated GIF and return its bytes.

    Args:
        fps: frames per second.
        hold: extra seconds the last frame stays before the GIF starts again.
        scale: draw every pixel as ``scale`` x ``scale`` pixels (small pixel-art games).
    """
    if len(frames) == 0:
        raise ValueError("There are no frames to make a GIF from.")
    if scale < 1 or fps <= 0 or hold < 0:
        raise ValueError(f"scale must be at least 1, fps above 0 and hold at least 0 (got {scale}, {fps}, {hold}).")
    images = [Image.fromarray(np.asarray(f, dtype=np.uint8)) for f in frames]
    # One palette shared by every frame is much faster than one per frame, and games use few
    # colours. It is built from frames spread over the whole game, so colours that appear late
    # (a flame, a new mark on the board) are in it too.
    picks = np.linspace(0, len(frames) - 1, num=min(len(frames), 16)).astype(int)
    sample = np.concatenate([np.asarray(frames[i], dtype=np.uint8)[::2, ::2] for i in picks], axis=0)
    palette = Image.fromarray(sample).quantize(colors=255, method=Image.Quantize.MEDIANCUT)
    paletted = [im.quantize(palette=palette, dither=Image.Dither.NONE) for im in images]
    if scale > 1:
        paletted = [im.resize((im.width * scale, im.height * scale), Image.Resampling.NEAREST) for im in paletted]
    step = max(20, int(round(1000 / fps)))  # browsers play frames shorter than 20 ms slowly
    durations = [step] * len(paletted)
    durations[-1] += int(round(hold * 1000))
    buffer = io.BytesIO()
    paletted[0].save(
        buffer,
        format="GIF",
        save_all=True,
        append_images=paletted[1:],
        duration=durations if len(durations) > 1 else durations[0],
        loop=0,
        optimize=False,
    )
    return buffer.getvalue()


class GifDisplay:
    """An animated GIF that Jupyter shows inline (and that the course website shows too)."""

    def __init__(self, gif: bytes, caption: str | None = None):
        self.gif = gif
        self.caption = caption

    def _repr_html_(self) -> str:
        data = base64.b64encode(self.gif).decode("ascii")
        img = f'<img src="data:image/gif;base64,{data}" alt="{self.caption or "an episode"}"/>'
        if self.caption:
            return f"<figure>{img}<figcaption>{self.caption}</figcaption></figure>"
        return img


def show_episode(
    env,
    agent,
    *,
    seed: int | None = 0,
    every: int | None = None,
    stride: int = 1,
    width: int | None = GIF_WIDTH,
    fps: float | None = None,
    max_steps: int | None = None,
    caption: bool = True,
):
    """Play one game, then show it as an animated GIF in the notebook.

    Returns the GIF display object, which Jupyter shows when it is the last line of a cell.
    The caption says how the game went (score, steps, how it ended). If the agent is still an
    unfinished exercise, it says so and returns None instead of showing a traceback.

    Args:
        every: keep one frame in ``every``. By default every frame of a short game, and one in
            2, 4, ... of a long one, so the GIF has at most 300 frames (a 500-step game: 251).
        width: the GIF's width in pixels, about: bigger games are shrunk to it, small ones drawn
            2, 3, ... times as big when that brings them closer to it (a game 360 pixels wide,
            like tic-tac-toe, stays 360; a 256-pixel lake is drawn at 512). None keeps the
            game's own size.
        fps: frames per second. By default the game's own speed, but a short game is slowed down
            to last at least 3 seconds; the last frame is then held for 1.5 seconds.
    """
    try:
        if os.environ.get(NO_ANIMATIONS_VARIABLE) == "1":
            result = run_episode(env, agent, seed=seed, max_steps=max_steps)
            return GameSummary(f"Score {_score(result.total_reward)} in {result.steps} steps ({_ending(env, result)}).")
        frames, result = _record(env, agent, seed=seed, every=every, stride=stride, max_steps=max_steps,
                                 width=width)
    except NotImplementedError:  # the student's agent is still a stub
        print(not_done_message())
        return None
    except Exception as error:  # the student's agent raised, or chose an action the game refuses
        message = stopped_message(error)
        if message is None:
            raise
        print(message)
        return None
    if fps is None:
        kept = 1 if len(frames) < 2 else max(1, round(result.steps / (len(frames) - 1)))
        fps = (env.metadata.get("render_fps") or 30) / kept
        fps = min(fps, max(len(frames) / MIN_SECONDS, 1.0))  # slow a short game down
    scale = _scale(frames[0].shape[1], width)
    text = None
    if caption:
        text = f"Score {_score(result.total_reward)} in {result.steps} steps ({_ending(env, result)})."
    return GifDisplay(frames_to_gif(frames, fps=fps, hold=HOLD_SECONDS, scale=scale), caption=text)


def _score(score: float) -> str:
    """A game's score as a caption shows it: 500, -200, 297.8 (not 297.842).

    >>> _score(500.0), _score(-200), _score(297.842)
    ('500', '-200', '297.8')
    """
    return f"{score:g}" if float(score).is_integer() else f"{score:.1f}"


def _scale(frame_width: int, width: int | None) -> int:
    """How many times as big to draw a game ``frame_width`` pixels wide: the whole number closest to ``width``.

    >>> _scale(256, 480), _scale(360, 480), _scale(100, 480), _scale(600, 480)
    (2, 1, 5, 1)
    """
    if width is None:
        return 1
    return max(1, math.floor(width / frame_width + 0.5))


class GameSummary:
    """How a game went, shown instead of its GIF in a graded copy (the teacher's grader draws no GIFs)."""

    NOTE = "The animation is not drawn when the notebook is graded: run this cell in JupyterLab to watch it."

    def __init__(self, caption: str):
        self.caption = caption
        self.gif = b""

    def __repr__(self) -> str:
        return f"{self.caption}\n{self.NOTE}"

    def _repr_html_(self) -> str:
        return f"<p>{html.escape(self.caption)}<br/><em>{html.escape(self.NOTE)}</em></p>"


def _ending(env, result: EpisodeResult) -> str:
    if result.terminated:
        game = getattr(env, "unwrapped", env)
        if _fallen_square(env) is not None:
            return "it fell into a hole"
        if getattr(game, "desc", None) is not None and result.total_reward > 0:
            return "it reached the goal"
        if getattr(game, "goal_position", None) is not None:  # Mountain Car ends only at the flag
            return "it reached the flag"
        return "the game ended"
    return "time ran out" if result.truncated else "stopped"
