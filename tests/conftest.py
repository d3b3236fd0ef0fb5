"""Shared fixtures: the repository's lessons, a throwaway copy of the course, the nbgrader CLI.

A test that takes a ``lesson`` argument runs once for every lesson in ``solutions/``
(``solutions/<lesson>/<lesson>.ipynb``), whichever lessons exist today.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from nbgrader.coursedir import CourseDirectory

from nbmake_solutions import SolutionRun

REPO = Path(__file__).resolve().parent.parent
SOLUTIONS = REPO / "solutions"
TESTS = REPO / "tests"
# What nbgrader skips when it copies a lesson folder (.ipynb_checkpoints, __pycache__, ...).
IGNORED = tuple(CourseDirectory.class_traits()["ignore"].default())


def find_lessons():
    """Lesson folders that hold a notebook of the same name, sorted."""
    if not SOLUTIONS.is_dir():
        return []
    return sorted(d.name for d in SOLUTIONS.iterdir() if (d / f"{d.name}.ipynb").is_file())


# What makes a test take minutes besides the notebook and class runs marked slow in their files:
# Chromium (a fixture that starts it, or the test asks for it itself), the book's build, and the
# real nbgrader command.
SLOW_FIXTURES = {"browser", "lab", "site", "page", "server", "nbgrader"}


def is_slow(item) -> bool:
    code = getattr(getattr(item, "function", None), "__code__", None)
    return bool(SLOW_FIXTURES.intersection(getattr(item, "fixturenames", ()))) or (
        code is not None and "require_browser" in code.co_names)


def pytest_collection_modifyitems(config, items):
    """Marks the browser, book and nbgrader tests slow, so that `pytest -m "not slow"` is the quick
    tier, and gives nbmake's runs of solutions/ the course's checks of what they print."""
    for index, item in enumerate(items):
        if getattr(item, "nbmake", False) and SOLUTIONS in item.path.parents:
            items[index] = item = SolutionRun.from_parent(item.parent, filename=item.filename)
            item.add_marker(pytest.mark.slow)
        elif TESTS in item.path.parents:
            # Under `-n 2 --dist loadgroup` (the test command) one worker runs the solution notebooks
            # while the other runs all of tests/ in order, as without xdist: the time limits of the
            # nbgrader and browser tests were set for one test at a time.
            item.add_marker(pytest.mark.xdist_group("tests"))
        if is_slow(item):
            item.add_marker(pytest.mark.slow)


def pytest_generate_tests(metafunc):
    if "lesson" in metafunc.fixturenames:
        marks = metafunc.definition.iter_markers("parametrize")
        names = [m.args[0] if m.args else m.kwargs["argnames"] for m in marks]
        names = [n.replace(" ", "").split(",") if isinstance(n, str) else list(n) for n in names]
        if not any("lesson" in group for group in names):  # a test may choose its own lessons
            metafunc.parametrize("lesson", find_lessons())


@pytest.fixture(scope="session")
def all_lessons():
    """Every lesson in solutions/ (the ``lesson`` argument takes each in turn)."""
    return find_lessons()


@pytest.fixture(scope="session")
def copy_course():
    """``copy_course(dest)`` copies nbgrader_config.py and solutions/ into a new course folder."""

    def copy(dest):
        dest = Path(dest)
        dest.mkdir(parents=True, exist_ok=True)
        shutil.copy2(REPO / "nbgrader_config.py", dest / "nbgrader_config.py")
        shutil.copytree(SOLUTIONS, dest / "solutions", ignore=shutil.ignore_patterns(*IGNORED))
        return dest

    return copy


@pytest.fixture(scope="session")
def nbgrader(tmp_path_factory):
    """``nbgrader(course, "autograde", "03-cartpole-logic", ...)`` runs the real nbgrader CLI.

    It runs with the Python that runs the tests, from ``course`` (where nbgrader_config.py is),
    and ignores any personal Jupyter configuration. Returns the CompletedProcess; fails the
    test with nbgrader's log unless the exit code is ``expect_rc`` (``None`` accepts any).
    """
    env = dict(os.environ)
    # nbgrader starts `alembic` (next to the interpreter) to set up its gradebook.
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    env["JUPYTER_CONFIG_DIR"] = str(tmp_path_factory.mktemp("jupyter-config"))

    def run(course, *args, expect_rc=0, timeout=1800):
        proc = subprocess.run(
            [sys.executable, "-m", "nbgrader", *map(str, args)],
            cwd=course,
            env=env,
            capture_output=True,
            text=True,
            timeout=timeout,
        )
        if expect_rc is not None and proc.returncode != expect_rc:
            pytest.fail(
                f"`nbgrader {' '.join(map(str, args))}` exited with {proc.returncode}, "
                f"expected {expect_rc}:\n{proc.stdout[-4000:]}\n{proc.stderr[-8000:]}"
            )
        return proc

    return run
