"""The two install sets: requirements.txt (students and teachers) and requirements-dev.txt (authors, CI).

Students install only what the lessons and grading use; the tests, the website and the browser
driver come with requirements-dev.txt. constraints.txt pins every package either set pulls in,
and every pin must install on any Python 3.11 (Debian 12, for one, has 3.11.2).
The packages a set pulls in are read from the metadata of the packages installed here.
"""

from __future__ import annotations

import re
from importlib import metadata
from pathlib import Path

import pytest
from packaging.markers import default_environment
from packaging.requirements import Requirement
from packaging.specifiers import SpecifierSet

REPO = Path(__file__).resolve().parent.parent
STUDENT = REPO / "requirements.txt"
DEV = REPO / "requirements-dev.txt"
CONSTRAINTS = REPO / "constraints.txt"
OLDEST_PYTHON = "3.11.0"  # any Python 3.11: Debian 12 has 3.11.2
INSTALLERS = {"pip", "setuptools", "wheel"}  # come with every venv; pip freeze leaves them out

# What only authors and CI need: a student's install must not pull any of these in.
AUTHOR_ONLY = re.compile(r"^(pytest.*|nbmake|jupyter-book|sphinx.*|myst-.*|pydata-sphinx-theme|playwright|pyee)$")


def normalize(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def requirement_lines(path: Path) -> list[str]:
    """The requirement lines of a requirements file, with -r files read in; -c, -e and local folders left out."""
    lines = []
    for raw in path.read_text().splitlines():
        line = raw.split(" #")[0].strip()
        if not line or line.startswith(("#", "-c ", "-e ", "./")):
            continue
        if line.startswith("-r "):
            lines += requirement_lines(path.parent / line[3:].strip())
            continue
        lines.append(line)
    return lines


def requirements(path: Path) -> list[Requirement]:
    return [Requirement(line) for line in requirement_lines(path)]


def pins() -> dict[str, str]:
    found = {}
    for line in requirement_lines(CONSTRAINTS):
        requirement = Requirement(line)
        (spec,) = requirement.specifier
        assert spec.operator == "==", f"constraints.txt: {line!r} should pin one version with =="
        found[normalize(requirement.name)] = spec.version
    return found


def pulled_in(roots: list[Requirement]) -> set[str]:
    """Every distribution the requirements pull in, by the installed packages' metadata."""
    done: set[tuple[str, frozenset[str]]] = set()
    todo = list(roots)
    while todo:
        requirement = todo.pop()
        key = (normalize(requirement.name), frozenset(requirement.extras))
        if key in done:
            continue
        done.add(key)
        environments = [{**default_environment(), "extra": extra} for extra in requirement.extras or {""}]
        for text in metadata.distribution(key[0]).requires or []:
            child = Requirement(text)
            if child.marker is None or any(child.marker.evaluate(env) for env in environments):
                todo.append(child)
    return {name for name, _ in done}


def test_student_set_is_what_lessons_and_grading_use():
    names = {normalize(r.name) for r in requirements(STUDENT)}
    assert {"gymnasium", "numpy", "matplotlib", "jupyterlab", "ipykernel", "ipywidgets", "nbgrader"} <= names
    assert not {n for n in names if AUTHOR_ONLY.match(n)}, "requirements.txt lists a package only authors need"
    assert "-e ." in STUDENT.read_text().splitlines(), "requirements.txt should install the course package (-e .)"


def test_dev_set_adds_tests_site_and_browser_to_the_student_set():
    student = {normalize(r.name) for r in requirements(STUDENT)}
    dev = {normalize(r.name) for r in requirements(DEV)}
    assert student < dev
    tools = {"pytest", "pytest-xdist", "pytest-timeout", "nbmake", "jupyter-book", "sphinx", "playwright"}
    assert tools <= dev - student


@pytest.mark.parametrize("path", [STUDENT, DEV], ids=lambda p: p.name)
def test_every_listed_package_is_pinned_in_constraints_txt(path):
    pinned = pins()
    assert "-c constraints.txt" in path.read_text().splitlines()
    for requirement in requirements(path):
        name = normalize(requirement.name)
        assert name in pinned, f"{path.name} lists {requirement.name}, which constraints.txt does not pin"
        assert requirement.specifier.contains(pinned[name]), (
            f"{path.name} asks for {requirement}, constraints.txt pins {name}=={pinned[name]}"
        )


@pytest.mark.parametrize("path", [STUDENT, DEV], ids=lambda p: p.name)
def test_everything_a_set_pulls_in_is_pinned(path):
    missing = pulled_in(requirements(path)) - set(pins()) - INSTALLERS
    assert not missing, f"constraints.txt does not pin what {path.name} pulls in: {sorted(missing)}"


def test_student_install_pulls_in_no_test_site_or_browser_package():
    author_only = sorted(n for n in pulled_in(requirements(STUDENT)) if AUTHOR_ONLY.match(n))
    assert not author_only, f"requirements.txt pulls in packages only authors need: {author_only}"


def test_every_pin_installs_on_the_oldest_python_3_11():
    pinned = pins()
    too_new = []
    for dist in metadata.distributions():
        name = normalize(dist.metadata["Name"])
        requires_python = dist.metadata.get("Requires-Python")
        if pinned.get(name) == dist.version and requires_python:
            if not SpecifierSet(requires_python).contains(OLDEST_PYTHON):
                too_new.append(f"{name}=={dist.version} (Python {requires_python})")
    assert not too_new, f"these pins do not install on Python {OLDEST_PYTHON}: {too_new}"
