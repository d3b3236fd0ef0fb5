"""Helpers for *Introduction to AI, taught through reinforcement learning*.

Every lesson starts with ``import helpers``. It keeps pygame quiet, registers the course's own
games (``TicTacToe-v0``) with Gymnasium, and gives the tools the lessons share:

>>> import helpers
>>> env = helpers.make("CartPole-v1")
>>> scores = helpers.evaluate(env, lambda state: 0, seeds=[1, 2])
>>> len(scores)
2
"""

from helpers.quiet import silence_pygame

silence_pygame()  # before anything can import pygame

from helpers.demos import needs
from helpers.episodes import EpisodeResult, Experience, evaluate, greedy, run_episode, train
from helpers.render import frames_to_gif, record_episode, show_episode
from helpers.wrappers import InvalidActionError, ValidateAction, make
from helpers.envs import register_envs
register_envs()  # TicTacToe-v0
from helpers import spaces  # noqa: F401 (so that `helpers.spaces` works after `import helpers`)

__all__ = [
    "EpisodeResult",
    "Experience",
    "InvalidActionError",
    "ValidateAction",
    "evaluate",
    "frames_to_gif",
    "greedy",
    "make",
    "needs",
    "record_episode",
    "run_episode",
    "show_episode",
    "train",
]
