"""Checks for lesson 0: is everything installed, can games be drawn, and the warm-up exercise.

:func:`check_installation` prints a table of what is installed next to what the course was
tested with, and fails only when something is missing or too old to work:

>>> rows = installation_report(installed={"Python": "3.11.7", "gymnasium": "1.4.0", "numpy": "2.4.6",
...                                       "matplotlib": "3.11.2", "ipywidgets": None})
>>> [row.status for row in rows]
['ok', 'ok', 'ok', 'ok', 'missing']

:func:`check_average_score` grades the warm-up function on lists of scores of your choosing, and
names the mistake when an answer is wrong (here, a function that is not an average at all):

>>> check_average_score(max, [[10, 20]])  # doctest: +NORMALIZE_WHITESPACE
Traceback (most recent call last):
...
helpers.checks.CheckFailed: average_score([10, 20]) returned 20, which is just one of the scores. The average
uses all of them: add them all up (30), then divide by 2.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from importlib import metadata

import numpy as np

import helpers
from helpers.checks import CheckFailed, check, checker, passed
from helpers.checks.client import judged, run_check

# What the course was tested with (requirements.txt pins the same versions; a test keeps them in step).
TESTED_VERSIONS = {
    "Python": "3.11",
    "gymnasium": "1.4.0",
    "numpy": "2.4.6",
    "matplotlib": "3.11.2",
    "ipywidgets": "8.1.9",
}

# The oldest versions the lessons work with: Gymnasium 1.0 brought today's reset/step API,
# ipywidgets 8 the sliders' look, Python 3.11 what pyproject.toml requires.
MINIMUM_VERSIONS = {
    "Python": "3.11",
    "gymnasium": "1.0",
    "numpy": "1.26",
    "matplotlib": "3.8",
    "ipywidgets": "8.0",
}

FIX_COMMAND = "pip install -r requirements.txt"

_SYMBOL = {"ok": "✅", "different": "⚠️", "too old": "❌", "missing": "❌"}


@dataclass
class PackageStatus:
    """One row of the installation table."""

    name: str
    installed: str | None  # None: not installed
    tested: str
    status: str  # "ok", "different", "too old" or "missing"
    advice: str


def version_tuple(version: str) -> tuple[int, ...]:
    """The numbers at the start of each part of a version: ``"1.26.0rc1"`` -> ``(1, 26, 0)``.

    >>> version_tuple("2.4.6"), version_tuple("1.0.0rc1"), version_tuple("3.11")
    ((2, 4, 6), (1, 0, 0), (3, 11))
    """
    numbers = []
    for part in version.split("."):
        digits = ""
        for ch in part:
            if not ch.isdigit():
                break
            digits += ch
        if not digits:
            break
        numbers.append(int(digits))
        if len(digits) < len(part):  # "0rc1": what follows is a pre-release tag, not a number
            break
    return tuple(numbers)


def installed_versions() -> dict[str, str | None]:
    """The installed version of Python and of each package the course checks (None if missing)."""
    found: dict[str, str | None] = {"Python": ".".join(str(n) for n in sys.version_info[:3])}
    for name in TESTED_VERSIONS:
        if name == "Python":
            continue
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = None
    return found


def _status(name: str, installed: str | None) -> PackageStatus:
    tested, minimum = TESTED_VERSIONS[name], MINIMUM_VERSIONS[name]
    if installed is None:
        return PackageStatus(name, None, tested, "missing", f"not installed: run  {FIX_COMMAND}")
    have = version_tuple(installed)
    if have < version_tuple(minimum):
        if name == "Python":
            advice = f"too old: the course needs Python {minimum} or newer (ask your teacher)"
        else:
            advice = f"too old: the course needs {minimum} or newer, run  {FIX_COMMAND}"
        return PackageStatus(name, installed, tested, "too old", advice)
    if have[:2] == version_tuple(tested)[:2]:
        return PackageStatus(name, installed, tested, "ok", "ok")
    newer = have > version_tuple(tested)
    advice = ("newer than the course was tested with: it should work" if newer
              else "older than the course was tested with: it should work")
    return PackageStatus(name, installed, tested, "different", advice)


def installation_report(installed: dict[str, str | None] | None = None) -> list[PackageStatus]:
    """Compare installed versions with the course's; ``installed`` defaults to this computer's."""
    if installed is None:
        installed = installed_versions()
    return [_status(name, installed.get(name)) for name in TESTED_VERSIONS]


def format_table(rows: list[PackageStatus]) -> str:
    """The report as a plain-text table (the status comes last, so emoji widths can't shift columns)."""
    lines = [f"{'Package':<12}{'You have':<12}{'Course uses':<13}Status"]
    for row in rows:
        have = row.installed if row.installed is not None else "-"
        lines.append(f"{row.name:<12}{have:<12}{row.tested:<13}{_SYMBOL[row.status]} {row.advice}")
    return "\n".join(lines)


@checker
def check_installation(installed: dict[str, str | None] | None = None) -> None:
    """Print the installation table; fail if anything is missing or too old."""
    __tracebackhide__ = True
    rows = installation_report(installed)
    print(format_table(rows))
    if installed is None:
        print(f"\nThis notebook runs on the Python at {sys.executable}")
    broken = [row for row in rows if row.status in ("missing", "too old")]
    if broken:
        names = ", ".join(row.name for row in broken)
        raise CheckFailed(
            f"Some things the course needs are missing or too old: {names}. "
            f"Open a terminal in the course folder, run  {FIX_COMMAND}  , then restart the kernel "
            "(Kernel menu > Restart Kernel) and run this cell again. Stuck? Show this table to your teacher."
        )
    passed("Everything the course needs is installed.")


@checker
def check_render(env_id: str = "CartPole-v1") -> None:
    """Make a game, draw its first picture, and check the picture is a real image."""
    __tracebackhide__ = True
    try:
        env = helpers.make(env_id)
        env.reset(seed=0)
        frame = env.render()
        env.close()
    except Exception as error:  # pygame missing, no display driver, ...: all fixed the same way
        raise CheckFailed(
            f"{env_id} could not be drawn ({type(error).__name__}: {error}). "
            f"Run  {FIX_COMMAND}  in a terminal, restart the kernel and try again."
        ) from error
    check(
        isinstance(frame, np.ndarray) and frame.ndim == 3 and frame.shape[2] == 3 and frame.size > 0,
        f"{env_id} drew something that is not a colour picture ({type(frame).__name__}). "
        "Tell your teacher: the game's drawing code is not working.",
    )
    height, width = frame.shape[:2]
    passed(f"{env_id} can be drawn: its first picture is {width} × {height} pixels.")


# ---------------------------------------------------------------------------------------------
# Exercise 1: average_score(scores), judged apart from the student's code (helpers.checks.client)


@judged
def check_average_score(average_score, cases) -> None:
    """Check ``average_score(scores)`` on each list in ``cases`` and name the first mistake found."""
    __tracebackhide__ = True
    check(callable(average_score),
          f"average_score should be a function (made with def), but it is {type(average_score).__name__}.")
    run_check("setup.AverageScore", {"cases": [list(case) for case in cases]}, {"average_score": average_score},
              "Exercise 1")
