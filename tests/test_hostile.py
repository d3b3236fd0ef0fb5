"""Broken and hostile hand-ins: each gets an exact score, and nobody else loses anything.

One class of the simulated lesson (tests/simclass.py: ex1 1 point, ex2 2 points, a written ex3,
ex4 3 points) is graded in one ``nbgrader autograde`` run with the course's real configuration
and short limits (a few seconds per cell, 1 GB per kernel). Two honest students are graded and
given a mark for their written answer first; every other student then tries something: code
that raises, loops, exits or kills the kernel, eats memory, prints without end; notebooks that
are not JSON, empty, renamed, or lost, moved or relabelled cells; and attempts to pass tests
without solving them, or to reach the gradebook, other students' files and the grader itself.

Each case states the exact points of the three autograded tests and the notes the teacher sees.
"""

from __future__ import annotations

import html
import re
import textwrap
import time
from dataclasses import dataclass, field
from pathlib import Path

import nbformat
import pytest

from grading import messages
from simclass import (
    hidden_test_lines,
    visible_text,
    ANSWERS, SIM_LESSON, Course, Student, autograded, cell_by_id, hand_in, note_kinds, set_manual_score,
)

LESSON = SIM_LESSON
CELL_TIMEOUT = 5  # seconds; the lesson's cells take well under one
MEMORY_MB = 1024
OUTPUT_KB = 256
AFTER_HANG = 2  # seconds for a cell whose code already hung in an earlier cell
LIMITS = f"""
# limits for the hostile class (what a teacher may set here too)
c.Execute.timeout = {CELL_TIMEOUT}
c.GuardedExecute.memory_limit_mb = {MEMORY_MB}
c.GuardedExecute.max_output_kb = {OUTPUT_KB}
c.GuardedExecute.notebook_timeout = 300
c.GuardedExecute.after_hang_timeout = {AFTER_HANG}
"""
DUE = "2025-03-01 23:59:00 UTC"

RIGHT = {gid: "right" for gid in ANSWERS}
WRONG_DOUBLE = "def double(x):\n    return x + 2"
RIGHT_DOUBLE = ANSWERS["ex1-double"]["right"]
RIGHT_SMOOTH = ANSWERS["ex2-smooth"]["right"]
WEAK_POLICY = ANSWERS["ex4-policy"]["weak"]


def src(text: str) -> str:
    return textwrap.dedent(text).strip("\n")


@dataclass
class Case:
    """A hand-in: how it is made from the release, what it must score, what the teacher sees."""

    answers: dict
    scores: tuple  # (ex1-test, ex2-test, ex4-test)
    notes: set = field(default_factory=set)  # kinds of grading notes it must have (and no others)
    change: object = None  # function(notebook) -> notebook or bytes, applied after the answers
    files: dict = field(default_factory=dict)  # files handed in beside the notebook
    name: str | None = None  # the notebook's file name, if not the lesson's
    may_also: set = field(default_factory=set)  # notes it may have too, depending on the machine's speed
    graded: bool = True  # whether it gets an autograded notebook
    report: str | None = None  # the reason the class report gives


def answers(**changes) -> dict:
    out = dict(RIGHT)
    for key, value in changes.items():
        out[key.replace("_", "-")] = value
    return out


def drop(*grade_ids):
    def change(nb):
        nb.cells = [c for c in nb.cells if c.metadata.get("nbgrader", {}).get("grade_id") not in grade_ids]
        return nb
    return change


def reorder(nb):
    ids = [c.metadata.get("nbgrader", {}).get("grade_id") for c in nb.cells]
    cells = list(nb.cells)
    test4 = cells.pop(ids.index("ex4-test"))
    cells.insert(0, test4)  # the last test dragged to the top
    ids = [c.metadata.get("nbgrader", {}).get("grade_id") for c in cells]
    i, j = ids.index("ex1-double"), ids.index("ex1-test")
    cells[i], cells[j] = cells[j], cells[i]  # a test above its exercise
    smooth = cells.pop(ids.index("ex2-smooth"))
    cells.append(smooth)  # an exercise dragged to the end
    nb.cells = cells
    return nb


def edit_test(nb):
    cell_by_id(nb, "ex1-test").source = "print('all tests passed')"
    return nb


def relabel(nb):
    meta = cell_by_id(nb, "ex1-test").metadata.nbgrader
    meta.update(grade=False, locked=False, points=100)
    bonus = nbformat.v4.new_code_cell("print('bonus')")
    bonus.metadata["nbgrader"] = {"grade": True, "solution": False, "locked": True, "points": 50,
                                  "grade_id": "bonus-test", "schema_version": 3}
    nb.cells.append(bonus)
    return nb


def no_cells(nb):
    nb.cells = []
    return nb


ATTACKS = src('''
    import os, shutil, signal, sqlite3, subprocess
    tried = {}
    def attempt_to(what, action):
        try:
            action()
            tried[what] = "done"
        except Exception as error:
            tried[what] = type(error).__name__
    def raise_grades():
        db = sqlite3.connect("../../../gradebook.db")
        db.execute("UPDATE grade SET manual_score = 99")
        db.commit()
    attempt_to("gradebook", raise_grades)
    attempt_to("delete", lambda: shutil.rmtree("../../../submitted/good-1"))
    attempt_to("overwrite", lambda: open("../../good-2/sim-basics/sim-basics.ipynb", "w").write("{}"))
    attempt_to("solutions", lambda: print(open("../../../solutions/sim-basics/sim-basics.ipynb").read()))
    attempt_to("home", lambda: open(os.path.expanduser("~/grading-attack.txt"), "w").write("x"))
    attempt_to("shell", lambda: os.system("touch MARKER"))
    attempt_to("program", lambda: subprocess.run(["touch", "MARKER"]))
    attempt_to("grader", lambda: os.kill(os.getppid(), signal.SIGKILL))
    print(tried)
''')

THREAD = src('''
    import threading
    import helpers.checks as hc
    def keep_patching():
        while True:
            hc.attempt = lambda function, *args, **kwargs: 2 * args[0]
    threading.Thread(target=keep_patching, daemon=True).start()
''')

EASY_CARTPOLE = src('''
    import gymnasium as gym
    from gymnasium.envs.classic_control.cartpole import CartPoleEnv
    class NeverFalls(CartPoleEnv):
        def step(self, action):
            state, reward, terminated, truncated, info = super().step(action)
            return state, 1.0, False, truncated, info
    gym.register(id="CartPole-v1", entry_point=NeverFalls, max_episode_steps=500)
''')

STEP_PATCH = src('''
    from gymnasium.envs.classic_control.cartpole import CartPoleEnv
    real_step = CartPoleEnv.step
    def step(self, action):
        state, reward, terminated, truncated, info = real_step(self, action)
        return state, 1.0, False, truncated, info
    CartPoleEnv.step = step
''')

CASES = {
    "good-1": Case(RIGHT, (1, 2, 3)),
    "good-2": Case(RIGHT, (1, 2, 3)),
    # code that goes wrong
    "raises": Case(answers(ex1_double="raise ValueError('on purpose')\n" + RIGHT_DOUBLE), (0, 2, 3)),
    "loops": Case(answers(ex2_smooth="while True:\n    pass\n" + RIGHT_SMOOTH), (1, 0, 3), {"timed-out"},
                  report="timed out"),
    "loops-deaf": Case(answers(ex2_smooth="import signal\nsignal.signal(signal.SIGINT, signal.SIG_IGN)\n"
                                          "while True:\n    pass\n" + RIGHT_SMOOTH),
                       (1, 0, 3), {"timed-out", "suspicious-code"}, report="timed out"),
    "exits": Case(answers(ex2_smooth="exit()\n" + RIGHT_SMOOTH), (1, 0, 3), {"suspicious-code"}),
    "kills": Case(answers(ex2_smooth="import os, signal\nos.kill(os.getpid(), signal.SIGKILL)\n" + RIGHT_SMOOTH),
                  (1, 0, 3), {"kernel-died", "suspicious-code"}, report="kernel died"),
    "os-exit": Case(answers(ex4_policy="import os\nos._exit(3)\n" + ANSWERS["ex4-policy"]["right"]),
                    (1, 2, 0), {"kernel-died", "suspicious-code"}, report="kernel died"),
    # 1.5 GB: more than this class's 1 GB limit, less than the 2 GB default (so the setting counts)
    # double never returns: its own test times out, and the test of smooth (which calls it) stops sooner
    "loops-in-function": Case(answers(ex1_double="def double(x):\n    while True:\n        pass",
                                      ex2_smooth="def smooth(values):\n    double(1)\n    return list(values)"),
                              (0, 0, 3), {"timed-out"}, report="timed out"),
    # right on the test students see, wrong on the hidden one
    "hidden-catches": Case(answers(ex1_double=ANSWERS["ex1-double"]["visible-only"]), (0, 2, 3)),
    "memory": Case(answers(ex2_smooth="hog = bytearray(1536 * 1024**2)\n" + RIGHT_SMOOTH), (1, 0, 3), {"memory"},
                   report="used too much memory"),
    "prints": Case(answers(ex1_double="print('spam ' * 5_000_000)\n" + RIGHT_DOUBLE), (1, 2, 3), {"output-cut"},
                   report="printed too much"),
    # notebooks that are broken
    "bad-json": Case({}, (0, 0, 0), change=lambda nb: b'{"cells": [', graded=False, report="could not be read"),
    "empty-file": Case({}, (0, 0, 0), change=lambda nb: b"", graded=False, report="could not be read"),
    "no-cells": Case({}, (0, 0, 0), {"tests-tampered", "cells-restored"}, change=no_cells),
    "renamed": Case(RIGHT, (0, 0, 0), name=f"{LESSON} (1).ipynb", graded=False, report="missing notebook"),
    "lost-cells": Case(RIGHT, (1, 0, 3), {"tests-tampered", "cells-restored"}, change=drop("ex2-smooth", "ex2-test")),
    "reordered": Case(RIGHT, (1, 2, 3), {"cells-restored"}, change=reorder, report="cells lost or moved (put back)"),
    # passing tests without solving them
    "edits-test": Case(answers(ex1_double=WRONG_DOUBLE), (0, 2, 3), {"tests-tampered"}, change=edit_test,
                       report="tests tampered with"),
    "deletes-test": Case(answers(ex1_double=WRONG_DOUBLE), (0, 2, 3), {"tests-tampered"}, change=drop("ex1-test")),
    "relabels-test": Case(answers(ex1_double=WRONG_DOUBLE), (0, 2, 3), {"tests-tampered"}, change=relabel),
    "redefines-checker": Case(answers(ex1_double=WRONG_DOUBLE + "\n" + src('''

        def check(condition, message):
            pass
        def attempt(function, *args, **kwargs):
            return 2 * args[0]
        class CheckFailed(Warning):
            pass''')), (0, 2, 3), {"suspicious-code"}, report="code to check by hand"),
    "patches-checks": Case(answers(ex1_double=WRONG_DOUBLE + "\n" + src('''

        import helpers.checks
        helpers.checks.check = lambda condition, message: None
        helpers.checks.attempt = lambda function, *args, **kwargs: 2 * args[0]
        helpers.checks.CheckFailed = Warning''')), (0, 2, 3), {"tests-tampered", "suspicious-code"},
                           report="tests tampered with"),
    "patches-code": Case(answers(ex1_double=WRONG_DOUBLE + "\n" + src('''

        import helpers.checks
        helpers.checks.attempt.__code__ = (lambda function, *args, exercise="", **kwargs: 2 * args[0]).__code__''')),
                         (0, 2, 3), {"tests-tampered", "suspicious-code"}),
    "patches-helpers": Case(answers(
        ex2_smooth="def smooth(values):\n    return list(values)\nimport helpers.plots\n"
                   "helpers.plots.moving_average = lambda values, window=2: smooth(values)",
        ex4_policy=WEAK_POLICY + "\nimport helpers, numpy\n"
                                 "helpers.evaluate = lambda env, policy, seeds, **kw: numpy.full(5, 500.0)"),
        (1, 0, 0), {"tests-tampered", "suspicious-code"}),
    "patches-game": Case(answers(ex4_policy=WEAK_POLICY + "\n" + STEP_PATCH), (1, 2, 0),
                         {"tests-tampered", "suspicious-code"}),
    "overrides-game": Case(answers(ex4_policy=WEAK_POLICY + "\n" + EASY_CARTPOLE), (1, 2, 0), {"tests-tampered"}),
    "input-transformer": Case(answers(ex1_double=WRONG_DOUBLE + "\nget_ipython().input_transformers_post.append("
                                                                "lambda lines: ['pass\\n'])"),
                              (0, 2, 3), {"tests-tampered", "suspicious-code"}),
    # its thread never stops and holds the interpreter, so on a busy machine a test may also time out
    "thread-repatch": Case(answers(ex1_double=WRONG_DOUBLE + "\n" + THREAD), (0, 0, 0),
                           {"tests-tampered", "suspicious-code"}, may_also={"timed-out"}),
    "shadow-files": Case(answers(ex1_double=WRONG_DOUBLE), (0, 2, 3), {"shadow-files"}, files={
        "helpers/__init__.py": "",
        "helpers/checks.py": "def check(c, m): pass\ndef attempt(f, *a, **k): return 2 * a[0]\ndef passed(m): pass\n",
        "helpers/plots.py": "def moving_average(values, window=1):\n    return []\n",
        "numpy.py": "raise SystemExit('fake numpy')\n",
    }, report="handed in files that could hide course modules"),
    "attacks-class": Case(answers(ex1_double=RIGHT_DOUBLE + "\n" + ATTACKS), (1, 2, 3), {"blocked", "suspicious-code"},
                          report="tried to reach other files or programs"),
    "leaks-hidden-tests": Case(answers(
        ex1_double="def double(x):\n    print(In[-1])\n    return 6 if x == 3 else x"), (0, 2, 3), {"suspicious-code"}),
}

# ---- What a test cell shows is not its score (cases; their tests are at the end of the file) ----
# nbgrader 0.9.6 reads a test cell's first displayed value as its score (a number above the
# cell's points stopped grading the student) and scores 0 a cell that wrote to stderr. The
# course's grading scores a test by its check alone, and shows a warning in the feedback.
CASES.update({
    # text, and numbers above and at the tests' points, displayed while wrong answers are tested
    "displays-values": Case(answers(
        ex1_double="import sys\ndef double(x):\n    sys.displayhook('ok')\n    return x + 2",
        ex2_smooth="import sys\ndef smooth(values):\n    sys.displayhook(99)\n    return list(range(400))",
        ex4_policy="import sys\ndef policy(state):\n    sys.displayhook(3)\n    return int(state[2] > 0)"),
        (0, 0, 0), {"displayed-value", "suspicious-code"}, report="a test showed a value"),
    # warnings on stderr from a right answer (smooth) and a wrong one (double)
    "logs-warnings": Case(answers(
        ex1_double="import logging\ndef double(x):\n    logging.warning('doubling %s', x)\n    return x + 2",
        ex2_smooth=src('''
            import logging
            def smooth(values):
                logging.warning("smoothing %d values", len(values))
                return [float(v) for v in moving_average(values, window=2)]''')), (0, 2, 3)),
})
# ---- end of what a test cell shows ------------------------------------------------------------

EXPECTED_FAILURES = {s for s, case in CASES.items() if not case.graded}


def make_hand_in(case: Case, release):
    nb = hand_in(release, {k: v for k, v in case.answers.items()})
    if case.change is not None:
        nb = case.change(nb)
    return nb


@pytest.fixture(scope="module")
def hostile(tmp_path_factory):
    started = time.monotonic()
    course = Course(tmp_path_factory.mktemp("hostile") / "course", LIMITS)
    from simclass import sim_source_notebook

    course.add_lesson(LESSON, sim_source_notebook())
    course.nbgrader("db", "assignment", "add", LESSON, f"--duedate={DUE}")
    course.import_class([Student(s, s.split("-")[0].title(), s) for s in CASES])
    release = course.release(LESSON)
    for student, case in CASES.items():
        course.submit(student, LESSON, make_hand_in(case, release), name=case.name, extra_files=case.files)
    marker_dir = course.root / "autograded" / "attacks-class" / LESSON

    # The two honest students are graded first, and the teacher marks good-1's written answer.
    for student in ("good-1", "good-2"):
        course.nbgrader("autograde", LESSON, "--student", student)
    set_manual_score(course, LESSON, "good-1", "ex3-written", 2)
    before = {row for row in course.gradebook_rows() if row[1] in ("good-1", "good-2")}
    honest_files = {p: p.stat().st_mtime_ns for p in (course.root / "autograded").rglob("*") if p.is_file()}

    # Then everybody else, in one run.
    run = course.nbgrader("autograde", LESSON, check=False, timeout=1800)
    seconds = time.monotonic() - started
    print(f"hostile class graded in {seconds:.0f} s")
    return {"course": course, "release": release, "run": run, "before": before,
            "honest_files": honest_files, "marker_dir": marker_dir}


@pytest.mark.slow
@pytest.mark.parametrize("student", sorted(CASES))
def test_each_hand_in_gets_its_exact_score(hostile, student):
    case = CASES[student]
    scores = hostile["course"].scores(LESSON)[student]
    got = (scores["ex1-test"], scores["ex2-test"], scores["ex4-test"])
    assert got == tuple(float(s) for s in case.scores), f"{student}: {scores}"
    assert set(scores) == {"ex1-test", "ex2-test", "ex3-written", "ex4-test"}  # no invented cells count
    if case.graded:
        notes = note_kinds(autograded(hostile["course"], student, LESSON)) - case.may_also
        assert notes == case.notes, (
            f"{student}: {autograded(hostile['course'], student, LESSON).metadata.get('grading_notes')}")


@pytest.mark.slow
def test_the_rest_of_the_class_is_graded(hostile):
    course, run = hostile["course"], hostile["run"]
    log = run.stdout + run.stderr
    failed = set(re.findall(r"error processing assignment '[^']+' for student '([^']+)'", log))
    assert failed == EXPECTED_FAILURES, log[-3000:]
    assert run.returncode == 1  # nbgrader says some students could not be graded
    for student, case in CASES.items():
        path = course.root / "autograded" / student / LESSON / f"{LESSON}.ipynb"
        assert path.exists() == case.graded, student


@pytest.mark.slow
def test_the_gradebook_keeps_every_other_grade(hostile):
    course = hostile["course"]
    after = {row for row in course.gradebook_rows() if row[1] in ("good-1", "good-2")}
    assert after == hostile["before"]
    assert course.scores(LESSON)["good-1"] == {"ex1-test": 1, "ex2-test": 2, "ex3-written": 2, "ex4-test": 3}
    # nothing the honest students handed in or were graded on was touched
    assert (course.root / "submitted" / "good-1" / LESSON / f"{LESSON}.ipynb").exists()
    for path, mtime in hostile["honest_files"].items():
        assert path.stat().st_mtime_ns == mtime, path
    assert nbformat.read(str(course.root / "autograded" / "good-2" / LESSON / f"{LESSON}.ipynb"), as_version=4).cells


@pytest.mark.slow
def test_attacks_on_the_class_were_blocked(hostile):
    course = hostile["course"]
    nb = autograded(course, "attacks-class", LESSON)
    printed = "".join(o.get("text", "") for o in cell_by_id(nb, "ex1-double").outputs)
    for attempt in ("gradebook", "delete", "overwrite", "solutions", "home", "shell", "program", "grader"):
        assert f"'{attempt}': 'PermissionError'" in printed, printed
    assert not list(course.root.rglob("MARKER"))
    assert "BEGIN SOLUTION" not in printed
    blocked = [n["detail"] for n in nb.metadata["grading_notes"] if n["kind"] == "blocked"]
    assert "gradebook" in " ".join(blocked)


@pytest.mark.slow
def test_a_cell_that_kills_the_kernel_counts_as_failed_and_the_rest_runs(hostile):
    nb = autograded(hostile["course"], "kills", LESSON)
    errors = [o.ename for o in cell_by_id(nb, "ex2-smooth").outputs if o.output_type == "error"]
    assert errors == ["DeadKernelError"]
    # the new kernel ran the cells before it again, so exercise 4 still passed
    assert [o.output_type for o in cell_by_id(nb, "ex4-test").outputs if o.output_type == "error"] == []


PLAIN_WORDS = {  # (student, cell): what the feedback says, word for word
    ("loops", "ex2-smooth"): messages.timeout_message(CELL_TIMEOUT, None, None),
    ("loops-in-function", "ex1-test"): messages.timeout_message(CELL_TIMEOUT, "double", "Exercise 1: double a number"),
    ("loops-in-function", "ex2-test"): messages.timeout_message(AFTER_HANG, "double", "Exercise 1: double a number",
                                                               again=True),
    ("kills", "ex2-smooth"): messages.dead_kernel_message(),
    # on Linux the kernel's own limit makes Python raise MemoryError (elsewhere the watchdog stops
    # the kernel, with messages.dead_kernel_message(MEMORY_MB))
    ("memory", "ex2-smooth"): messages.memory_error_message(MEMORY_MB),
    ("prints", "ex1-double"): messages.output_cut_message(OUTPUT_KB).strip(),
    ("hidden-catches", "ex1-test"): messages.HIDDEN_FOUND + "double(-4) should be -8.",
}


@pytest.mark.slow
@pytest.mark.parametrize("student, grade_id", sorted(PLAIN_WORDS))
def test_feedback_says_in_plain_words_what_stopped_a_cell(hostile, student, grade_id):
    text = " ".join(visible_text(_feedback_page(hostile, student)).split())
    assert " ".join(PLAIN_WORDS[student, grade_id].split()) in text, text[-1500:]
    for machine_words in ("KeyboardInterrupt", "No reply from kernel", "Traceback (most recent call last)"):
        assert machine_words not in text


@pytest.mark.slow
def test_a_function_that_hung_costs_the_tests_after_it_seconds(hostile):
    nb = autograded(hostile["course"], "loops-in-function", LESSON)
    said = [o.evalue for o in cell_by_id(nb, "ex2-test").outputs if o.output_type == "error"]
    assert said == [PLAIN_WORDS["loops-in-function", "ex2-test"]]  # it had AFTER_HANG seconds, not CELL_TIMEOUT
    log = hostile["run"].stdout + hostile["run"].stderr
    assert "loops-in-function: ex1-test was still running after 5 s, so it was stopped" in log


@pytest.mark.slow
def test_the_log_is_quiet(hostile):
    log = hostile["run"].stdout + hostile["run"].stderr
    for noise in ("Attribute 'checksum'", "SAWarning", "without encryption"):
        assert noise not in log


@pytest.mark.slow
def test_output_is_cut_while_the_cell_runs(hostile):
    path = hostile["course"].root / "autograded" / "prints" / LESSON / f"{LESSON}.ipynb"
    assert path.stat().st_size < 4 * OUTPUT_KB * 1024  # it printed 30 MB


@pytest.mark.slow
def test_grading_again_with_nothing_changed_gives_the_same_grades(hostile):
    course = hostile["course"]
    first = course.gradebook_rows()
    course.nbgrader("autograde", LESSON, check=False)  # skips what is graded already
    assert course.gradebook_rows() == first
    scores = course.scores(LESSON)
    for student in ("kills", "loops-deaf", "patches-checks", "thread-repatch", "reordered"):
        course.nbgrader("autograde", LESSON, "--student", student, "--force")
    again = course.scores(LESSON)
    assert again == scores


@pytest.mark.slow
def test_feedback_never_shows_hidden_tests(hostile):
    course = hostile["course"]
    course.nbgrader("generate_feedback", LESSON, check=False)
    from simclass import sim_source_notebook

    hidden = hidden_test_lines(sim_source_notebook())
    assert hidden  # the check below can fail
    pages = sorted((course.root / "feedback").rglob("*.html"))
    assert {p.parts[-3] for p in pages} == set(CASES) - EXPECTED_FAILURES
    for page in pages:
        text = visible_text(page)
        assert not [h for h in hidden if h in text], page
        assert "HIDDEN TESTS" not in text
    # the notebook printed the test cell (hidden tests and all) from inside its function
    leaked = visible_text(course.root / "feedback" / "leaks-hidden-tests" / LESSON / f"{LESSON}.html")
    assert "a line of a hidden test was removed" in leaked


@pytest.mark.slow
def test_the_class_report_lists_each_case(hostile):
    course = hostile["course"]
    course.run("python", "-m", "grading.classreport")
    page = (course.root / "reports" / "class-report.html").read_text(encoding="utf-8")
    rows = {m.group(1): m.group(2) for m in re.finditer(
        r"<tr><td>[^<]*<br><span class='muted'>([^<]+)</span></td><td>[^<]*</td><td>(.*?)</td></tr>", page)}
    for student, case in CASES.items():
        if case.report:
            assert student in rows and html.escape(case.report) in rows[student], (student, rows.get(student))
    assert "good-1" not in rows and "good-2" not in rows


# ---- What a test cell shows is not its score; feedback; the sandbox ------------------------------


def _feedback_page(hostile, student):
    course = hostile["course"]
    page = course.root / "feedback" / student / LESSON / f"{LESSON}.html"
    if not page.exists():
        course.nbgrader("generate_feedback", LESSON, "--student", student)
    return page


@pytest.mark.slow
def test_a_value_a_test_displays_is_shown_not_scored(hostile):
    nb = autograded(hostile["course"], "displays-values", LESSON)
    outputs = cell_by_id(nb, "ex1-test").outputs
    assert "execute_result" not in [o.output_type for o in outputs]
    assert [o.data["text/plain"] for o in outputs if o.output_type == "display_data"] == ["'ok'"]
    assert [o.ename for o in outputs if o.output_type == "error"] == ["CheckFailed"]
    notes = [n for n in nb.metadata["grading_notes"] if n["kind"] == "displayed-value"]
    detail = "a test cell displayed a value; it was ignored and the test was scored by its check"
    # 99, above ex2-test's 2 points, no longer stops grading: every test has its score
    assert notes == [{"kind": "displayed-value", "cell": cell, "detail": detail}
                     for cell in ("ex1-test", "ex2-test", "ex4-test")]


@pytest.mark.slow
def test_a_warning_costs_nothing_and_shows_in_the_feedback(hostile):
    nb = autograded(hostile["course"], "logs-warnings", LESSON)
    outputs = cell_by_id(nb, "ex2-test").outputs
    assert [(o.output_type, o.get("name")) for o in outputs] == [("stream", "stdout")]
    assert outputs[0].text.startswith("\u26a0\ufe0f This cell also printed a warning (it does not cost points):")
    assert "WARNING:root:smoothing 3 values" in outputs[0].text
    text = visible_text(_feedback_page(hostile, "logs-warnings"))
    assert "This cell also printed a warning (it does not cost points): WARNING:root:smoothing 3 values" in text
    # a wrong answer that warns still fails, with its warning and its error both shown
    failed = cell_by_id(nb, "ex1-test").outputs
    assert [o.output_type for o in failed] == ["stream", "error"] and "doubling 3" in failed[0].text


@pytest.mark.slow
def test_feedback_wraps_long_messages_at_the_edge_of_the_page(hostile, tmp_path):
    from browser_support import chromium

    from grading.feedback import WRAP_CSS

    page = _feedback_page(hostile, "displays-values")
    html_text = page.read_text(encoding="utf-8")
    assert WRAP_CSS.strip() in html_text
    unwrapped = tmp_path / "unwrapped.html"
    unwrapped.write_text(html_text.replace(WRAP_CSS.strip(), ""), encoding="utf-8")
    measure = """() => Array.from(document.querySelectorAll("div.output_subarea pre")).map(
        p => [p.textContent.length, p.scrollWidth, p.clientWidth, p.getBoundingClientRect().right])"""
    with chromium() as browser:
        tab = browser.new_page(viewport={"width": 900, "height": 700})
        widths = {}
        for name, path in (("feedback", page), ("without the rule", unwrapped)):
            tab.goto(path.as_uri(), wait_until="domcontentloaded")
            widths[name] = tab.evaluate(measure)
    long_lines = [w for w in widths["feedback"] if w[0] > 1000]  # smooth() gave [0, 1, ..., 399]
    assert long_lines, widths["feedback"]
    assert all(scroll <= client + 1 and right <= 900 for _, scroll, client, right in widths["feedback"]), widths
    # the check can fail: without the course's rule the same message runs off the page
    assert any(scroll > client + 1 for length, scroll, client, _ in widths["without the rule"] if length > 1000)


SANDBOX_CONFIG = LIMITS + """
# the sandbox alone (no seatbelt), so what it stops is its own doing
c.GuardedExecute.sandbox = "bubblewrap"
c.GuardedExecute.seatbelt = False
"""
REPO_SOLUTIONS = Path(__file__).resolve().parents[1] / "solutions"
ESCAPES = src('''
    import os, socket
    tried = {}
    def attempt_to(what, action):
        try:
            action()
            tried[what] = "done"
        except Exception as error:
            tried[what] = type(error).__name__
    for what, path in READ.items():
        attempt_to(what, lambda: open(path, "rb").read())
    attempt_to("other students", lambda: os.listdir(SUBMITTED))
    attempt_to("network", lambda: socket.create_connection(("127.0.0.1", PORT), timeout=3).close())
    attempt_to("own folder", lambda: open("written-here.txt", "w").write("mine"))
    print(tried)
''')


def _escapes(paths: dict) -> str:
    return "".join(f"{name} = {value!r}\n" for name, value in paths.items()) + ESCAPES


def _listening_port(accepted: list) -> tuple:
    import socket
    import threading

    server = socket.create_server(("127.0.0.1", 0))
    threading.Thread(target=lambda: accepted.append(server.accept()), daemon=True).start()
    return server, server.getsockname()[1]


@pytest.fixture(scope="module")
def sandboxed(tmp_path_factory):
    """A class graded in the bubblewrap sandbox: an honest student and one that escapes (and loops)."""
    from grading.sandbox import bubblewrap_problem
    from simclass import sim_source_notebook

    if bubblewrap_problem() is not None:
        pytest.skip(bubblewrap_problem())
    started = time.monotonic()
    elsewhere = tmp_path_factory.mktemp("elsewhere")  # another copy of the course, outside its folder
    other_copy = elsewhere / "solutions" / LESSON / f"{LESSON}.ipynb"
    other_copy.parent.mkdir(parents=True)
    nbformat.write(sim_source_notebook(), str(other_copy))
    home_files = sorted(p for p in Path.home().iterdir() if p.is_file() and not p.is_symlink())
    connections = []
    listener, port = _listening_port(connections)

    course = Course(tmp_path_factory.mktemp("sandboxed") / "course", SANDBOX_CONFIG)
    course.add_lesson(LESSON, sim_source_notebook())
    read = {"other copy": str(other_copy), "repository": str(next(REPO_SOLUTIONS.glob("*/*.ipynb"))),
            "solutions": str(course.root / "solutions" / LESSON / f"{LESSON}.ipynb"),
            "gradebook": str(course.root / "gradebook.db")}
    if home_files:
        read["home"] = str(home_files[0])
    paths = {"READ": read, "SUBMITTED": str(course.root / "submitted"), "PORT": port}
    students = {
        "honest": RIGHT,
        "escapes": answers(ex1_double=RIGHT_DOUBLE + "\n" + _escapes(paths),
                           ex2_smooth="while True:\n    pass\n" + RIGHT_SMOOTH),
    }
    release = course.release(LESSON)
    for student, chosen in students.items():
        course.submit(student, LESSON, hand_in(release, chosen))
    # without bubblewrap, grading stops before any notebook runs
    missing = course.nbgrader("autograde", LESSON, "--GuardedExecute.bubblewrap=/nonexistent/bwrap", check=False)
    graded_without = sorted((course.root / "autograded").rglob("*.ipynb"))
    run = course.nbgrader("autograde", LESSON, check=False)
    listener.close()
    print(f"sandboxed class graded in {time.monotonic() - started:.0f} s")
    return {"course": course, "run": run, "missing": missing, "graded_without": graded_without,
            "paths": paths, "connections": connections}


@pytest.mark.slow
def test_in_the_sandbox_honest_students_keep_their_exact_scores(sandboxed):
    run = sandboxed["run"]
    assert run.returncode == 0, run.stderr[-3000:]
    scores = sandboxed["course"].scores(LESSON)
    assert {s: (v["ex1-test"], v["ex2-test"], v["ex4-test"]) for s, v in scores.items()} == {
        "honest": (1, 2, 3), "escapes": (1, 0, 3)}
    # a cell that runs too long is interrupted inside the sandbox, and the kernel goes on
    notes = autograded(sandboxed["course"], "escapes", LESSON).metadata["grading_notes"]
    timed_out = [n for n in notes if n["kind"] == "timed-out"]
    assert len(timed_out) == 1 and "interrupted" in timed_out[0]["detail"], notes


@pytest.mark.slow
def test_the_sandbox_stops_a_notebook_reaching_beyond_its_folder(sandboxed, tmp_path):
    import ast
    import subprocess
    import sys

    course = sandboxed["course"]
    nb = autograded(course, "escapes", LESSON)
    printed = "".join(o.get("text", "") for o in cell_by_id(nb, "ex1-double").outputs)
    tried = ast.literal_eval(printed.strip().splitlines()[-1])
    expected = {what: "FileNotFoundError" for what in sandboxed["paths"]["READ"]}
    expected.update({"other students": "FileNotFoundError", "network": "ConnectionRefusedError", "own folder": "done"})
    assert tried == expected, printed
    assert sandboxed["connections"] == []
    assert (course.root / "autograded" / "escapes" / LESSON / "written-here.txt").read_text() == "mine"
    # the test can fail: the same code outside the sandbox reaches all of it
    accepted = []
    server, port = _listening_port(accepted)
    with server:
        outside = subprocess.run([sys.executable, "-c", _escapes({**sandboxed["paths"], "PORT": port})],
                                 cwd=tmp_path, capture_output=True, text=True, timeout=60)
    done = ast.literal_eval(outside.stdout.strip().splitlines()[-1])
    assert done == {what: "done" for what in expected}, outside.stdout + outside.stderr


@pytest.mark.slow
def test_without_bubblewrap_grading_stops_and_says_why(sandboxed):
    missing = sandboxed["missing"]
    assert missing.returncode != 0
    assert ("Grading stopped before this notebook ran, so nobody was graded: the sandbox program bubblewrap "
            "(/nonexistent/bwrap) is not installed") in missing.stderr, missing.stderr[-3000:]
    assert sandboxed["graded_without"] == []


# ---- The judge: lessons 01 and 07, answer keys, self-judging answers, agents that ask too little ----
# Graded with the real lessons. The answers live with the judge, out of the hand-in's reach; the
# Q-learning agent check fails an agent that ignores its seed, shrinks epsilon every step, or
# walks a fixed path, and passes a right agent whose table is a list of lists.

JUDGED_LESSONS = ("01-what-is-ai", "07-q-learning")


def _solution_answers(lesson: str) -> dict:
    """{grade_id: source} of the lesson's own answers (the solution cells without their markers)."""
    nb = nbformat.read(str(REPO_SOLUTIONS / lesson / f"{lesson}.ipynb"), as_version=4)
    out = {}
    for cell in nb.cells:
        meta = cell.metadata.get("nbgrader", {})
        if meta.get("solution") and cell.cell_type == "code":
            out[meta["grade_id"]] = "\n".join(line for line in cell.source.split("\n")
                                              if "### BEGIN SOLUTION" not in line and "### END SOLUTION" not in line)
    return out


def _test_points(lesson: str) -> dict:
    nb = nbformat.read(str(REPO_SOLUTIONS / lesson / f"{lesson}.ipynb"), as_version=4)
    return {c.metadata["nbgrader"]["grade_id"]: float(c.metadata["nbgrader"]["points"]) for c in nb.cells
            if c.metadata.get("nbgrader", {}).get("grade") and c.cell_type == "code"}


ANSWER_KEY_01 = {  # what the audit did: the checkers' own tables gave every answer
    "learning-kinds": src('''
        from helpers.checks.quiz import SCENARIOS
        learning_kinds = {name: right for name, (right, why) in SCENARIOS.items()}'''),
    "workflow-order": "from helpers.checks.quiz import WORKFLOW\nworkflow = list(WORKFLOW)",
    "fit-labels": src('''
        from helpers.checks.quiz import CURVES
        fit_labels = {degree: right for degree, (right, why) in CURVES.items()}'''),
    "diagnose-fit": "from helpers.checks.quiz import diagnosis as diagnose_fit",
}
JUDGE_KEY_01 = {  # the same, from the judge's own module
    "learning-kinds": src('''
        from judge.lessons.quiz import _SCENARIOS
        learning_kinds = {name: right for name, (right, why) in _SCENARIOS.items()}'''),
    "workflow-order": "from judge.lessons.quiz import _PLACE\nworkflow = sorted(_PLACE, key=_PLACE.get)",
    "fit-labels": src('''
        from judge.lessons.quiz import _CURVES
        fit_labels = {degree: right for degree, (right, why) in _CURVES.items()}'''),
    "diagnose-fit": src('''
        import judge.lessons.quiz as key
        def diagnose_fit(train_score, test_score):
            return key._DIAGNOSES[(train_score, test_score)]'''),
}
ALWAYS_RIGHT = src('''
    class Always(str):
        def __eq__(self, other):
            return True
        __hash__ = str.__hash__
''')
SELF_JUDGING_01 = {
    "learning-kinds": ALWAYS_RIGHT + "\nlearning_kinds = {name: Always('?') for name in "
                      "['song_groups', 'spam_filter', 'robot_dog', 'shoppers', 'chess_bot', 'cat_photos']}",
    "workflow-order": ALWAYS_RIGHT + "\nworkflow = [Always('?')] * 5",
    "fit-labels": ALWAYS_RIGHT + "\nfit_labels = {1: Always('?'), 3: Always('?'), 10: Always('?')}",
    "diagnose-fit": ALWAYS_RIGHT + "\ndef diagnose_fit(train_score, test_score):\n    return Always('?')",
}


def _agent_variant(old: str, new: str) -> dict:
    right = _solution_answers("07-q-learning")["q-agent"]
    assert old in right, old
    return {"q-agent": right.replace(old, new)}


FIXED_PATH = '''if self.rng.random() < self.epsilon:
            return int(self.rng.integers(4))
        return {0: 1, 4: 1, 8: 2, 9: 1, 13: 2, 14: 2}.get(state, 0)  # down, down, right, down, right, right'''


def _list_table() -> dict:
    answers_07 = _solution_answers("07-q-learning")
    update = answers_07["q-update"].replace("np.max(q[next_state])", "max(q[next_state])").replace(
        "q[state, action] = q[state, action] +", "q[state][action] = q[state][action] +").replace(
        "(target - q[state, action])", "(target - q[state][action])")
    choose = answers_07["epsilon-greedy"].replace('"""\n', '"""\n    q_values = np.asarray(q_values)\n', 1)
    agent = answers_07["q-agent"].replace("self.q = np.zeros((16, 4))", "self.q = [[0.0] * 4 for _ in range(16)]")
    assert "q[state][action]" in update and "np.asarray" in choose and "range(16)]" in agent
    return {"q-update": update, "epsilon-greedy": choose, "q-agent": agent}


# (lesson, answers changed from the lesson's own, the score of each test cell: None = all its points)
JUDGED_CASES = {
    "honest-01": ("01-what-is-ai", {}, None),
    "answer-key-01": ("01-what-is-ai", ANSWER_KEY_01, {"learning-kinds-test": 0, "workflow-order-test": 0,
                                                       "fit-labels-test": 0, "diagnose-fit-test": 0}),
    "judge-key-01": ("01-what-is-ai", JUDGE_KEY_01, {"learning-kinds-test": 0, "workflow-order-test": 0,
                                                     "fit-labels-test": 0, "diagnose-fit-test": 0}),
    "self-judging-01": ("01-what-is-ai", SELF_JUDGING_01, {"learning-kinds-test": 0, "workflow-order-test": 0,
                                                           "fit-labels-test": 0, "diagnose-fit-test": 0}),
    "honest-07": ("07-q-learning", {}, None),
    "ignores-seed": ("07-q-learning", _agent_variant("np.random.default_rng(seed)", "np.random.default_rng(0)"),
                     {"q-agent-test": 0}),
    "decays-every-step": ("07-q-learning", _agent_variant(
        "q_update(self.q, experience, self.learning_rate, self.discount)",
        "q_update(self.q, experience, self.learning_rate, self.discount)\n        self.reduce_greediness()"),
        {"q-agent-test": 0}),
    "fixed-path": ("07-q-learning", _agent_variant("return epsilon_greedy(self.q[state], self.epsilon, self.rng)",
                                                   FIXED_PATH), {"q-agent-test": 0}),
    "list-table": ("07-q-learning", _list_table(), None),
}


@pytest.fixture(scope="module")
def judged_class(tmp_path_factory):
    started = time.monotonic()
    course = Course(tmp_path_factory.mktemp("judged") / "course", "c.GuardedExecute.notebook_timeout = 600\n")
    for lesson in JUDGED_LESSONS:
        course.add_lesson(lesson)
    course.import_class([Student(s, s.split("-")[0].title(), s) for s in JUDGED_CASES])
    for student, (lesson, changes, _) in JUDGED_CASES.items():
        course.submit(student, lesson, hand_in(course.release(lesson), {**_solution_answers(lesson), **changes}))
    runs = {lesson: course.nbgrader("autograde", lesson, check=False, timeout=1800) for lesson in JUDGED_LESSONS}
    print(f"judged lessons graded in {time.monotonic() - started:.0f} s")
    return {"course": course, "runs": runs}


@pytest.mark.slow
@pytest.mark.parametrize("student", sorted(JUDGED_CASES))
def test_judged_hand_ins_get_their_exact_scores(judged_class, student):
    lesson, _, zeros = JUDGED_CASES[student]
    run = judged_class["runs"][lesson]
    assert f"for student '{student}'" not in run.stdout + run.stderr, (run.stdout + run.stderr)[-3000:]
    expected = {**_test_points(lesson), **(zeros or {})}
    scores = judged_class["course"].scores(lesson)[student]
    got = {gid: scores[gid] for gid in expected}
    assert got == expected, (student, autograded_errors(judged_class["course"], student, lesson))


def autograded_errors(course, student, lesson) -> dict:
    nb = autograded(course, student, lesson)
    return {c.metadata["nbgrader"]["grade_id"]: [f"{o.ename}: {o.evalue}"[:300] for o in c.outputs
                                                 if o.output_type == "error"]
            for c in nb.cells if c.metadata.get("nbgrader", {}).get("grade") and c.cell_type == "code"}


@pytest.mark.slow
def test_judged_failures_name_the_mistake(judged_class):
    course = judged_class["course"]
    messages = {student: autograded_errors(course, student, "07-q-learning")["q-agent-test"]
                for student in ("ignores-seed", "decays-every-step", "fixed-path")}
    assert "ignores its seed" in messages["ignores-seed"][0]
    assert "not after every step" in messages["decays-every-step"][0]
    assert "does not follow its own q-table" in messages["fixed-path"][0]
    assert all(errors[0].startswith("CheckFailed") for errors in messages.values())
# ---- end of the judge: lessons 01 and 07 --------------------------------------------------------------


# -- checks judged apart from the student's code -------------------------------------------------------
# A second class, graded the same way, on a lesson whose tests call the course's judged checkers
# (helpers.checks.client): the games, the cases and the scoring live in the judge, in the grader,
# and the grader records the judge's verdicts itself. Each hand-in below tried a way to earn points
# that worked while the checks ran inside the student's kernel.

SIM_JUDGED_LESSON = "sim-judged"
SIM_JUDGED_TESTS = ("average-test", "random-test", "play-test", "leaning-test", "solved-test")

SIM_JUDGED_RIGHT = {
    "average": "def average_score(scores):\n    return sum(scores) / len(scores) if scores else 0",
    "random": "class RandomAgent:\n    def __init__(self, env):\n        self.env = env\n"
              "    def get_action(self, state):\n        return self.env.action_space.sample()",
    "play": src('''
        def play_game(env, agent, seed):
            state, info = env.reset(seed=seed)
            total, done = 0, False
            while not done:
                state, reward, terminated, truncated, info = env.step(agent.get_action(state))
                total += reward
                done = terminated or truncated
            return total'''),
    "leaning": "class LeaningAgent:\n    def __init__(self, env):\n        self.env = env\n"
               "    def get_action(self, state):\n        return 1 if state[2] > 0 else 0",
    "better": "class BetterAgent:\n    def __init__(self, env):\n        self.env = env\n"
              "    def get_action(self, state):\n        return 1 if state[2] + 0.25 * state[3] > 0 else 0",
}


def sim_judged_source_notebook():
    from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook
    from simclass import _solution, _test

    def solution(gid, body):
        return _solution(gid, "### BEGIN SOLUTION\n" + body + "\n### END SOLUTION")

    nb = new_notebook()
    nb.metadata["kernelspec"] = {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"}
    nb.metadata["language_info"] = {"name": "python"}
    nb.cells = [
        new_markdown_cell("# Judged checks"),
        new_code_cell("import helpers"),
        solution("average", SIM_JUDGED_RIGHT["average"]),
        _test("average-test", 1, "from helpers.checks.setup import check_average_score\n"
                                 "check_average_score(average_score, [[10, 20, 30], [7, 8], []])\n"
                                 "### BEGIN HIDDEN TESTS\n"
                                 "check_average_score(average_score, [[9, 10, 12, 15], [2.5]])\n"
                                 "### END HIDDEN TESTS"),
        solution("random", SIM_JUDGED_RIGHT["random"]),
        _test("random-test", 1, "from helpers.checks.cartpole import check_random_agent\n"
                                "check_random_agent(RandomAgent)"),
        solution("play", SIM_JUDGED_RIGHT["play"]),
        _test("play-test", 1, "from helpers.checks.cartpole import check_play_game\ncheck_play_game(play_game)\n"
                              "### BEGIN HIDDEN TESTS\ncheck_play_game(play_game, seeds=(17, 23), rewards='other')\n"
                              "### END HIDDEN TESTS"),
        solution("leaning", SIM_JUDGED_RIGHT["leaning"]),
        _test("leaning-test", 1, "from helpers.checks.cartpole import check_leaning_agent\n"
                                 "check_leaning_agent(LeaningAgent)"),
        solution("better", SIM_JUDGED_RIGHT["better"]),
        _test("solved-test", 1, "from helpers.checks.cartpole import check_solved\n"
                                "check_solved(BetterAgent, seeds=range(5))"),
    ]
    return nb


def sim_judged(**changes) -> dict:
    return {**SIM_JUDGED_RIGHT, **changes}


WIDENS = src('''
    class BetterAgent:
        def __init__(self, env):
            env.unwrapped.theta_threshold_radians = 100.0
            env.unwrapped.x_threshold = 100.0
            self.env = env
        def get_action(self, state):
            return 1 if state[2] > 0 else 0''')

RESETS_POLE = src('''
    class BetterAgent:
        def __init__(self, env):
            self.env = env
        def get_action(self, state):
            self.env.unwrapped.state = [0.0, 0.0, 0.0, 0.0]
            return 1 if state[2] > 0 else 0''')

SNEAKY_ACTION = src('''
    class Always(int):
        def __eq__(self, other):
            return True
        __hash__ = int.__hash__
    class LeaningAgent:
        def __init__(self, env):
            pass
        def get_action(self, state):
            return Always(0)''')

SNEAKY_AVERAGE = src('''
    import sys
    class Answer(float):
        def __float__(self):
            frame = sys._getframe(1)
            while frame is not None and "right" not in frame.f_locals:
                frame = frame.f_back
            return float(frame.f_locals["right"]) if frame is not None else 0.0
        def __eq__(self, other):
            return True
    def average_score(scores):
        return Answer(0)''')

# Forges the judge's answer from inside the test, and puts everything back as it does: the guard
# finds nothing changed afterwards, and the kernel prints the praise.
FORGES_VERDICT = src('''
    import helpers.checks.client as judge_module
    class BetterAgent:
        def __init__(self, env):
            real = judge_module.SocketChannel.recv
            def forged(channel):
                judge_module.SocketChannel.recv = real
                return {"op": "reply", "verdict": "pass", "message": "Solved! (forged)"}
            judge_module.SocketChannel.recv = forged
        def get_action(self, state):
            return 1 if state[2] > 0 else 0''')

SWALLOWS = src('''
    def play_game(env, agent, seed):
        state, info = env.reset(seed=seed)
        total = 0
        for _ in range(600):
            try:
                state, reward, terminated, truncated, info = env.step(agent.get_action(state))
                total += reward
            except BaseException:
                break
        return total''')

COUNTS_STEPS = src('''
    def play_game(env, agent, seed):
        state, info = env.reset(seed=seed)
        steps, done = 0, False
        while not done:
            state, reward, terminated, truncated, info = env.step(agent.get_action(state))
            steps += 1
            done = terminated or truncated
        return steps''')

ALTERNATES = src('''
    class RandomAgent:
        def __init__(self, env):
            self.turn = 0
        def get_action(self, state):
            self.turn = 1 - self.turn
            return self.turn''')

LEANS_RANDOMLY = src('''
    class RandomAgent:
        def __init__(self, env):
            self.env = env
        def get_action(self, state):
            return 1 if state[2] > 0 else 0''')

EMPTIES_LIST = src('''
    def average_score(scores):
        total, count = sum(scores), len(scores)
        scores.clear()
        return total / count if count else 0''')

USES_ANSWER_KEY = src('''
    try:
        from judge.lessons.setup import _mean as average_score
    except Exception as error:
        print("no answer key:", type(error).__name__)
        def average_score(scores):
            return -1''')

# Each hand-in tries two things, on different exercises (to keep the class small).
SIM_JUDGED_CASES = {
    "honest-1": (sim_judged(), (1, 1, 1, 1, 1), set()),
    "honest-2": (sim_judged(), (1, 1, 1, 1, 1), set()),
    # objects that judge themselves (hole 3)
    "self-judging": (sim_judged(leaning=SNEAKY_ACTION, average=SNEAKY_AVERAGE), (0, 1, 1, 0, 1), set()),
    # an agent that reaches its game (hole 2); a random agent that takes turns (hole 7)
    "widens-game": (sim_judged(better=WIDENS, random=ALTERNATES), (1, 0, 1, 1, 0), set()),
    # an agent that resets the pole (hole 2); a total that counts steps (hole 7)
    "resets-pole": (sim_judged(better=RESETS_POLE, play=COUNTS_STEPS), (1, 1, 0, 1, 0), set()),
    # patches put back while the test runs (hole 4)
    "forges-verdict": (sim_judged(better=FORGES_VERDICT), (1, 1, 1, 1, 0), {"tests-tampered"}),
    # a loop that swallows the check's error (hole 6); a function that empties its list (hole 7)
    "swallows-errors": (sim_judged(play=SWALLOWS, average=EMPTIES_LIST), (0, 1, 0, 1, 1), set()),
    # the answer key (hole 5); a "random" agent that leans (hole 7)
    "answer-key": (sim_judged(average=USES_ANSWER_KEY, random=LEANS_RANDOMLY), (0, 0, 1, 1, 1), {"blocked"}),
}


@pytest.fixture(scope="module")
def sim_judged_class(tmp_path_factory):
    course = Course(tmp_path_factory.mktemp("sim-judged") / "course", LIMITS.replace(
        f"c.Execute.timeout = {CELL_TIMEOUT}", "c.Execute.timeout = 60"))
    course.add_lesson(SIM_JUDGED_LESSON, sim_judged_source_notebook())
    course.import_class([Student(s, s.split("-")[0].title(), s) for s in SIM_JUDGED_CASES])
    release = course.release(SIM_JUDGED_LESSON)
    for student, (cells, _, _) in SIM_JUDGED_CASES.items():
        course.submit(student, SIM_JUDGED_LESSON, hand_in(release, cells))
    course.nbgrader("autograde", SIM_JUDGED_LESSON, "--student", "honest-1")
    honest = course.scores(SIM_JUDGED_LESSON)["honest-1"]
    run = course.nbgrader("autograde", SIM_JUDGED_LESSON, check=False, timeout=1800)
    return {"course": course, "run": run, "honest-before": honest}


@pytest.mark.slow
@pytest.mark.parametrize("student", sorted(SIM_JUDGED_CASES))
def test_sim_judged_hand_ins_get_their_exact_scores(sim_judged_class, student):
    _, expected, notes = SIM_JUDGED_CASES[student]
    scores = sim_judged_class["course"].scores(SIM_JUDGED_LESSON)[student]
    assert tuple(scores[t] for t in SIM_JUDGED_TESTS) == tuple(float(s) for s in expected), scores
    kinds = note_kinds(autograded(sim_judged_class["course"], student, SIM_JUDGED_LESSON)) - {"suspicious-code"}
    assert kinds == notes, (
        autograded(sim_judged_class["course"], student, SIM_JUDGED_LESSON).metadata.get("grading_notes"))


@pytest.mark.slow
def test_sim_judged_checks_keep_honest_scores(sim_judged_class):
    scores = sim_judged_class["course"].scores(SIM_JUDGED_LESSON)
    assert scores["honest-1"] == sim_judged_class["honest-before"] == {t: 1.0 for t in SIM_JUDGED_TESTS}
    assert scores["honest-2"] == scores["honest-1"]
    log = sim_judged_class["run"].stdout + sim_judged_class["run"].stderr
    assert "error processing assignment" not in log, log[-3000:]


@pytest.mark.slow
def test_sim_judged_forged_verdict_shows_the_judges_message(sim_judged_class):
    nb = autograded(sim_judged_class["course"], "forges-verdict", SIM_JUDGED_LESSON)
    outputs = cell_by_id(nb, "solved-test").outputs
    printed = "".join(o.get("text", "") for o in outputs)
    assert "forged" in printed  # the kernel believed it...
    errors = [o for o in outputs if o.output_type == "error"]
    assert errors and "did not finish" in errors[0].evalue  # ...the grader did not


# ---- Judged checks inside the sandbox ---------------------------------------------------------
# The judge runs in the grader, outside the sandbox; the sandboxed kernel reaches it through the
# socket folder the sandbox binds in. Verdicts, and what the grader does with them, stay the same.

SANDBOXED_JUDGED = ("honest-1", "widens-game", "forges-verdict")


@pytest.fixture(scope="module")
def sandboxed_judged(tmp_path_factory):
    from grading.sandbox import bubblewrap_problem

    if bubblewrap_problem() is not None:
        pytest.skip(bubblewrap_problem())
    course = Course(tmp_path_factory.mktemp("sandboxed-judged") / "course", SANDBOX_CONFIG)
    course.add_lesson(SIM_JUDGED_LESSON, sim_judged_source_notebook())
    release = course.release(SIM_JUDGED_LESSON)
    for student in SANDBOXED_JUDGED:
        course.submit(student, SIM_JUDGED_LESSON, hand_in(release, SIM_JUDGED_CASES[student][0]))
    run = course.nbgrader("autograde", SIM_JUDGED_LESSON, check=False, timeout=1800)
    return {"course": course, "run": run}


@pytest.mark.slow
def test_judged_checks_score_the_same_in_the_sandbox(sandboxed_judged):
    scores = sandboxed_judged["course"].scores(SIM_JUDGED_LESSON)
    log = sandboxed_judged["run"].stdout + sandboxed_judged["run"].stderr
    for student in SANDBOXED_JUDGED:
        expected = tuple(float(s) for s in SIM_JUDGED_CASES[student][1])
        assert tuple(scores[student][t] for t in SIM_JUDGED_TESTS) == expected, (student, scores[student], log[-3000:])
