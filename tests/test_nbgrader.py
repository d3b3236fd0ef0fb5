"""The teacher's workflow with the real nbgrader CLI, in throwaway copies of the course.

For every lesson: generate the release, then grade three students -- one who handed in the
solutions, one who handed in the release untouched, and one whose first exercise raises, whose
last one loops forever and who deleted every graded cell -- then make feedback and export grades.

A tiny made-up lesson pins down how nbgrader 0.9.6 scores on this stack, with the settings of
nbgrader_config.py and nbgrader's own executor in place of the course's guarded one: stderr in a
test cell, an exercise that raises, an infinite loop, a kernel that dies, deleted cells, hidden
tests in feedback.
"""

import ast
import csv
import json
import math
import shutil
import time
from concurrent.futures import ThreadPoolExecutor
from datetime import datetime
from pathlib import Path

import nbformat
import pytest
from IPython.core.inputtransformer2 import TransformerManager
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook
from nbgrader.api import Gradebook
from simclass import hidden_test_lines, visible_text

REPO = Path(__file__).resolve().parent.parent
RAISES = 'raise RuntimeError("broken on purpose")'
LOOPS = "while True:\n    pass"
# A lesson's limit per cell is at least this many times its slowest solution cell, measured in
# the same run (on an idle machine the margin is 4 to 10 times).
LIMIT_MARGIN = 2
MIN_TIMEOUT = 10  # seconds: the looping student's limit is at least this


# ---- reading notebooks and grades --------------------------------------------------------------


def meta(cell):
    return cell.metadata.get("nbgrader", {})


def grade_id(cell):
    return meta(cell).get("grade_id")


def is_test_cell(cell):
    return cell.cell_type == "code" and meta(cell).get("grade") and not meta(cell).get("solution")


def points_per_test(notebook):
    """{grade_id: points} of the autograded test cells."""
    return {grade_id(c): float(meta(c)["points"]) for c in notebook.cells if is_test_cell(c)}


def total_points(notebook):
    return sum(float(meta(c)["points"]) for c in notebook.cells if meta(c).get("grade"))


def written_answers(notebook):
    return [grade_id(c) for c in notebook.cells if meta(c).get("grade") and meta(c).get("solution")]


def read(path):
    return nbformat.read(path, as_version=4)


def leaked_hidden_tests(html_path, notebook):
    text = visible_text(Path(html_path))
    leaks = [line for line in hidden_test_lines(notebook) if line in text]
    return leaks + (["BEGIN HIDDEN TESTS"] if "HIDDEN TESTS" in text else [])


def grades(course, lesson):
    """{student: {grade_id: (auto_score, needs_manual_grade)}} from the course's gradebook."""
    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gradebook:
        return {
            submission.student.id: {
                grade.name: (grade.auto_score, grade.needs_manual_grade)
                for notebook in submission.notebooks
                for grade in notebook.grades
            }
            for submission in gradebook.assignment_submissions(lesson)
        }


def exported(course):
    """{(lesson, student): (score, max_score)} from the CSV of `nbgrader export`."""
    with open(course / "grades.csv", newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    return {(r["assignment"], r["student_id"]): (float(r["score"]), float(r["max_score"])) for r in rows}


def seconds(cell):
    """How long a cell of an executed notebook ran (nbclient records it)."""
    timing = cell.metadata.get("execution", {})
    keys = ("iopub.execute_input", "shell.execute_reply")
    if not all(k in timing for k in keys):
        return 0.0
    start, end = (datetime.fromisoformat(timing[k].replace("Z", "+00:00")) for k in keys)
    return (end - start).total_seconds()


def what_it_printed(notebook_path, gid):
    """The errors and stderr of one cell of an autograded notebook, to explain a lost point."""
    if not Path(notebook_path).is_file():
        return "(no autograded notebook)"
    cells = [c for c in read(notebook_path).cells if grade_id(c) == gid and c.cell_type == "code"]
    outputs = cells[0].outputs if cells else []
    said = [f"{o.ename}: {o.evalue}" for o in outputs if o.output_type == "error"]
    said += [f"stderr: {o.text}" for o in outputs if o.output_type == "stream" and o.name == "stderr"]
    return "; ".join(s[:300] for s in said) or "(no error, no stderr)"


def submit(course, student, lesson, notebook):
    folder = course / "submitted" / student / lesson
    folder.mkdir(parents=True, exist_ok=True)
    nbformat.write(notebook, folder / f"{lesson}.ipynb")


def replace_cells(notebook, new_sources):
    """A copy of the notebook with the code of some cells (by grade_id) replaced."""
    notebook = nbformat.from_dict(notebook)
    for cell in notebook.cells:
        if grade_id(cell) in new_sources:
            cell.source = new_sources[grade_id(cell)]
    return notebook


def without_graded_cells(notebook):
    """A copy of the notebook with every graded cell (tests and written answers) deleted."""
    notebook = nbformat.from_dict(notebook)
    notebook.cells = [c for c in notebook.cells if not meta(c).get("grade")]
    return notebook


# ---- which tests a broken exercise takes down ------------------------------------------------

DEFINITIONS = (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)
OWN_SCOPES = (ast.Lambda, ast.ListComp, ast.SetComp, ast.DictComp, ast.GeneratorExp)


def _python(source):
    return ast.parse(TransformerManager().transform_cell(source)).body  # %magics become Python


def _reads(node):
    """Every name the code reads, including inside functions it defines (calls run those)."""
    return {n.id for n in ast.walk(node) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)}


def _makes(statements):
    """The global names these statements define (not the names local to their functions)."""
    names, todo = set(), list(statements)
    while todo:
        node = todo.pop()
        if isinstance(node, DEFINITIONS):
            names.add(node.name)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names |= {(a.asname or a.name).split(".")[0] for a in node.names}
        elif not isinstance(node, OWN_SCOPES):
            if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
                names.add(node.id)
            todo.extend(ast.iter_child_nodes(node))
    return names


def failing_cells(notebook, broken):
    """grade_ids (or indexes) of the code cells that fail when the ``broken`` cells define nothing.

    A statement fails when it reads a name that was never made; the rest of its cell is then
    skipped, so the names only the rest would make are missing too (a name made earlier keeps
    its old value). A function or class whose body reads a missing name counts as missing
    (calling it fails).
    """
    defined, missing, failing = set(), set(), set()
    for index, cell in enumerate(notebook.cells):
        if cell.cell_type != "code":
            continue
        key = grade_id(cell) or index
        statements = _python(cell.source)
        if key in broken:
            missing |= _makes(statements) - defined
            failing.add(key)
            continue
        for position, statement in enumerate(statements):
            reads_missing = bool(_reads(statement) & missing)
            if isinstance(statement, DEFINITIONS) and reads_missing:
                missing.add(statement.name)
            elif reads_missing:
                missing |= _makes(statements[position:]) - defined
                failing.add(key)
                break
            else:
                made = _makes([statement])
                defined |= made
                missing -= made
    return failing


# ---- the course's own lessons ------------------------------------------------------------------


def broken_plan(notebook):
    """{grade_id: new code}: the first code exercise raises, the last one (if another) loops."""
    exercises = [
        grade_id(c)
        for c in notebook.cells
        if c.cell_type == "code" and meta(c).get("solution") and not meta(c).get("grade")
    ]
    plan = {exercises[0]: RAISES} if exercises else {}
    if len(exercises) > 1:
        plan[exercises[-1]] = LOOPS
    return plan


def expected_scores(result, student):
    """{grade_id: points} each test cell should earn for this student."""
    points = points_per_test(result["source"])
    if student == "solved":
        return points
    if student == "untouched":
        return {g: 0.0 for g in points}
    failing = failing_cells(result["source"], result["plan"])
    return {g: 0.0 if g in failing else p for g, p in points.items()}


def cell_limit(notebook):
    """The seconds per cell the lesson asks its grading for (``None`` if it does not say)."""
    return notebook.metadata.get("grading", {}).get("cell_timeout")


def grade_lesson(lesson, course, copy_course, nbgrader):
    """Run the whole workflow for one lesson in its own course copy; return what it made."""
    started = time.monotonic()
    copy_course(course)
    nbgrader(course, "generate_assignment", lesson)
    source = read(course / "solutions" / lesson / f"{lesson}.ipynb")
    submit(course, "solved", lesson, source)
    submit(course, "untouched", lesson, read(course / "notebooks" / lesson / f"{lesson}.ipynb"))
    logs = {}  # a student nbgrader could not grade fails only the tests about that student
    logs["solved"] = logs["untouched"] = nbgrader(course, "autograde", lesson, expect_rc=None)
    solved_run = course / "autograded" / "solved" / lesson / f"{lesson}.ipynb"
    cells = read(solved_run).cells if solved_run.is_file() else []
    slowest = max([seconds(c) for c in cells if c.cell_type == "code"] or [0.0])
    timeout = cell_limit(source)  # the lesson's own limit per cell, as a teacher's grading uses it
    # the looping student needs no more than that: a shorter limit keeps this test quick
    loop_limit = min(timeout or 120, max(MIN_TIMEOUT, math.ceil(LIMIT_MARGIN * slowest)))
    plan = broken_plan(source)
    if plan:
        submit(course, "broken", lesson, without_graded_cells(replace_cells(source, plan)))
        logs["broken"] = nbgrader(course, "autograde", lesson, "--student", "broken",
                                  f"--Execute.timeout={loop_limit}", expect_rc=None)
    nbgrader(course, "generate_feedback", lesson)
    nbgrader(course, "export")
    return {
        "lesson": lesson,
        "course": course,
        "source": source,
        "plan": plan,
        "timeout": timeout,
        "loop_limit": loop_limit,
        "slowest_cell": slowest,
        "logs": logs,
        "grades": grades(course, lesson),
        "exported": exported(course),
        "seconds": time.monotonic() - started,
    }


@pytest.fixture(scope="module")
def graded(request, tmp_path_factory, copy_course, nbgrader):
    """``graded(lesson)``: what :func:`grade_lesson` made; lessons run two at a time."""
    lessons = sorted(
        {
            item.callspec.params["lesson"]
            for item in request.session.items
            if getattr(item, "module", None) is request.module and "graded" in item.fixturenames
        }
    )
    root = tmp_path_factory.mktemp("graded")

    def attempt(lesson):
        try:
            return grade_lesson(lesson, root / lesson, copy_course, nbgrader)
        except BaseException as error:  # pytest.fail raises a BaseException; report it per lesson
            return error

    with ThreadPoolExecutor(max_workers=2) as pool:  # the 2 cores CI has
        results = dict(zip(lessons, pool.map(attempt, lessons)))
    for lesson, result in results.items():
        if isinstance(result, dict):
            print(
                f"{lesson}: graded in {result['seconds']:.0f} s, slowest solution cell "
                f"{result['slowest_cell']:.1f} s, cell limit {result['timeout']} s"
            )

    def get(lesson):
        result = results[lesson]
        if not isinstance(result, dict):
            pytest.fail(f"grading {lesson} failed: {result}")
        return result

    return get


def score_problems(result, student):
    lesson, course = result["lesson"], result["course"]
    autograded = course / "autograded" / student / lesson / f"{lesson}.ipynb"
    if not autograded.is_file():
        log = result["logs"][student]
        errors = [line for line in (log.stdout + log.stderr).splitlines() if "ERROR" in line or "Error" in line]
        return [f"nbgrader could not grade {student}:\n" + "\n".join(errors[-15:])]
    got = {g: result["grades"][student][g][0] for g in points_per_test(result["source"])}
    return [
        f"{g}: {got[g]} points, expected {points} -- {what_it_printed(autograded, g)}"
        for g, points in expected_scores(result, student).items()
        if got[g] != points
    ]


@pytest.mark.slow
def test_the_solutions_get_full_marks(lesson, graded):
    result = graded(lesson)
    problems = score_problems(result, "solved")
    assert problems == [], f"{lesson}: the solution notebook loses points:\n" + "\n".join(problems)
    waiting = {g: result["grades"]["solved"][g][1] for g in written_answers(result["source"])}
    assert all(waiting.values()), f"{lesson}: every written answer waits for the teacher: {waiting}"


@pytest.mark.slow
def test_the_untouched_release_gets_zero(lesson, graded):
    problems = score_problems(graded(lesson), "untouched")
    assert problems == [], f"{lesson}: the untouched release earns points:\n" + "\n".join(problems)


@pytest.mark.slow
def test_a_raising_and_a_looping_exercise_cost_only_their_tests(lesson, graded):
    result = graded(lesson)
    if not result["plan"]:
        pytest.skip(f"{lesson} has no code exercise")
    problems = score_problems(result, "broken")
    assert problems == [], (
        f"{lesson}: with {result['plan']}, every graded cell deleted (nbgrader puts them back) and "
        f"a cell timeout of {result['loop_limit']} s:\n" + "\n".join(problems)
    )


@pytest.mark.slow
def test_the_lessons_cell_limit_fits_its_solutions(lesson, graded):
    """A lesson states how long one of its cells may run when graded, so a loop that never ends
    costs seconds, not the default 120; its solutions (which earn every point in the same run)
    must have room to spare."""
    result = graded(lesson)
    limit = result["timeout"]
    assert isinstance(limit, int) and limit > 0, (
        f'{lesson}: give the solution notebook\'s metadata "grading": {{"cell_timeout": seconds}} '
        f"(at least {LIMIT_MARGIN} times its slowest cell, which took {result['slowest_cell']:.1f} s here)")
    assert limit >= LIMIT_MARGIN * result["slowest_cell"], (
        f"{lesson}: its slowest solution cell took {result['slowest_cell']:.1f} s, too close to its "
        f"cell_timeout of {limit} s")


@pytest.mark.slow
def test_grading_logs_only_what_a_teacher_must_act_on(lesson, graded):
    result = graded(lesson)
    log = result["logs"]["untouched"]  # the run that graded the solved and the untouched student
    noise = [line for line in (log.stdout + log.stderr).splitlines() if "WARNING" in line or "Warning" in line]
    assert noise == [], f"{lesson}: grading honest hand-ins logged:\n" + "\n".join(noise)
    if LOOPS in result["plan"].values():
        broken = result["logs"]["broken"]
        stopped = [line for line in (broken.stdout + broken.stderr).splitlines() if "was still running" in line]
        assert stopped and all(line.split("] ", 1)[-1].startswith("broken: ") for line in stopped), stopped


@pytest.mark.slow
def test_graded_copies_play_the_demo_games_without_drawing_them(lesson, graded):
    """c.GuardedExecute.draw_animations is off: show_episode plays the game and shows its score."""
    from helpers.render import GameSummary

    result = graded(lesson)
    cells = [c for c in read(result["course"] / "autograded" / "solved" / lesson / f"{lesson}.ipynb").cells
             if c.cell_type == "code" and "show_episode(" in c.source]
    if not cells:
        pytest.skip(f"{lesson} shows no game")
    shown = [json.dumps(c.get("outputs", [])) for c in cells]
    assert not any("data:image/gif" in text for text in shown), f"{lesson}: a graded copy drew a GIF"
    assert any(GameSummary.NOTE in text for text in shown), f"{lesson}: no game's score was shown"


@pytest.mark.slow
def test_feedback_shows_scores_and_no_hidden_tests(lesson, graded):
    result = graded(lesson)
    for student in result["logs"]:
        page = result["course"] / "feedback" / student / lesson / f"{lesson}.html"
        assert page.is_file(), f"no feedback for {student}"
        assert leaked_hidden_tests(page, result["source"]) == [], f"{student}'s feedback shows hidden tests"
        score = sum(expected_scores(result, student).values(), 0.0)  # 0.0 also for a lesson with no autograded tests
        header = f"{lesson} (Score: {round(score, 2)} / {round(total_points(result['source']), 2)})"
        assert header in visible_text(page), f"{student}'s feedback lacks {header!r}"


@pytest.mark.slow
def test_export_has_every_students_scores(lesson, graded):
    result = graded(lesson)
    students = result["logs"]
    # Written answers count 0 until the teacher marks them.
    expected = {
        (lesson, s): (sum(expected_scores(result, s).values()), total_points(result["source"])) for s in students
    }
    assert result["exported"] == expected


# ---- a made-up lesson: how nbgrader scores on this stack ---------------------------------------

TINY = "tiny"
TINY_TIMEOUT = 6  # seconds a cell of the tiny lesson may run when graded (its cells take ~0 s)
KILLS_KERNEL = "import os, signal\nos.kill(os.getpid(), signal.SIGKILL)"
# The course's steps that need its guarded executor (or only add safety to it); the tiny lesson
# is graded with nbgrader's own Execute and the course's other steps.
GUARDED_STEPS = {"grading.restore.RestoreCells", "grading.scan.ScanStudentCode",
                 "grading.feedback.RemoveHiddenTestLines", "grading.feedback.WrapLongOutputLines"}
STEP_LISTS = (("Autograde", "sanitize_preprocessors"), ("Autograde", "autograde_preprocessors"),
              ("GenerateFeedback", "preprocessors"))


def config_with_nbgraders_executor():
    """nbgrader_config.py with nbgrader's Execute for GuardedExecute, and without the steps above."""
    from traitlets.config.loader import PyFileConfigLoader

    text = (REPO / "nbgrader_config.py").read_text(encoding="utf-8")
    config = PyFileConfigLoader("nbgrader_config.py", path=str(REPO)).load_config()
    lines = ["", "# The tiny lesson's steps: nbgrader's own executor."]
    for section, name in STEP_LISTS:
        steps = [step for step in config[section][name] if step not in GUARDED_STEPS]
        steps = ["nbgrader.preprocessors.Execute" if step == "grading.execute.GuardedExecute" else step
                 for step in steps]
        lines.append(f"c.{section}.{name} = {steps!r}")
    return text + "\n".join(lines) + "\n"


def _cell_meta(gid, **flags):
    nbgrader = {"grade_id": gid, "grade": False, "locked": False, "solution": False, "schema_version": 3}
    return {"nbgrader": {**nbgrader, **flags}}


def _exercise(gid, body):
    code = f"def {gid}(x):\n    ### BEGIN SOLUTION\n    {body}\n    ### END SOLUTION"
    return new_code_cell(code, metadata=_cell_meta(gid, solution=True))


def _test(gid, points, code, hidden=""):
    if hidden:
        code += f"\n### BEGIN HIDDEN TESTS\n{hidden}\n### END HIDDEN TESTS"
    return new_code_cell(code, metadata=_cell_meta(gid, grade=True, locked=True, points=points))


def _instructions(gid, text):
    return new_markdown_cell(text, metadata=_cell_meta(gid, locked=True))


def tiny_source():
    """Two exercises after locked instructions; tests that need them, or not, or print to stderr."""
    cells = [
        new_markdown_cell("# A tiny lesson"),
        new_code_cell("import math"),
        _instructions("ex1", "### Exercise 1: double (2 points)"),
        _exercise("double", "return 2 * x"),
        _test("double-test", 2, "assert double(2) == 4", "assert double(21) == 42, 'secret check of 21'"),
        _instructions("ex2", "### Exercise 2: triple (1 point)"),
        _exercise("triple", "return 3 * x"),
        _test("triple-test", 1, "assert triple(2) == 6", "assert triple(7) == 21, 'secret check of 7'"),
        _test("independent-test", 1, "assert math.isqrt(16) == 4"),
        _test("stderr-test", 1, "import sys\nprint('just a warning', file=sys.stderr)\nassert double(1) == 2"),
        _instructions("ex3", "### Exercise 3: explain (1 point)"),
        new_markdown_cell("A model answer.", metadata=_cell_meta("reflection", grade=True, solution=True, points=1)),
    ]
    for index, cell in enumerate(cells):  # stable ids, like the course's own notebooks
        cell.id = grade_id(cell) or f"cell-{index}"
    kernel = {"name": "python3", "display_name": "Python 3", "language": "python"}
    return new_notebook(cells=cells, metadata={"kernelspec": kernel})


@pytest.fixture(scope="module")
def tiny(tmp_path_factory, nbgrader):
    """A course with the tiny lesson, graded for six students in one autograde run."""
    course = tmp_path_factory.mktemp("tiny") / "course"
    (course / "solutions" / TINY).mkdir(parents=True)
    (course / "nbgrader_config.py").write_text(config_with_nbgraders_executor(), encoding="utf-8")
    source = tiny_source()
    nbformat.write(source, course / "solutions" / TINY / f"{TINY}.ipynb")
    nbgrader(course, "generate_assignment", TINY)
    students = {
        "solved": source,
        "untouched": read(course / "notebooks" / TINY / f"{TINY}.ipynb"),
        "raises": replace_cells(source, {"double": RAISES}),
        "loops": replace_cells(source, {"triple": LOOPS}),
        "dies": replace_cells(source, {"triple": KILLS_KERNEL}),
        "deleted": without_graded_cells(source),
    }
    for student, notebook in students.items():
        submit(course, student, TINY, notebook)
    started = time.monotonic()
    # The command line overrides nbgrader_config.py's (much longer) cell timeout.
    autograde = nbgrader(course, "autograde", TINY, f"--Execute.timeout={TINY_TIMEOUT}", expect_rc=None)
    autograde_seconds = time.monotonic() - started
    nbgrader(course, "generate_feedback", TINY)
    nbgrader(course, "export")
    scores = {s: {g: auto for g, (auto, _) in by_id.items()} for s, by_id in grades(course, TINY).items()}
    return {
        "course": course,
        "source": source,
        "autograde": autograde,
        "autograde_seconds": autograde_seconds,
        "scores": scores,
        "exported": exported(course),
    }


def tiny_autograded(tiny, student):
    return read(tiny["course"] / "autograded" / student / TINY / f"{TINY}.ipynb")


def cell_named(notebook, gid):
    return next(c for c in notebook.cells if grade_id(c) == gid)


@pytest.mark.slow
def test_tiny_solved_and_untouched(tiny):
    solved = {"double-test": 2, "triple-test": 1, "independent-test": 1, "stderr-test": 1, "reflection": None}
    untouched = {"double-test": 0, "triple-test": 0, "independent-test": 1, "stderr-test": 0, "reflection": 0}
    assert tiny["scores"]["solved"] == solved  # the written answer waits for the teacher
    assert tiny["scores"]["untouched"] == untouched  # an untouched answer scores 0 at once


@pytest.mark.slow
def test_a_warning_in_a_test_cell_keeps_its_points_and_shows_as_a_warning(tiny):
    # nbgrader 0.9.6 alone scores a test cell that wrote to stderr 0; the config's
    # ScoreTestsByTheirChecks turns stderr into marked stdout before the scores are saved
    outputs = cell_named(tiny_autograded(tiny, "solved"), "stderr-test").outputs
    assert [(o.output_type, o.get("name")) for o in outputs] == [("stream", "stdout")]  # no error
    assert outputs[0].text.startswith("\u26a0\ufe0f This cell also printed a warning (it does not cost points)")
    assert "just a warning" in outputs[0].text
    assert tiny["scores"]["solved"]["stderr-test"] == 1
    page = visible_text(tiny["course"] / "feedback" / "solved" / TINY / f"{TINY}.html")
    assert "This cell also printed a warning (it does not cost points): just a warning" in page


@pytest.mark.slow
def test_an_exercise_that_raises_costs_only_the_tests_that_need_it(tiny):
    scores = tiny["scores"]["raises"]
    assert (scores["double-test"], scores["stderr-test"]) == (0, 0)  # both call double()
    assert (scores["triple-test"], scores["independent-test"]) == (1, 1)  # the rest still ran
    assert failing_cells(tiny["source"], {"double": RAISES}) == {"double", "double-test", "stderr-test"}


@pytest.mark.slow
def test_an_infinite_loop_is_interrupted_at_the_cell_timeout(tiny):
    loop = cell_named(tiny_autograded(tiny, "loops"), "triple")
    assert "CellTimeoutError" in {o.ename for o in loop.outputs if o.output_type == "error"}
    assert TINY_TIMEOUT - 0.5 <= seconds(loop) < TINY_TIMEOUT + 20  # not config's 120 s
    scores = tiny["scores"]["loops"]
    assert (scores["double-test"], scores["triple-test"], scores["independent-test"]) == (2, 0, 1)


@pytest.mark.slow
def test_a_kernel_that_dies_aborts_only_that_student(tiny):
    log = tiny["autograde"].stdout + tiny["autograde"].stderr
    assert tiny["autograde"].returncode == 1
    assert "Kernel died" in log and "error processing assignment 'tiny' for student 'dies'" in log
    assert not (tiny["course"] / "autograded" / "dies" / TINY).exists()
    assert set(tiny["scores"]["dies"].values()) == {None}  # nothing scored: the teacher must look
    assert tiny["exported"][TINY, "dies"] == (0, 6)
    others = [s for s in tiny["scores"] if s != "dies"]
    assert all((tiny["course"] / "autograded" / s / TINY / f"{TINY}.ipynb").is_file() for s in others)


@pytest.mark.slow
def test_deleted_graded_cells_are_put_back_in_place_and_graded(tiny):
    # The written answer follows a locked cell: nbgrader 0.9.6 alone stops grading that student
    # with a KeyError there; nbgrader_config.py's RestoreDeletedCells puts it back.
    order = [grade_id(c) for c in tiny_autograded(tiny, "deleted").cells]
    assert order == [grade_id(c) for c in tiny["source"].cells]
    scores = dict(tiny["scores"]["deleted"])
    assert scores.pop("reflection") is None  # a fresh stub plus a note: the teacher marks it
    assert scores == {g: s for g, s in tiny["scores"]["solved"].items() if g != "reflection"}


@pytest.mark.slow
def test_feedback_hides_hidden_tests_and_their_tracebacks(tiny):
    for student in ("solved", "untouched", "raises", "loops", "deleted"):
        page = tiny["course"] / "feedback" / student / TINY / f"{TINY}.html"
        assert leaked_hidden_tests(page, tiny["source"]) == [], student
        assert "assert double(2) == 4" in visible_text(page)  # the visible test is shown


@pytest.mark.slow
def test_nbgraders_default_feedback_would_show_hidden_tests(tiny, tmp_path, nbgrader):
    """The check above can fail: with nbgrader's own feedback settings the tracebacks leak."""
    course = tmp_path / "course"
    shutil.copytree(tiny["course"], course, ignore=shutil.ignore_patterns("feedback"))
    (course / "nbgrader_config.py").write_text(
        'c = get_config()\nc.CourseDirectory.source_directory = "solutions"\n'
        'c.CourseDirectory.release_directory = "notebooks"\n'
    )
    nbgrader(course, "generate_feedback", TINY, "--student", "untouched")
    page = course / "feedback" / "untouched" / TINY / f"{TINY}.html"
    assert "assert double(21) == 42, 'secret check of 21'" in leaked_hidden_tests(page, tiny["source"])


@pytest.mark.slow
def test_export_matches_the_gradebook(tiny):
    totals = {s: sum(v for v in by_id.values() if v is not None) for s, by_id in tiny["scores"].items()}
    assert tiny["exported"] == {(TINY, s): (float(total), 6.0) for s, total in totals.items()}
    assert totals == {"solved": 5, "untouched": 1, "raises": 2, "loops": 4, "dies": 0, "deleted": 5}


def test_every_setting_in_nbgrader_config_exists_in_nbgrader():
    """A misspelt setting (c.Execute.timout) is only a warning in nbgrader's log; here it fails."""
    from nbgrader.apps import NbGraderApp
    from traitlets.config.loader import PyFileConfigLoader

    config = PyFileConfigLoader("nbgrader_config.py", path=str(REPO)).load_config()
    classes = {}
    from traitlets.utils.importstring import import_item

    steps = [config[section][name] for section, name in STEP_LISTS] + [[config.ZipCollectApp.collector_plugin]]
    ours = [import_item(step) for names in steps for step in names]  # the course's own steps, and nbgrader's
    for cls in list(NbGraderApp().all_configurable_classes()) + ours:
        for parent in cls.mro():
            classes.setdefault(parent.__name__, parent)
    unknown = []
    for section, settings in config.items():
        traits = classes[section].class_traits(config=True) if section in classes else {}
        unknown += [f"c.{section}.{name}" for name in settings if name not in traits]
    assert unknown == [], f"nbgrader 0.9.6 has no such settings: {unknown}"
    assert isinstance(config.Execute.timeout, int) and config.Execute.timeout >= 60
