"""The README as a signpost and the guides as pages of the book: links, shared commands and facts.

The README links to the guides in jupyter_book/ and holds the commands they share (the set-up and
the test command), which the pages include between markers; CI runs the README's test command.
These tests read the files only; the site itself is built by tests/test_site.py.
"""

from __future__ import annotations

import importlib
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"
BOOK = REPO / "jupyter_book"
INCLUDE = re.compile(r"```\{include\} (\S+)\n((?:[ \t]*:\S+: .*\n)*)[ \t]*```")


def book_includes() -> list[tuple[str, str, dict]]:
    """(page, included file, options) for every {include} directive of the book's pages."""
    found = []
    for page in sorted(BOOK.glob("*.md")):
        for match in INCLUDE.finditer(page.read_text(encoding="utf-8")):
            options = dict(re.findall(r":(\S+): \"?(.*?)\"?\n", match.group(2)))
            found.append((page.name, match.group(1), options))
    return found


def toc_files() -> set[str]:
    def walk(entries):
        for entry in entries or []:
            if "file" in entry:
                yield entry["file"]
            yield from walk(entry.get("chapters"))
            yield from walk(entry.get("sections"))

    toc = yaml.safe_load((BOOK / "_toc.yml").read_text())
    return {toc["root"], *(f for part in toc.get("parts", []) for f in walk(part.get("chapters")))}


def test_the_readme_is_a_signpost():
    assert README.stat().st_size < 12_000, f"README.md is {README.stat().st_size} bytes: move details to the guides"


def test_every_page_the_readme_links_to_exists_and_builds_into_the_site():
    links = re.findall(r"\]\((?!https?:|#)([^)#\s]+)", README.read_text(encoding="utf-8"))
    assert links, "the README links to no guide"
    pages = toc_files()
    for link in links:
        assert (REPO / link).is_file(), f"the README links to {link}, which does not exist"
        path = Path(link)
        if path.parts[0] == "jupyter_book":
            assert path.with_suffix("").relative_to("jupyter_book").as_posix() in pages, f"{link} is not in _toc.yml"
    assert {"jupyter_book/teacher-guide.md", "jupyter_book/term-without-jupyterhub.md",
            "jupyter_book/authors-guide.md", "benchmarks/README.md"} <= set(links)


@pytest.mark.parametrize("page, source, options", book_includes(), ids=lambda v: v if isinstance(v, str) else "")
def test_what_a_page_includes_from_the_readme_is_between_its_markers(page, source, options):
    assert (BOOK / source).resolve() == README, f"{page} includes {source}: only the README's commands are shared"
    text = README.read_text(encoding="utf-8")
    start, end = options["start-after"], options["end-before"]
    assert text.count(start) == 1 and text.count(end) == 1, f"{page}: the README needs {start} and {end} once each"
    assert text.index(start) < text.index(end)


def test_the_test_command_has_one_home_that_ci_and_the_authors_guide_read():
    lines = README.read_text(encoding="utf-8").splitlines()
    at = lines.index("<!-- test-command -->")
    fence, command, closing, end = lines[at + 1:at + 5]
    assert (fence, closing, end) == ("```bash", "```", "<!-- test-command-end -->")
    assert "python -m pytest" in command
    ci = (REPO / ".ci" / "run").read_text()
    assert "awk '/<!-- test-command -->/{getline; getline; print; exit}' README.md" in ci
    assert ("authors-guide.md", "../README.md",
            {"start-after": "<!-- test-command -->", "end-before": "<!-- test-command-end -->"}) in book_includes()


def _docs() -> str:
    return "\n".join(p.read_text(encoding="utf-8") for p in [README, *sorted(BOOK.glob("*.md"))])


def _config_values() -> dict[str, str]:
    config = (REPO / "nbgrader_config.py").read_text()
    return {f"{cls}.{name}": value for cls, name, value in
            re.findall(r"^c\.(\w+)\.(\w+) = (\S+)", config, re.M)}


def _guarded_execute():
    """The GuardedExecute class nbgrader_config.py uses, from wherever it imports it."""
    config = (REPO / "nbgrader_config.py").read_text()
    found = (re.search(r"^from (\S+) import .*\bGuardedExecute\b", config, re.M)
             or re.search(r"[\"']([\w.]+)\.GuardedExecute[\"']", config))
    assert found, "nbgrader_config.py names no GuardedExecute"
    module = found.group(1)
    sys.path.insert(0, str(REPO))
    try:
        return importlib.import_module(module).GuardedExecute
    finally:
        sys.path.remove(str(REPO))


def test_every_grading_setting_the_guides_name_exists_with_the_default_they_give():
    traits = _guarded_execute().class_traits(config=True)
    set_here = _config_values()
    named = set(re.findall(r"c\.GuardedExecute\.(\w+)", _docs()))
    assert named, "the guides name no grading setting"
    assert named <= set(traits), f"the guides name settings GuardedExecute does not have: {named - set(traits)}"
    rows = re.findall(r"^\| `c\.(\w+)\.(\w+)` \| ([^|]+) \|", _docs(), re.M)
    assert rows, "the guides have no table of grading settings"
    for cls, name, shown in rows:
        actual = set_here.get(f"{cls}.{name}")
        if actual is None:
            actual = repr(_guarded_execute().class_traits()[name].default())
        shown_value = re.match(r"`?([\w.]+)", shown.strip()).group(1)
        assert float(shown_value) == float(actual) if shown_value[0].isdigit() else shown_value == actual, (
            f"the guides give c.{cls}.{name} the default {shown.strip()!r}; the course uses {actual}")


def test_the_guides_say_the_grader_forgives_a_warning():
    docs = _docs()
    assert "a warning the student's code prints (to stderr" in docs and "costs nothing" in docs
    assert not re.search(r"passes without writing anything to stderr", docs)


def test_the_number_of_tests_the_docs_give_is_about_right():
    said = {int(n.replace(",", "")) for n in re.findall(r"about ([\d,]+) tests", _docs())}
    assert said, "the docs give no number of tests"
    run = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:cacheprovider"],
                         cwd=REPO, capture_output=True, text=True, timeout=300)
    collected = int(re.search(r"(\d+) tests? collected", run.stdout).group(1))
    for number in said:
        assert 0.8 * collected <= number <= 1.2 * collected, (
            f"the docs say about {number} tests; {collected} are collected")
