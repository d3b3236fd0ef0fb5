"""The class report, on a gradebook and course folders built by hand (no kernels run here).

The made-up class has twelve students and two lessons, each with a source notebook in
``solutions/``, its release in ``notebooks/`` and a gradebook built with ``nbgrader.api``:

* ``l1`` (7 points, due 1 March): "Exercise 1: double a number" (test ``t1``, 2 points),
  "Exercise 2: why tests?" (written ``w``, 2 points), "Exercise 3: a better agent" (test ``t2``,
  3 points). Nine hand-ins; every exercise is passed by at least half of them, yet only four pass
  every one. Ivy hands in the release untouched; Jon hands in a PDF, Kim a Word file (left in the
  LMS download), Lea nothing; Zed, who is not in the gradebook, a PDF.
* ``l2`` (5 points, no due date): "Exercise 1: a better agent" with two tests (3 and 2 points).

The report's every sentence, count and table cell is read back from the page and compared with
the gradebook (read here with ``nbgrader.api``, not through the report's own code).
"""

from __future__ import annotations

import base64
import copy
import csv
import doctest
import re
import shutil
import statistics
from datetime import datetime
from html.parser import HTMLParser
from pathlib import Path

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook
from nbgrader.api import Gradebook, MissingEntry

import simclass  # noqa: F401 (puts nbgrader's `alembic` on PATH)
from grading import classdata, classreport
from grading.classdata import heading_text, load, passed
from grading.classreport import attention, main, most_failed, pass_rates, render, score_table, to_grade
from grading.lms_collect import show_time, teacher_zone
from grading.notes import add_note

REPO = Path(__file__).resolve().parents[1]
DUE = datetime(2025, 3, 1, 12, 0)
MADE = datetime(2025, 3, 3, 8, 0)
STUB = "# YOUR CODE HERE\nraise NotImplementedError()"
TEXT_STUB = "YOUR ANSWER HERE"


def _nb(grade_id=None, *, grade=False, solution=False, locked=False, points=None):
    meta = {"grade": grade, "solution": solution, "locked": locked, "grade_id": grade_id, "schema_version": 3}
    if points is not None:
        meta["points"] = points
    return {"nbgrader": meta} if grade_id else {}


def _code(source, **meta):
    return new_code_cell(source, metadata=_nb(**meta))


def _text(source, **meta):
    return new_markdown_cell(source, metadata=_nb(**meta))


def _answer(body):
    return f"    ### BEGIN SOLUTION\n{body}\n    ### END SOLUTION"


# The two lessons' source notebooks (cells with grade ids are the ones nbgrader keeps).
SOURCES = {
    "l1": [
        _text("# Lesson 1: A made-up lesson\n\n## What you will learn"),
        _text("### Exercise 1: double a number (2 points)", grade_id="ex1-instructions", locked=True),
        _code("def double(x):\n" + _answer("    return 2 * x"), grade_id="double", solution=True),
        _code("assert double(3) == 6\n### BEGIN HIDDEN TESTS\nassert double(-4) == -8\n### END HIDDEN TESTS",
              grade_id="t1", grade=True, locked=True, points=2),
        _text("### Exercise 2: why tests? (2 points, marked by your teacher)", grade_id="ex2-instructions",
              locked=True),
        _text("Tests find mistakes.", grade_id="w", grade=True, solution=True, points=2),
        _text("### Exercise 3: a **better** agent (3 points)", grade_id="ex3-instructions", locked=True),
        _code("class Agent:\n" + _answer("    pass"), grade_id="agent", solution=True),
        _code("assert Agent", grade_id="t2", grade=True, locked=True, points=3),
        _code("print('a demo of the agent')"),  # cell 10
    ],
    "l2": [
        _text("# Lesson 2: Another made-up lesson"),
        _text("## 1. Agents"),
        _text("### Exercise 1: a better agent (3 + 2 points)", grade_id="ex1-instructions", locked=True),
        _code("class Better:\n" + _answer("    pass"), grade_id="better", solution=True),
        _code("# first part (3 points)\nassert Better", grade_id="better-test", grade=True, locked=True, points=3),
        _text("## 2. Watch it play"),  # the exercise's second test comes after a section heading
        _code("print('a demo')"),
        _code("# second part (2 points)\nassert Better", grade_id="solved-test", grade=True, locked=True, points=2),
    ],
}
# What the report must call each graded cell.
TITLES = {
    "l1": {"t1": "Exercise 1: double a number", "w": "Exercise 2: why tests? (written)",
           "t2": "Exercise 3: a better agent"},
    "l2": {"better-test": "Exercise 1: a better agent, part 1 of 2",
           "solved-test": "Exercise 1: a better agent, part 2 of 2"},
}
LESSON_TITLES = {"l1": "Lesson 1: A made-up lesson", "l2": "Lesson 2: Another made-up lesson"}

# Scores per graded cell (None: the written answer is not graded yet), and what was handed in:
# "answers" (wrote something), "untouched" (the release as given out).
STUDENTS = ["amy", "bob", "cat", "dan", "eve", "fay", "gus", "hal", "ivy", "jon", "kim", "lea"]
PLAN = {
    "l1": {
        "amy": ({"t1": 2, "w": 2, "t2": 3}, "answers"),
        "bob": ({"t1": 2, "w": 1, "t2": 3}, "answers"),   # late
        "cat": ({"t1": 0, "w": 0, "t2": 0}, "answers"),   # wrong answers: 0 points, but not untouched
        "dan": ({"t1": 2, "w": None, "t2": 3}, "answers"),
        "eve": ({"t1": 2, "w": 2, "t2": 0}, "answers"),
        "fay": ({"t1": 0, "w": 2, "t2": 3}, "answers"),
        "gus": ({"t1": 2, "w": 0, "t2": 3}, "answers"),
        "hal": ({"t1": 2, "w": 2, "t2": 3}, "answers"),
        "ivy": ({"t1": 0, "w": 0, "t2": 0}, "untouched"),  # nbgrader scores an unchanged written answer 0
    },
    "l2": {
        "amy": ({"better-test": 3, "solved-test": 2}, "answers"),
        "bob": ({"better-test": 3, "solved-test": 0}, "answers"),
        "cat": ({"better-test": 0, "solved-test": 0}, "answers"),
        "hal": ({"better-test": 0, "solved-test": 0}, "untouched"),
    },
}
LATE = {("l1", "bob"): datetime(2025, 3, 2, 14, 30)}
PDF, DOCX, RENAMED = ("l1", "jon"), ("l1", "kim"), ("l2", "dan")
NOTES = {
    ("l1", "cat"): [("kernel-died", "the kernel stopped", "cell 10"),
                    ("cells-restored", "cells were missing (graded ones are put back, exercises stay empty): "
                                       "double, t1", None)],
    ("l1", "dan"): [("tests-tampered", "helpers.checks.check was replaced", "t2")],
}
FRANK = "INTRO-l1/Frank Nobody_99_assignsubmission_file/l1.ipynb"
KIM_FILE = "INTRO-l1/Kim Example_4011_assignsubmission_file/l1.docx"

# Who needs attention, and the exact words of each reason.
ATTENTION = {
    ("l1", "bob"): [("late", "1 d 2 h 30 min after the due date")],
    ("l1", "cat"): [("kernel died", "cell 10, under “Exercise 3: a better agent”: the kernel stopped"),
                    ("cells lost or moved (put back)", "cells were missing (graded ones are put back, exercises "
                     "stay empty): “Exercise 1: double a number (the answer)”, “Exercise 1: double a number "
                     "(the test)”")],
    ("l1", "dan"): [("tests tampered with", "“Exercise 3: a better agent (the test)”: helpers.checks.check was "
                     "replaced")],
    ("l1", "ivy"): [("handed in the lesson untouched", "every answer is as it was given out, so it scored 0 of 7: "
                     "perhaps the student uploaded the file they downloaded, not the one they worked in")],
    ("l1", "jon"): [("handed in a file that is not a notebook",
                     "l1.pdf instead of l1.ipynb: ask for the notebook file")],
    ("l1", "kim"): [("handed in a file that is not a notebook", "sent l1.docx (in the LMS download, not collected) "
                     "instead of l1.ipynb: ask for the notebook file")],
    ("l1", "lea"): [("missing notebook", "nothing handed in")],
    ("l1", "zed"): [("handed in a file that is not a notebook",
                     "l1.pdf instead of l1.ipynb: ask for the notebook file")],
    ("l2", "dan"): [("missing notebook", "no l2.ipynb; found l2 (1).ipynb (rename it to l2.ipynb and grade again)")],
    ("l2", "hal"): [("handed in the lesson untouched", "every answer is as it was given out, so it scored 0 of 5: "
                     "perhaps the student uploaded the file they downloaded, not the one they worked in")],
} | {("l2", s): [("missing notebook", "nothing handed in")] for s in ("eve", "fay", "gus", "ivy", "jon", "kim", "lea")}


def release(cells):
    """What students get: answers replaced by stubs, hidden tests gone (as nbgrader makes it)."""
    out = []
    for cell in copy.deepcopy(cells):
        if cell.metadata.get("nbgrader", {}).get("solution"):
            if cell.cell_type == "markdown":
                cell.source = TEXT_STUB
            else:
                cell.source = re.sub(r"^( *)### BEGIN SOLUTION.*?### END SOLUTION",
                                     lambda m: "\n".join(m[1] + line for line in STUB.split("\n")),
                                     cell.source, flags=re.S | re.M)
        cell.source = re.sub(r"\n?### BEGIN HIDDEN TESTS.*?### END HIDDEN TESTS", "", cell.source, flags=re.S)
        out.append(cell)
    return out


def handed_in(cells, how):
    """A student's notebook: the release, with every answer written in unless untouched."""
    nb = new_notebook(cells=copy.deepcopy(release(cells)))
    if how == "answers":
        for cell in nb.cells:
            if cell.metadata.get("nbgrader", {}).get("solution"):
                cell.source = "my answer" if cell.cell_type == "markdown" else "x = 1  # my attempt"
    return nb


def build_course(root: Path) -> Path:
    """A course folder with nbgrader_config.py, both lessons, a gradebook and the folders grading makes."""
    root.mkdir(parents=True, exist_ok=True)
    shutil.copy2(REPO / "nbgrader_config.py", root / "nbgrader_config.py")
    for lesson, cells in SOURCES.items():
        for folder, nb_cells in (("solutions", cells), ("notebooks", release(cells))):
            (root / folder / lesson).mkdir(parents=True)
            nbformat.write(new_notebook(cells=nb_cells), str(root / folder / lesson / f"{lesson}.ipynb"))
    with Gradebook(f"sqlite:///{root / 'gradebook.db'}") as gb:
        for sid in STUDENTS:
            gb.add_student(sid, first_name=sid.title(), last_name="Example")
        for lesson, cells in SOURCES.items():
            gb.add_assignment(lesson, duedate=DUE if lesson == "l1" else None)
            gb.add_notebook(lesson, lesson)
            add_cells(gb, lesson, cells)
            add_submissions(gb, lesson)
    write_submissions(root)
    write_odd_hand_ins(root)
    return root


def add_cells(gb, lesson, cells):
    """The lesson's graded, source and solution cells in the gradebook."""
    for cell, given in zip(cells, release(cells)):  # what SaveCells keeps: the release's answers
        meta = cell.metadata.get("nbgrader", {})
        if not meta:
            continue
        name = meta["grade_id"]
        if meta.get("grade"):
            gb.add_grade_cell(name, lesson, lesson, max_score=meta["points"], cell_type=cell.cell_type)
        gb.add_source_cell(name, lesson, lesson, cell_type=cell.cell_type, checksum="x",
                           locked=meta.get("locked", False),
                           source=given.source if meta.get("solution") else cell.source)
        if meta.get("solution"):
            gb.add_solution_cell(name, lesson, lesson)


def add_submissions(gb, lesson):
    """Each planned student's submission of the lesson, with its scores."""
    for sid, (scores, how) in PLAN[lesson].items():
        gb.add_submission(lesson, sid, timestamp=LATE.get((lesson, sid), datetime(2025, 3, 1, 9, 0)))
        for name, score in scores.items():
            grade = gb.find_grade(name, lesson, lesson, sid)
            if name == "w" and how == "answers":
                if score is not None:
                    grade.manual_score, grade.needs_manual_grade = float(score), False
                else:
                    grade.needs_manual_grade = True
            else:
                grade.auto_score, grade.needs_manual_grade = float(score), False
        gb.db.commit()


def write_submissions(root: Path):
    """The planned students' notebooks, as submitted and as autograded (with their notes)."""
    for lesson, plan in PLAN.items():
        for sid, (_, how) in plan.items():
            nb = handed_in(SOURCES[lesson], how)
            folder = root / "submitted" / sid / lesson
            folder.mkdir(parents=True)
            nbformat.write(nb, str(folder / f"{lesson}.ipynb"))
            (folder / "timestamp.txt").write_text("2025-03-01 09:00:00 UTC")
            for kind, detail, cell in NOTES.get((lesson, sid), []):
                add_note(nb, kind, detail, cell=cell)
            (root / "autograded" / sid / lesson).mkdir(parents=True)
            nbformat.write(nb, str(root / "autograded" / sid / lesson / f"{lesson}.ipynb"))


def write_odd_hand_ins(root: Path):
    """What grading cannot import: PDFs, a renamed notebook, and the LMS collect report's problems."""
    pdf = root / "submitted" / "jon" / "l1"
    pdf.mkdir(parents=True)
    (pdf / "l1.pdf").write_bytes(b"%PDF-1.4 printed from the browser")
    (pdf / "timestamp.txt").write_text("2025-03-01 09:00:00 UTC")
    stranger = root / "submitted" / "zed" / "l1"  # never imported, and a PDF never makes a submission
    stranger.mkdir(parents=True)
    (stranger / "l1.pdf").write_bytes(b"%PDF-1.4")
    renamed = root / "submitted" / "dan" / "l2"
    renamed.mkdir(parents=True)
    nbformat.write(handed_in(SOURCES["l2"], "answers"), str(renamed / "l2 (1).ipynb"))
    report = root / "downloaded" / "l1" / "collect-report.csv"
    report.parent.mkdir(parents=True)
    with open(report, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(["file", "student", "collected_as", "problem"])
        writer.writerow([FRANK, "", "", 'no student called "Frank Nobody" in the gradebook'])
        writer.writerow([KIM_FILE, "kim", "", "not a notebook (only .ipynb files are collected)"])
        writer.writerow(["INTRO-l1/Amy Example_4001_assignsubmission_file/l1.ipynb", "amy", "l1.ipynb", ""])


pytestmark = pytest.mark.filterwarnings("ignore::sqlalchemy.exc.SAWarning")  # nbgrader's add_submission


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    return build_course(tmp_path_factory.mktemp("report") / "course")


@pytest.fixture
def course(built, tmp_path):
    """A fresh copy of the made-up course for each test."""
    return Path(shutil.copytree(built, tmp_path / "course"))


# -- the truth, read from the gradebook with nbgrader.api ---------------------------------------------

def gradebook_truth(course: Path, lessons=None) -> dict:
    """Every number the report may show, straight from the gradebook."""
    truth = {"students": {}, "lessons": {}}
    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gb:
        truth["students"] = {s.id: f"{s.first_name} {s.last_name}" for s in gb.students}
        for assignment in sorted(gb.assignments, key=lambda a: a.name):
            if lessons and assignment.name not in lessons:
                continue
            [notebook] = assignment.notebooks
            cells = {c.name: (float(c.max_score), c.cell_type == "markdown") for c in notebook.grade_cells}
            hand_ins = {}
            for sid in truth["students"]:
                try:
                    submission = gb.find_submission(assignment.name, sid)
                except MissingEntry:
                    continue
                [graded] = submission.notebooks
                hand_ins[sid] = {g.name: (None if g.auto_score is None and g.manual_score is None else
                                          float(g.manual_score if g.manual_score is not None else g.auto_score))
                                 for g in graded.grades}
            truth["lessons"][assignment.name] = {"cells": cells, "hand_ins": hand_ins, "due": assignment.duedate,
                                                 "max": sum(p for p, _ in cells.values())}
    return truth


def _passes(score, points, written):
    return None if score is None else score >= (points / 2 if written else points)


def exercise_results(lesson_truth) -> dict[str, tuple[int, int]]:
    """grade id -> (passed, graded)."""
    out = {}
    for name, (points, written) in lesson_truth["cells"].items():
        results = [_passes(scores[name], points, written) for scores in lesson_truth["hand_ins"].values()]
        results = [r for r in results if r is not None]
        out[name] = (sum(results), len(results))
    return out


# -- reading the page back ---------------------------------------------------------------------------------

class Page(HTMLParser):
    """The page's paragraphs (with the section they are in), headings, list items and tables.

    A table cell's text keeps a line break for each <br> and list item in it.
    """

    def __init__(self, text):
        super().__init__()
        self.paragraphs, self.headings, self.items, self.tables = [], {}, [], {}
        self._section, self._text, self._in, self._table, self._row = None, [], None, None, None
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "h2":
            self._section = attrs.get("id")
        if tag == "table":
            self._table = attrs.get("id")
            self.tables[self._table] = []
        elif tag == "tr":
            self._row = []
        elif tag in ("br", "li") and self._in in ("td", "th"):
            self._text.append("\n")
        elif tag in ("p", "h2", "li", "td", "th"):
            self._in, self._text = tag, []

    def handle_endtag(self, tag):
        if tag == self._in:
            text = re.sub(r" *\n+ *", "\n", "".join(self._text)).strip()
            if tag == "p":
                self.paragraphs.append((self._section, text))
            elif tag == "h2":
                self.headings[self._section] = text
            elif tag == "li":
                self.items.append((self._section, text))
            else:
                self._row.append(text)
            self._in = None
        elif tag == "tr":
            self.tables[self._table].append(self._row)
            self._row = None
        elif tag == "table":
            self._table = None

    def handle_data(self, data):
        if self._in:
            self._text.append(data)


def sentences(text):
    return [s for s in re.split(r"(?<=[.:])\s+(?=[A-Z0-9])", text) if s]


def check_every_claim(page_text: str, course: Path, lessons=None) -> Page:
    """Compare every sentence, count and table cell of the page with the gradebook."""
    truth = gradebook_truth(course, lessons)
    page = Page(page_text)
    shown = list(truth["lessons"])
    expected_attention = {k: v for k, v in ATTENTION.items() if k[0] in shown}
    results = {lesson: exercise_results(t) for lesson, t in truth["lessons"].items()}
    rates = [(lesson, name, p / n) for lesson, r in results.items() for name, (p, n) in r.items() if n]
    failing = sorted((r for r in rates if r[2] < 0.5), key=lambda r: (r[2], r[0], r[1]))
    lowest = sorted(rates, key=lambda r: (r[2], r[0], r[1]))[:3]
    check_paragraphs(page, course, truth, expected_attention, rates, failing)
    check_attention_table(page, truth, expected_attention)
    check_exercise_tables(page, truth, results, failing or lowest)
    check_scores_table(page, truth)
    return page


FIXED_SENTENCES = (
    "The lowest pass rates:", "The same table is in the CSV file beside this page.",
    "An empty score: not handed in (the total counts it as 0).",
    "An exercise is passed with all its points, a written answer with at least half of them.",
    "Scores are those in the gradebook now, written answers included once graded.",
)


def check_paragraphs(page, course, truth, expected_attention, rates, failing):
    """Every sentence of every paragraph is one the report is allowed to say, and true."""
    checked = 0
    for section, text in page.paragraphs:
        lesson = section[len("lesson-"):] if section and section.startswith("lesson-") else None
        for s in sentences(text):
            known = (check_course_sentence(s, truth, expected_attention, rates, failing)
                     or check_lesson_sentence(s, truth, lesson, page, section, course))
            if not known:
                assert s in FIXED_SENTENCES, f"a sentence the test does not know, so cannot check: {s!r}"
            checked += 1
    assert checked >= 8


def check_course_sentence(s, truth, expected_attention, rates, failing) -> bool:
    """Check a sentence about the whole course; False if it is not one of those."""
    shown = list(truth["lessons"])
    if m := re.fullmatch(r"(\d+) students?, (\d+) lessons?\.", s):
        assert (int(m[1]), int(m[2])) == (len(truth["students"]), len(shown)), s
    elif m := re.fullmatch(r"Made (\d{4}-\d\d-\d\d \d\d:\d\d) from the gradebook\.", s):
        assert m[1] == f"{MADE:%Y-%m-%d %H:%M}", s
    elif m := re.fullmatch(r"(\d+) hand-ins? needs? a look, the most serious first\.", s):
        assert int(m[1]) == len(expected_attention) > 0, s
    elif s == "None: every student handed in on time and every notebook ran normally.":
        assert not expected_attention
    elif m := re.fullmatch(r"(\d+) exercises? (?:was|were) passed by fewer than half of the students "
                           r"graded on (?:it|them):", s):
        assert int(m[1]) == len(failing) > 0, s
    elif s == "None: every exercise was passed by at least half of the students graded on it.":
        assert rates and not failing, s
    elif s == "No exercise has been graded yet.":
        assert not rates
    else:
        return False
    return True


def check_lesson_sentence(s, truth, lesson, page, section, course) -> bool:
    """Check a sentence about one lesson; False if it is not one of those."""
    t = truth["lessons"].get(lesson)
    if m := re.fullmatch(r"(\d+) of (\d+) students? handed in(?:; average ([\d.]+) and median ([\d.]+) "
                         r"out of ([\d.]+))?\.", s):
        check_hand_ins_sentence(m, s, t, truth)
    elif m := re.fullmatch(r"Due (\w+day \d+ \w+ \d{4}, \d\d:\d\d .+)\.", s):
        assert m[1] == show_time(t["due"], *teacher_zone("")), s  # the test course sets no zone
    elif m := re.fullmatch(r"(\d+) of the (\d+) who handed in passed every exercise( graded so far)?\.", s):
        everything = sum(all(_passes(scores[g], p, w) is not False for g, (p, w) in t["cells"].items())
                         for scores in t["hand_ins"].values())
        pending = sum(v is None for scores in t["hand_ins"].values() for v in scores.values())
        assert (int(m[1]), int(m[2]), bool(m[3])) == (everything, len(t["hand_ins"]), pending > 0), s
    elif m := re.fullmatch(r"(\d+) written answers? (?:is|are) still to grade in the formgrader\.", s):
        pending = sum(v is None for scores in t["hand_ins"].values() for v in scores.values())
        assert int(m[1]) == pending > 0, s
    elif m := re.fullmatch(r"Files in the LMS download that were not collected "
                           r"\(downloaded/(\S+)/collect-report\.csv\):", s):
        listed = [text for sec, text in page.items if sec == section]
        with open(course / "downloaded" / m[1] / "collect-report.csv", encoding="utf-8") as f:
            rows = [r for r in csv.DictReader(f) if not r["collected_as"]]
        assert m[1] == lesson and listed == [f"{r['file']}: {r['problem']}" for r in rows], s
    else:
        return False
    return True


def check_hand_ins_sentence(m, s, t, truth):
    """How many handed in, and their average, median and maximum score."""
    totals = [sum(v or 0 for v in scores.values()) for scores in t["hand_ins"].values()]
    assert (int(m[1]), int(m[2])) == (len(t["hand_ins"]), len(truth["students"])), s
    if totals:
        assert float(m[3]) == pytest.approx(statistics.mean(totals), abs=0.05), s
        assert float(m[4]) == pytest.approx(statistics.median(totals)), s
        assert float(m[5]) == t["max"], s
    else:
        assert m[3] is None


def check_attention_table(page, truth, expected_attention):
    """Who needs attention, and why, in the report's words."""
    rows = page.tables.get("attention-table", [[]])[1:]
    got = {}
    for who, lesson, reasons in rows:
        name, sid = who.split("\n")
        assert name == truth["students"].get(sid, "not in the gradebook")
        got[(lesson, sid)] = reasons
    assert set(got) == set(expected_attention)
    for key, reasons in expected_attention.items():
        assert got[key] == "\n".join(f"{label}: {detail}" for label, detail in reasons), (key, got[key])


def check_exercise_tables(page, truth, results, most_failed):
    """Each lesson's heading and exercises, by name, with points and how many passed."""
    for lesson, t in truth["lessons"].items():
        assert page.headings[f"lesson-{lesson}"] == f"{LESSON_TITLES[lesson]} ({lesson})"
        table = page.tables[f"exercises-{lesson}"]
        assert table[0] == ["Exercise", "Points", "Passed"]
        want = []
        for name, (points, _) in t["cells"].items():
            p, n = results[lesson][name]
            want.append([TITLES[lesson][name], f"{points:g}", f"{p} of {n} ({100 * p / n:.0f}%)"])
        assert sorted(table[1:]) == sorted(want)
    shown_failed = [(lesson, TITLES[lesson][name]) for lesson, name, _ in most_failed]
    failed_rows = page.tables["most-failed-table"][1:]
    assert [(r[0], r[1]) for r in failed_rows] == shown_failed
    for lesson, label, points, cell in failed_rows:
        assert [label, points, cell] in page.tables[f"exercises-{lesson}"]


def check_scores_table(page, truth):
    """Every student's score per lesson."""
    shown = list(truth["lessons"])
    scores = page.tables["scores-table"]
    header = ["student id", "name"] + [f"{lesson} {c}" for lesson in shown for c in ("score", "max")] \
        + ["total", "total max"]
    assert scores[0] == header
    assert [r[0] for r in scores[1:]] == sorted(truth["students"])
    most = sum(t["max"] for t in truth["lessons"].values())
    for row in scores[1:]:
        sid, name, *cells, total, top = row
        assert name == truth["students"][sid]
        want_total = 0.0
        for k, lesson in enumerate(shown):
            want_total += check_lesson_score(sid, lesson, truth["lessons"][lesson], cells[2 * k], cells[2 * k + 1])
        assert float(total) == pytest.approx(want_total) and float(top) == most


def check_lesson_score(sid, lesson, t, score, most) -> float:
    """One student's score and maximum for one lesson; gives the score (0 if not handed in)."""
    assert float(most) == t["max"]
    if sid not in t["hand_ins"]:
        assert score == "", (sid, lesson)
        return 0.0
    want = sum(v or 0 for v in t["hand_ins"][sid].values())
    assert float(score) == pytest.approx(want), (sid, lesson)
    return want


# -- the tests ---------------------------------------------------------------------------------------------

def test_doctests():
    assert doctest.testmod(classreport).failed == 0


def test_passing_means_all_points_or_half_of_a_written_answer():
    assert passed(3, 3, manual=False) and not passed(2.9, 3, manual=False)
    assert passed(1, 2, manual=True) and not passed(0.5, 2, manual=True)
    assert passed(None, 2, manual=True) is None


def test_headings_name_exercises_without_their_points():
    assert heading_text("### Exercise 2: a better agent (3 + 2 points)") == "Exercise 2: a better agent"
    assert heading_text("### Exercise 2: why hidden tests? (1 point, marked by your teacher)") == \
        "Exercise 2: why hidden tests?"
    assert heading_text("## 3. Looking ahead") == "3. Looking ahead"
    assert heading_text("#hashtag") is None and heading_text("    # code, not a heading") is None


def test_every_graded_cell_of_every_lesson_has_an_exercise_heading(lesson):
    cells = [classdata._cell(c) for c in nbformat.read(str(REPO / "solutions" / lesson / f"{lesson}.ipynb"),
                                                       as_version=4).cells]
    titles = classdata._titles(cells)
    graded = [c.grade_id for c in cells if c.graded]
    assert graded and all(titles.get(g, "").startswith("Exercise ") for g in graded), \
        {g: titles.get(g) for g in graded}
    assert len({titles[g] for g in graded}) == len(graded)  # two tests of one exercise are told apart


def test_every_sentence_and_number_agrees_with_the_gradebook(course):
    page = check_every_claim(render(load(course), generated=MADE), course)
    text = " ".join(t for _, t in page.paragraphs)
    assert "4 of the 9 who handed in passed every exercise graded so far." in text  # not "most students"
    assert "1 written answer is still to grade in the formgrader." in text
    assert "1 exercise was passed by fewer than half of the students graded on it:" in text
    assert page.tables["most-failed-table"][1:] == [["l2", "Exercise 1: a better agent, part 2 of 2", "2",
                                                     "1 of 4 (25%)"]]


def test_when_every_exercise_is_passed_by_half_the_page_says_so_and_gives_the_lowest(course):
    page = check_every_claim(render(load(course, ["l1"]), generated=MADE), course, ["l1"])
    text = " ".join(t for _, t in page.paragraphs)
    assert "None: every exercise was passed by at least half of the students graded on it." in text
    assert [r[1:] for r in page.tables["most-failed-table"][1:]] == [
        ["Exercise 2: why tests? (written)", "2", "5 of 8 (62%)"], ["Exercise 1: double a number", "2", "6 of 9 (67%)"],
        ["Exercise 3: a better agent", "3", "6 of 9 (67%)"]]


def test_a_class_with_nobody_to_look_at_says_none(course):
    data = load(course, ["l2"])
    data.students = [("amy", "Amy Example")]
    data.lessons[0].hand_ins = [h for h in data.lessons[0].hand_ins if h.student == "amy"]
    page = Page(render(data, generated=MADE))
    assert ("attention", "None: every student handed in on time and every notebook ran normally.") in page.paragraphs
    assert "attention-table" not in page.tables


def test_scores_pass_rates_and_what_is_left_to_grade(course):
    data = load(course)
    l1, l2 = data.lessons
    assert (l1.max_score, l2.max_score) == (7, 5)
    totals = {h.student: h.total for h in l1.hand_ins if h.handed_in}
    assert totals == {"amy": 7, "bob": 6, "cat": 0, "dan": 5, "eve": 4, "fay": 5, "gus": 5, "hal": 7, "ivy": 0}
    rates = {ex.grade_id: (rate, n) for ex, rate, n in pass_rates(l1)}
    assert rates == {"t1": (6 / 9, 9), "w": (5 / 8, 8), "t2": (6 / 9, 9)}  # dan's answer is not graded yet
    assert to_grade(l1) == 1 and to_grade(l2) == 0
    [(name, exercise, rate, n)] = most_failed(data)
    assert (name, exercise.grade_id, rate, n) == ("l2", "solved-test", 0.25, 4)
    assert [e.label for e in l2.exercises] == ["Exercise 1: a better agent, part 1 of 2",
                                               "Exercise 1: a better agent, part 2 of 2"]


def test_who_needs_attention_and_why(course):
    rows = {(h.lesson, h.student): [(classdata.REASONS[k], d) for k, d in h.reasons] for h in attention(load(course))}
    assert rows == ATTENTION
    # the most serious first: nothing handed in, then a file that is not a notebook, ..., late last
    order = [(h.lesson, h.student) for h in attention(load(course))]
    assert order.index(("l1", "lea")) < order.index(("l1", "jon")) < order.index(("l1", "ivy")) \
        < order.index(("l1", "cat")) < order.index(("l1", "bob"))


def test_a_hand_in_with_one_answer_written_is_not_untouched(course):
    path = course / "submitted" / "ivy" / "l1" / "l1.ipynb"
    nb = nbformat.read(str(path), as_version=4)
    answer = next(c for c in nb.cells if c.metadata.get("nbgrader", {}).get("grade_id") == "agent")
    answer.source = "class Agent:\n    pass"
    nbformat.write(nb, str(path))
    assert ("l1", "ivy") not in {(h.lesson, h.student) for h in attention(load(course))}


def test_names_and_untouched_hand_ins_come_from_the_gradebook_without_the_lesson_files(course):
    shutil.rmtree(course / "solutions")
    shutil.rmtree(course / "notebooks")
    data = load(course)
    assert [e.label for e in data.lessons[0].exercises] == list(TITLES["l1"].values())  # the instructions are locked
    assert [e.label for e in data.lessons[1].exercises] == list(TITLES["l2"].values())
    rows = {(h.lesson, h.student): [k for k, _ in h.reasons] for h in attention(data)}
    assert rows[("l1", "ivy")] == ["untouched"] and rows[("l2", "hal")] == ["untouched"]
    assert data.lessons[0].title == ""  # a plain heading is not kept in the gradebook
    assert Page(render(data, generated=MADE)).headings["lesson-l1"] == "l1"


def test_broken_and_renamed_hand_ins(course):
    (course / "submitted" / "amy" / "l1" / "l1.ipynb").write_bytes(b"{not json")
    shutil.rmtree(course / "autograded" / "amy")
    (course / "submitted" / "cat" / "l1" / "l1.ipynb").rename(course / "submitted" / "cat" / "l1" / "l1 (2).ipynb")
    (course / "submitted" / "eve" / "l1" / "l1.ipynb").unlink()
    rows = {(h.lesson, h.student): h.reasons for h in attention(load(course))}
    assert rows[("l1", "amy")] == [("unreadable", "l1.ipynb is not a notebook (NotJSONError); ask for it again")]
    assert rows[("l1", "cat")][0] == ("missing", "no l1.ipynb; found l1 (2).ipynb (rename it to l1.ipynb and "
                                                 "grade again)")
    assert rows[("l1", "eve")] == [("missing", "no l1.ipynb (the folder is empty)")]


def test_the_page_has_both_charts_of_each_lesson(course):
    page = render(load(course), generated=MADE)
    images = re.findall(r"src='data:image/png;base64,([A-Za-z0-9+/=]+)'", page)
    assert len(images) == 4 and all(base64.b64decode(i)[:8] == b"\x89PNG\r\n\x1a\n" for i in images)
    assert page.index(">Lea Example<") < page.index(">Jon Example<") < page.index(">Bob Example<")


def test_an_unknown_lesson_is_a_clear_error(course):
    with pytest.raises(SystemExit, match="no lesson called nope.*It has: l1, l2"):
        load(course, ["nope"])


def test_the_command_writes_the_page_and_the_same_table_as_csv(course, capsys, monkeypatch):
    monkeypatch.chdir(course)
    assert main([]) == 0
    out = capsys.readouterr().out
    assert "reports/class-report.html and class-report.csv" in out and "17 hand-ins that need your attention" in out
    page = (course / "reports" / "class-report.html").read_text(encoding="utf-8")
    assert page.startswith("<!DOCTYPE html>")
    with open(course / "reports" / "class-report.csv", newline="", encoding="utf-8-sig") as f:
        table = list(csv.reader(f))
    assert table == Page(page).tables["scores-table"] == score_table(load(course))
    assert table[1] == ["amy", "Amy Example", "7", "7", "5", "5", "12", "12"]
    assert table[4] == ["dan", "Dan Example", "5", "7", "", "5", "5", "12"]
    check_every_claim(page.replace(re.search(r"Made [\d-]+ [\d:]+", page)[0], f"Made {MADE:%Y-%m-%d %H:%M}"), course)
    assert main(["--output", "week1.html", "l1"]) == 0
    assert (course / "week1.html").exists()
    with open(course / "week1.csv", newline="", encoding="utf-8-sig") as f:
        assert next(csv.reader(f)) == ["student id", "name", "l1 score", "l1 max", "total", "total max"]


def test_the_command_outside_a_course_says_where_to_run_it(tmp_path, capsys):
    assert main(["--course", str(tmp_path)]) == 2
    assert "run this in the course folder" in capsys.readouterr().err


def test_the_page_cannot_be_written_over_the_csv(course, capsys):
    assert main(["--course", str(course), "--output", "report.csv"]) == 2
    assert "the CSV file is written beside it" in capsys.readouterr().err


def test_every_kind_of_grading_note_has_a_reason_in_the_report():
    from grading.notes import NOTE_KINDS

    assert set(NOTE_KINDS) <= set(classdata.REASONS)


def test_a_test_that_showed_a_value_is_named_in_plain_words(course):
    from grading.score import DISPLAYED_VALUE

    path = course / "autograded" / "amy" / "l1" / "l1.ipynb"
    nb = nbformat.read(str(path), as_version=4)
    add_note(nb, "displayed-value", DISPLAYED_VALUE, cell="t1")
    nbformat.write(nb, str(path))
    amy = next(h for h in attention(load(course)) if h.student == "amy")
    assert amy.reasons == [("displayed-value", "“Exercise 1: double a number (the test)”: " + DISPLAYED_VALUE)]
    page = render(load(course), generated=MADE)
    assert ("<span class='reason'>a test showed a value</span>: “Exercise 1: double a number (the test)”: "
            "a test cell displayed a value; it was ignored and the test was scored by its check") in page
