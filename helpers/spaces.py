"""Plain-English descriptions of action spaces, and a check that an action fits one.

Students' agents return actions; when one does not fit, the message must say what the agent
returned and what the game accepts, in words a beginner understands.

>>> from gymnasium.spaces import Discrete
>>> print(action_problem([1, 0], Discrete(2), names={0: "push left", 1: "push right"}))
your agent returned [1, 0] (a list), but this game wants one whole number: 0 (push left) or 1 (push right).
>>> action_problem(1, Discrete(2)) is None
True

Checking every step of a game this way costs about as much as the step itself, so
:func:`plain_fit` makes a quick test for the actions that plainly fit (a whole number in range,
an array of the right shape, type and bounds); anything else goes to :func:`action_problem`.

>>> fits = plain_fit(Discrete(2))
>>> fits(1), fits(2), fits(True)
(True, False, False)
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
from gymnasium import spaces

# What each action means in the games the course uses, so messages can say it in words.
ACTION_NAMES = {
    "CartPole": {0: "push left", 1: "push right"},
    "MountainCar": {0: "accelerate left", 1: "don't accelerate", 2: "accelerate right"},
    "FrozenLake": {0: "left", 1: "down", 2: "right", 3: "up"},
    "LunarLander": {0: "do nothing", 1: "fire left engine", 2: "fire main engine", 3: "fire right engine"},
}


def action_names_for(env_id: str | None) -> dict[int, str]:
    """The names of a game's actions, looked up by the start of its id (``"CartPole-v1"``)."""
    if env_id:
        for prefix, names in ACTION_NAMES.items():
            if env_id.startswith(prefix) and "Continuous" not in env_id:
                return names
    return {}


def _kind(value) -> str:
    if isinstance(value, bool) or isinstance(value, np.bool_):
        return "True/False"
    if isinstance(value, (list, tuple)):
        return "a list" if isinstance(value, list) else "a tuple"
    if isinstance(value, np.ndarray):
        return f"a numpy array of shape {value.shape}"
    if isinstance(value, (int, np.integer)):
        return "a whole number"
    if isinstance(value, (float, np.floating)):
        return "a decimal number"
    if value is None:
        return "nothing: did get_action forget to `return` its action?"
    return f"a {type(value).__name__}"


def _show(value) -> str:
    if isinstance(value, np.ndarray):
        return np.array2string(value, separator=", ")
    return repr(value)


def describe_discrete(space: spaces.Discrete, names: dict[int, str] | None = None) -> str:
    """Say in words which whole numbers a Discrete space accepts."""
    low, n = int(space.start), int(space.n)
    values = range(low, low + n)
    if names and n <= 6:
        parts = [f"{v} ({names[v]})" if v in names else str(v) for v in values]
        listed = ", ".join(parts[:-1]) + " or " + parts[-1] if n > 1 else parts[0]
        return f"one whole number: {listed}"
    return f"one whole number from {low} to {low + n - 1}"


def describe_box(space: spaces.Box) -> str:
    """Say in words what a Box space accepts: how many numbers, and between which bounds."""
    if len(space.shape) != 1:
        return f"a numpy array of shape {space.shape}"
    count, low, high = space.shape[0], space.low, space.high
    if count and np.all(low == low[0]) and np.all(high == high[0]):  # the same bounds for every number
        bounds = f"between {float(low[0])!r} and {float(high[0])!r}"
    else:
        bounds = f"between {_show(low)} and {_show(high)}"
    numbers = "1 decimal number" if count == 1 else f"{count} decimal number(s)"
    return f"a list of {numbers} {bounds}"


# Every numpy whole-number type (int8 ... uint64 and the C aliases); np.bool_ is not one of them.
_NUMPY_INTS = frozenset(np.dtype(code).type for code in np.typecodes["AllInteger"])
_FLOATS = frozenset(np.dtype(code) for code in ("float16", "float32", "float64"))
_FEW = 8  # a Box action this small is checked value by value


def plain_fit(space: spaces.Space) -> Callable[[Any], bool]:
    """A quick test of ``action`` for ``space``: true only when :func:`action_problem` would find
    nothing wrong. False means "not plainly fine": ask :func:`action_problem` what is wrong.

    The bounds are read once, so make a new test if the space changes.
    """
    if isinstance(space, spaces.Discrete):
        low = int(space.start)
        high = low + int(space.n)
        ints = _NUMPY_INTS | {int}  # exact types: bool is a subclass of int but not an action

        def fits_discrete(action) -> bool:
            return type(action) in ints and low <= action < high

        return fits_discrete
    if isinstance(space, spaces.Box):
        box_low, box_high, shape, dtype = space.low, space.high, space.shape, space.dtype
        if space.low.size <= _FEW and space.dtype.kind == "f":
            # A game's push or thrust is 1 to 4 numbers: comparing Python floats is several times
            # faster than numpy's calls on an array that small. Any float dtype fits the bounds
            # exactly as the space's does, since the bounds are numbers of its dtype; an infinite
            # bound stops at its dtype's largest number (a bigger float64 would become infinity).
            top = float(np.finfo(space.dtype).max)
            bounds = [(max(low, -top), min(high, top))
                      for low, high in zip(space.low.ravel().tolist(), space.high.ravel().tolist())]
            flat = len(shape) == 1

            def fits_few(action) -> bool:
                if type(action) is not np.ndarray or action.shape != shape or action.dtype not in _FLOATS:
                    return False
                for value, (low, high) in zip(action.tolist() if flat else action.ravel().tolist(), bounds):
                    if not low <= value <= high or value - value != 0:  # NaN fails; inf - inf is NaN
                        return False
                return True

            return fits_few

        def fits_box(action) -> bool:
            # NaN fails every comparison, and isfinite stops infinity where a bound is infinite.
            return (type(action) is np.ndarray and action.dtype == dtype and action.shape == shape
                    and bool(np.isfinite(action).all()) and bool((action >= box_low).all())
                    and bool((action <= box_high).all()))

        return fits_box
    return lambda action: False


def action_problem(action, space: spaces.Space, names: dict[int, str] | None = None) -> str | None:
    """Return what is wrong with ``action`` for ``space``, or None when it fits."""
    shown = f"your agent returned {_show(action)} ({_kind(action)})"
    if isinstance(space, spaces.Discrete):
        wanted = describe_discrete(space, names)
        is_int = isinstance(action, (int, np.integer)) and not isinstance(action, (bool, np.bool_))
        if isinstance(action, np.ndarray) and action.shape == () and np.issubdtype(action.dtype, np.integer):
            is_int, action = True, int(action)
        if not is_int:
            return f"{shown}, but this game wants {wanted}."
        low = int(space.start)
        if not low <= int(action) < low + int(space.n):  # not np.int64(action): a huge int overflows
            return f"{shown}, which is out of range: this game wants {wanted}."
        return None
    if isinstance(space, spaces.Box):
        wanted = describe_box(space)
        try:
            with np.errstate(all="ignore"):  # a number too big for the game's dtype: said below, not warned
                array = np.asarray(action, dtype=space.dtype)
        except (TypeError, ValueError):
            return f"{shown}, but this game wants {wanted}."
        if array.shape != space.shape:
            number = (isinstance(action, (int, float, np.number, np.ndarray))
                      and not isinstance(action, (bool, np.bool_)))
            if number and array.shape == () and space.shape == (1,) and np.isfinite(array):
                # a bare number where a list of one is wanted
                return (f"{shown}, but this game wants {wanted}: put the number in a list, "
                        f"like [{round(float(array), 2)!r}].")
            return f"{shown}, but this game wants {wanted}."
        if not np.all(np.isfinite(array)):
            return f"{shown}, which contains nan or infinity: this game wants {wanted}."
        if not space.contains(array):
            return f"{shown}, which is out of range: this game wants {wanted}."
        return None
    if not space.contains(action):
        return f"{shown}, which this game does not accept (its actions are {space})."
    return None
