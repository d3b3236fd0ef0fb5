"""notebooks/ is exactly the release nbgrader makes from solutions/, with nothing secret in it.

Also checks what every lesson needs so that grading works: graded cells with stable ids and
points, and a release that fails only where a student has work to do. The solution notebooks run
through nbmake (``pytest --nbmake solutions/``), with the checks of nbmake_solutions.py.
"""

import asyncio
import filecmp
import fnmatch
import json
import re
import shutil
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient
from nbgrader.coursedir import CourseDirectory

from nbmake_solutions import describe, is_test_cell, nbgrader_meta

REPO = Path(__file__).resolve().parent.parent
SOLUTIONS, NOTEBOOKS = REPO / "solutions", REPO / "notebooks"
IGNORED = tuple(CourseDirectory.class_traits()["ignore"].default())  # .ipynb_checkpoints, ...

DELIMITERS = (
    "BEGIN SOLUTION",
    "END SOLUTION",
    "BEGIN HIDDEN TESTS",
    "END HIDDEN TESTS",
    "BEGIN MARK SCHEME",
    "END MARK SCHEME",
)
STUB_LINES = {"# YOUR CODE HERE", "raise NotImplementedError()", "YOUR ANSWER HERE"}
# A grade_id names the exercise ("leaning-agent-test"). JupyterLab's Create Assignment
# toolbar makes random ones ("cell-8f2c41d0a7b3e519") that mean nothing to a grader.
GRADE_ID = re.compile(r"[a-z0-9]+(?:[-_][a-z0-9]+)*")
RANDOM_GRADE_ID = re.compile(r"cell-[0-9a-f]{8,}")
REGENERATE = "nbgrader generate_assignment {lesson} --force"  # run from the repository root
CELL_TIMEOUT = 600  # seconds; a guard against a hung kernel, not a speed target


def ignored(name):
    return any(fnmatch.fnmatch(name, pattern) for pattern in IGNORED)


def files_under(root):
    """Relative paths of the files under ``root``, skipping what nbgrader skips."""
    root = Path(root)
    if not root.is_dir():
        return set()
    return {
        path.relative_to(root).as_posix()
        for path in root.rglob("*")
        if path.is_file() and not any(ignored(part) for part in path.relative_to(root).parts)
    }


def read_notebook(path):
    return nbformat.read(path, as_version=4)


def secret_lines(notebook):
    """Lines of solutions and hidden tests that appear nowhere else in the source notebook."""
    secret, public = set(), set()
    for cell in notebook.cells:
        lines = cell.source.splitlines()
        whole_answer = nbgrader_meta(cell).get("solution") and not any("BEGIN SOLUTION" in x for x in lines)
        inside = False
        for line in lines:
            if any(d in line for d in DELIMITERS):
                inside = "BEGIN" in line
                continue
            (secret if inside or whole_answer else public).add(line.strip())
    return {line for line in secret - public - STUB_LINES if len(line) >= 3}


def text_lines(path):
    """The lines a reader of ``path`` sees (cell sources and outputs for a notebook)."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except UnicodeDecodeError:
        return []  # an image or other binary file
    if path.suffix != ".ipynb":
        return text.splitlines()
    lines = []
    for cell in json.loads(text)["cells"]:
        lines += "".join(cell["source"]).splitlines()
        for output in cell.get("outputs", []):  # a release has none; a hand-made file might
            parts = [output.get("text", ""), *output.get("data", {}).values(), *output.get("traceback", [])]
            lines += "".join("".join(p) if isinstance(p, list) else str(p) for p in parts).splitlines()
    return lines


# ---- notebooks/ is today's release -----------------------------------------------------------


@pytest.fixture(scope="module")
def generated(tmp_path_factory, copy_course, nbgrader, all_lessons):
    """The release generated from solutions/ in a throwaway course, twice (see determinism)."""
    course = copy_course(tmp_path_factory.mktemp("release") / "course")
    first = tmp_path_factory.mktemp("first-generation")
    if all_lessons:
        nbgrader(course, "generate_assignment", "*", "--force")
        shutil.copytree(course / "notebooks", first / "notebooks")
        nbgrader(course, "generate_assignment", "*", "--force")
    return {"first": first / "notebooks", "second": course / "notebooks"}


def differences(expected_root, actual_root):
    expected, actual = files_under(expected_root), files_under(actual_root)
    problems = [f"missing: {name}" for name in sorted(expected - actual)]
    problems += [f"not made by nbgrader: {name}" for name in sorted(actual - expected)]
    for name in sorted(expected & actual):
        if not filecmp.cmp(Path(expected_root, name), Path(actual_root, name), shallow=False):
            problems.append(f"differs: {name}" + cell_differences(Path(expected_root, name), Path(actual_root, name)))
    return problems


def cell_differences(expected_path, actual_path):
    if expected_path.suffix != ".ipynb":
        return ""
    try:
        expected, actual = read_notebook(expected_path), read_notebook(actual_path)
    except Exception as error:  # a broken file: say so rather than crash
        return f" ({error})"
    if len(expected.cells) != len(actual.cells):
        return f" ({len(actual.cells)} cells, nbgrader makes {len(expected.cells)})"
    changed = [describe(a) for a, b in zip(expected.cells, actual.cells) if a != b]
    return f" (changed: {', '.join(changed)})" if changed else " (same cells, other metadata or formatting)"


def test_generating_the_release_is_deterministic(generated):
    assert differences(generated["first"], generated["second"]) == []


def test_notebooks_has_no_lesson_without_a_source(all_lessons):
    stray = sorted(name for name in files_under(NOTEBOOKS) if name.split("/")[0] not in all_lessons)
    assert stray == [], (
        f"notebooks/ has files no lesson in solutions/ makes: {stray}. notebooks/ holds only what "
        "`nbgrader generate_assignment` makes; delete these (or add their lesson to solutions/)."
    )


def test_release_is_what_nbgrader_makes_today(lesson, generated):
    problems = differences(generated["second"] / lesson, NOTEBOOKS / lesson)
    assert problems == [], (
        f"notebooks/{lesson} is not the release of solutions/{lesson}: never edit notebooks/ by "
        f"hand; from the repository root run `{REGENERATE.format(lesson=lesson)}` and commit "
        "the result.\n" + "\n".join(problems)
    )


# ---- nothing secret in notebooks/ ------------------------------------------------------------


def test_no_file_in_notebooks_has_solution_or_hidden_test_markers():
    found = [
        f"{name}: {marker}"
        for name in sorted(files_under(NOTEBOOKS))
        for marker in DELIMITERS
        if any(marker in line for line in text_lines(NOTEBOOKS / name))
    ]
    assert found == [], f"notebooks/ must not contain solutions or hidden tests: {found}"


def test_release_has_no_solution_or_hidden_test_lines(lesson):
    secrets = secret_lines(read_notebook(SOLUTIONS / lesson / f"{lesson}.ipynb"))
    assert secrets, f"solutions/{lesson} has no solution code or hidden tests to hide"
    leaked = sorted(
        f"{name}: {line.strip()}"
        for name in files_under(NOTEBOOKS / lesson)
        for line in text_lines(NOTEBOOKS / lesson / name)
        if line.strip() in secrets
    )
    assert leaked == [], f"notebooks/{lesson} shows lines of solutions or hidden tests:\n" + "\n".join(leaked)


# ---- graded cells -----------------------------------------------------------------------------


def test_graded_cells_have_stable_unique_ids_and_points(lesson):
    problems, seen = [], set()
    for cell in read_notebook(SOLUTIONS / lesson / f"{lesson}.ipynb").cells:
        meta = nbgrader_meta(cell)
        if not meta:
            continue
        grade_id = meta.get("grade_id", "")
        if not GRADE_ID.fullmatch(grade_id) or RANDOM_GRADE_ID.fullmatch(grade_id) or len(grade_id) > 64:
            problems.append(f"{describe(cell)}: give it a short name like 'leaning-agent-test'")
        if grade_id in seen:
            problems.append(f"{describe(cell)}: two cells have this grade_id")
        seen.add(grade_id)
        if meta.get("grade"):
            points = meta.get("points")
            if not isinstance(points, (int, float)) or isinstance(points, bool) or points <= 0:
                problems.append(f"{describe(cell)}: a graded cell needs points > 0, has {points!r}")
    assert seen, f"solutions/{lesson} has no nbgrader cells"
    assert problems == [], "\n".join(problems)


RUN_ALL_TAG = "raises-exception"  # JupyterLab's Run All (and nbclient) carry on past a cell with it


def test_the_lessons_cell_limit_is_one_the_grader_gives(lesson):
    """A lesson may only lower the grader's limit per cell (c.Execute.timeout): a higher one would
    promise time that grading never gives."""
    from traitlets.config.loader import PyFileConfigLoader

    c = PyFileConfigLoader("nbgrader_config.py", path=str(REPO)).load_config()
    notebook = nbformat.read(SOLUTIONS / lesson / f"{lesson}.ipynb", as_version=4)
    limit = notebook.metadata.get("grading", {}).get("cell_timeout")
    assert limit is None or limit <= c.Execute.timeout, (
        f"{lesson} asks for {limit} s a cell, but the grader stops a cell after {c.Execute.timeout} s "
        f"(c.Execute.timeout in nbgrader_config.py): lower the lesson's cell_timeout, or make its slowest "
        f"cell faster")


def test_exercise_and_test_cells_let_run_all_carry_on(lesson):
    """Untouched, exercise and test cells fail; with the tag, Run All still reaches the end."""
    missing = [
        f"{folder}/{lesson}: {describe(cell)}"
        for folder in (SOLUTIONS, NOTEBOOKS)
        for cell in read_notebook(folder / lesson / f"{lesson}.ipynb").cells
        if cell.cell_type == "code" and (nbgrader_meta(cell).get("solution") or nbgrader_meta(cell).get("grade"))
        and RUN_ALL_TAG not in cell.metadata.get("tags", [])
    ]
    assert missing == [], (
        f"give every exercise and test cell the {RUN_ALL_TAG!r} cell tag (JupyterLab: the gear icon in the "
        "right sidebar, Cell Tags), so that Run All goes on past an unfinished exercise, then regenerate "
        "notebooks/:\n" + "\n".join(missing)
    )


# ---- running the notebooks ---------------------------------------------------------------------


async def execute(notebook_path, workdir):
    """Run a copy of the notebook's folder top to bottom, errors allowed, like a student would."""
    shutil.copytree(notebook_path.parent, workdir, ignore=shutil.ignore_patterns(*IGNORED))
    notebook = read_notebook(workdir / notebook_path.name)
    client = NotebookClient(
        notebook, timeout=CELL_TIMEOUT, allow_errors=True, resources={"metadata": {"path": str(workdir)}}
    )
    await client.async_execute()
    return notebook


@pytest.fixture(scope="module")
def executed(request, tmp_path_factory):
    """``executed(lesson)``: the lesson's release notebook, run untouched (two at a time)."""
    wanted = sorted({item.callspec.params["lesson"] for item in request.session.items
                     if "executed" in getattr(item, "fixturenames", ()) and item.module is request.module})
    root = tmp_path_factory.mktemp("executed")

    async def run_all():
        limit = asyncio.Semaphore(2)  # the 2 cores CI has

        async def run(lesson):
            async with limit:
                try:
                    return await execute(NOTEBOOKS / lesson / f"{lesson}.ipynb", root / lesson)
                except Exception as error:  # reported by the test of that notebook
                    return error

        return dict(zip(wanted, await asyncio.gather(*map(run, wanted))))

    results = asyncio.run(run_all())

    def get(lesson):
        result = results[lesson]
        if isinstance(result, Exception):
            pytest.fail(f"notebooks/{lesson}/{lesson}.ipynb could not be run: {result!r}")
        return result

    return get


def errors(cell):
    return [o for o in cell.get("outputs", []) if o.output_type == "error"]


@pytest.mark.slow
def test_release_fails_only_in_exercises_and_their_tests(lesson, executed):
    """Untouched, only stubs raise NotImplementedError and only test cells fail (a checker's message)."""
    problems = []
    for cell in executed(lesson).cells:
        meta = nbgrader_meta(cell)
        for error in errors(cell):
            if meta.get("solution"):
                allowed = {"NotImplementedError"}
            elif is_test_cell(cell):
                allowed = {"AssertionError", "CheckFailed"}
            else:
                allowed = set()
            if error.ename not in allowed:
                where = "exercise" if meta.get("solution") else "test" if is_test_cell(cell) else "demo"
                problems.append(f"{where} {describe(cell)}: {error.ename}: {error.evalue}")
    assert problems == [], (
        f"notebooks/{lesson} run untouched: stubs may only raise NotImplementedError, test cells may "
        "only fail their checks, demo cells must not fail (catch an unfinished exercise with "
        "helpers.needs):\n" + "\n".join(problems)
    )
