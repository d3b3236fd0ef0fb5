"""Wrappers the course adds on top of Gymnasium's own.

:class:`ValidateAction` turns an invalid action into a message a beginner can act on, instead of
a traceback from deep inside numpy or Box2D. :func:`make` builds a course environment: drawn as
images (``rgb_array``) and with actions checked.
"""

from __future__ import annotations

import gymnasium as gym

from helpers.spaces import action_names_for, action_problem, plain_fit


class InvalidActionError(ValueError):
    """An agent chose an action the game does not accept."""


class ValidateAction(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Check every action before the game sees it, and explain the problem in plain words.

    Example:
        >>> import gymnasium as gym
        >>> env = ValidateAction(gym.make("CartPole-v1"))
        >>> _ = env.reset(seed=0)
        >>> env.step(2)  # doctest: +NORMALIZE_WHITESPACE
        Traceback (most recent call last):
        ...
        helpers.wrappers.InvalidActionError: CartPole-v1: your agent returned 2 (a whole number), which is out
        of range: this game wants one whole number: 0 (push left) or 1 (push right).
    """

    def __init__(self, env: gym.Env, action_names: dict[int, str] | None = None):
        # recorded in the env's spec, so that gym.make(env.spec) makes the same game
        gym.utils.RecordConstructorArgs.__init__(self, action_names=action_names)
        gym.Wrapper.__init__(self, env)
        spec = env.spec
        self._env_id = spec.id if spec is not None else type(env.unwrapped).__name__
        self._names = action_names if action_names is not None else action_names_for(self._env_id)
        self.action_space = env.action_space

    @property
    def action_space(self) -> gym.Space:
        """The actions this wrapper lets through; setting it changes what is checked."""
        return self._checked_space

    @action_space.setter
    def action_space(self, space: gym.Space) -> None:
        self._checked_space = space
        # a quick test for plainly valid actions: the full explanation costs about as much as a step
        self._fits = plain_fit(space)

    def step(self, action):
        if not self._fits(action):
            problem = action_problem(action, self._checked_space, self._names)
            if problem is not None:
                raise InvalidActionError(f"{self._env_id}: {problem}")
        return self.env.step(action)


def make(env_id: str, **kwargs) -> gym.Env:
    """Make a Gymnasium environment the way every lesson uses it.

    It renders to images (so :func:`helpers.render.show_episode` can draw it) and checks each
    action with :class:`ValidateAction`. Extra keyword arguments go to :func:`gymnasium.make`.

    >>> env = make("CartPole-v1")
    >>> env.render_mode
    'rgb_array'
    """
    kwargs.setdefault("render_mode", "rgb_array")
    return ValidateAction(gym.make(env_id, **kwargs))
