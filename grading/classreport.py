"""The class report: one HTML page, with its charts inside, about how a class did.

Run it from the course folder (where ``nbgrader_config.py`` is) after ``nbgrader autograde``::

    python -m grading.classreport                      # every lesson in the gradebook
    python -m grading.classreport 02-cartpole-random   # only this lesson
    python -m grading.classreport --output reports/week-3.html

It writes ``reports/class-report.html`` (open it in any browser, mail it, print it) with

* the students whose hand-ins need you, and why: missing notebook, a file that is not a notebook
  (a PDF), the lesson handed in untouched, late, timed out, kernel died, tests tampered with,
  could not be read, ... (from the gradebook, the ``submitted/`` folders and the notes the
  autograder writes into each autograded notebook, see :mod:`grading.notes`);
* the exercises fewer than half of the students passed;
* for each lesson, how many handed in and passed every exercise, the spread of scores and how
  many students passed each exercise;
* every student's score in every lesson, a table that is also written beside the page as
  ``reports/class-report.csv`` (columns: student id, name, each lesson's score and max, total).

Exercises are called by the heading above them in the lesson (``Exercise 2: a better agent``),
read from ``solutions/<lesson>/<lesson>.ipynb``, else from the release in ``notebooks/``, else
from the gradebook. An exercise counts as passed with all its points (autograded tests are all
or nothing) or, for a written answer, with at least half of them; written answers not graded yet
are left out. Grade them in the formgrader and run the report again for the final numbers.

>>> passed(2.0, 2.0, manual=False), passed(1.0, 2.0, manual=True), passed(None, 2.0, manual=True)
(True, True, None)
>>> heading_text("### Exercise 2: a better agent (3 + 2 points)")
'Exercise 2: a better agent'
"""

from __future__ import annotations

import argparse
import base64
import csv
import glob
import html
import io
import re
import statistics
import sys
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

import nbformat
from matplotlib.figure import Figure

from grading.notes import NOTE_KINDS, notes_of
from grading.lms_collect import show_time, teacher_zone

# How the reasons a hand-in needs attention are called in the report, most serious first.
REASONS = {
    "missing": "missing notebook",
    "not-a-notebook": "handed in a file that is not a notebook",
    "unreadable": "could not be read",
    "untouched": "handed in the lesson untouched",
    "not-graded": "not graded",
    "kernel-died": NOTE_KINDS["kernel-died"],
    "timed-out": NOTE_KINDS["timed-out"],
    "memory": NOTE_KINDS["memory"],
    "tests-tampered": NOTE_KINDS["tests-tampered"],
    "displayed-value": NOTE_KINDS["displayed-value"],
    "gradebook-changed": NOTE_KINDS["gradebook-changed"],
    "blocked": NOTE_KINDS["blocked"],
    "shadow-files": NOTE_KINDS["shadow-files"],
    "suspicious-code": NOTE_KINDS["suspicious-code"],
    "late": "late",
    "not-run": NOTE_KINDS["not-run"],
    "output-cut": NOTE_KINDS["output-cut"],
    "cells-restored": NOTE_KINDS["cells-restored"],
    "guard-unavailable": NOTE_KINDS["guard-unavailable"],
    "no-sandbox": NOTE_KINDS["no-sandbox"],
}

# Files in a hand-in folder that are not the student's work.
_NOT_HANDED_IN = {"timestamp.txt", ".DS_Store", "Thumbs.db"}
_SKIPPED_FOLDERS = {".ipynb_checkpoints", "__pycache__", "__MACOSX"}


@dataclass
class Exercise:
    grade_id: str
    notebook: str
    points: float
    manual: bool
    title: str = ""  # the heading above it in the lesson ("Exercise 2: a better agent")

    @property
    def label(self) -> str:
        return (self.title or self.grade_id) + (" (written)" if self.manual else "")


@dataclass
class HandIn:
    """One student's result for one lesson."""

    student: str
    name: str
    lesson: str
    handed_in: bool = False  # the gradebook has a submission
    scores: dict = field(default_factory=dict)  # grade_id -> score (None: not graded yet)
    total: float = 0.0
    late_seconds: float = 0.0
    reasons: list = field(default_factory=list)  # (reason key, detail)

    def add(self, key: str, detail: str) -> None:
        if (key, detail) not in self.reasons:
            self.reasons.append((key, detail))


@dataclass
class Lesson:
    name: str
    exercises: list
    max_score: float
    duedate: datetime | None
    hand_ins: list
    not_collected: list  # (file, problem) from the LMS download
    title: str = ""  # the lesson's first heading ("Lesson 3: CartPole with simple logic")
    strangers: list = field(default_factory=list)  # hand-ins in submitted/ from ids not in the gradebook


@dataclass
class ClassData:
    course: str
    students: list  # (id, name)
    lessons: list
    zone: tuple | None = None  # the teacher's time zone (tzinfo, label) from nbgrader_config.py


def passed(score: float | None, points: float, *, manual: bool) -> bool | None:
    """Whether a score passes an exercise (None when a written answer is not graded yet)."""
    if score is None:
        return None
    if manual:
        return score >= points / 2
    return score >= points - 1e-9


def load_config(course_dir: Path):
    from traitlets.config.loader import Config, PyFileConfigLoader

    path = Path(course_dir) / "nbgrader_config.py"
    if not path.exists():
        return Config()
    return PyFileConfigLoader(path.name, path=str(path.parent)).load_config()


def _full_name(student) -> str:
    name = " ".join(p for p in (student.first_name, student.last_name) if p)
    return name or student.id


# -- names of exercises, from the headings of the lesson ---------------------------------------------

_HEADING = re.compile(r"^ {0,3}#{1,6}\s+(.*?)\s*#*\s*$")
_POINTS = re.compile(r"\s*\([^()]*\bpoints?\b[^()]*\)\s*$")


def heading_text(line: str) -> str | None:
    """The words of a markdown heading line, without the points in brackets (None: not a heading)."""
    match = _HEADING.match(line)
    if not match:
        return None
    text = _POINTS.sub("", match.group(1)).replace("**", "").replace("__", "").strip()
    return text.rstrip(":").strip() or None


@dataclass
class _Cell:
    kind: str  # "code" or "markdown"
    source: str
    grade_id: str | None = None
    graded: bool = False
    solution: bool = False


def _cell(nb_cell) -> _Cell:
    meta = nb_cell.get("metadata", {}).get("nbgrader")
    meta = meta if isinstance(meta, dict) else {}
    source = nb_cell.get("source", "")
    source = "".join(source) if isinstance(source, list) else str(source)
    return _Cell(nb_cell.get("cell_type", ""), source, meta.get("grade_id"), bool(meta.get("grade")),
                 bool(meta.get("solution")))


def _read_cells(path: Path) -> list[_Cell] | None:
    try:
        return [_cell(c) for c in nbformat.read(str(path), as_version=4).cells]
    except Exception:
        return None


def headings_above(cells: list[_Cell], *, exercises: bool = False) -> list[str | None]:
    """For each cell, the nearest heading above it (or in it, for a plain markdown cell).

    With ``exercises``, a graded or answer cell gets the nearest "Exercise ..." heading above it
    when there is one: an exercise's second test may sit under a later section heading.
    """
    out, current, exercise = [], None, None
    for cell in cells:
        if cell.kind == "markdown" and not (cell.graded or cell.solution):
            found = [h for h in map(heading_text, cell.source.splitlines()) if h]
            if found:
                current = found[-1]
                if current.lower().startswith("exercise"):
                    exercise = current
        out.append((exercise or current) if exercises and (cell.graded or cell.solution) else current)
    return out


def _lesson_cells(coursedir, gb, lesson: str, notebook: str) -> list[_Cell]:
    """The lesson's cells: the source notebook, else the release, else what the gradebook keeps."""
    for folder in (coursedir.source_directory, coursedir.release_directory):
        path = Path(coursedir.format_path(folder, ".", lesson)) / f"{notebook}.ipynb"
        cells = _read_cells(path) if path.is_file() else None
        if cells:
            return cells
    source_nb = gb.find_notebook(notebook, lesson)
    graded = {c.name for c in source_nb.grade_cells}
    solutions = {c.name for c in source_nb.solution_cells}
    return [_Cell(c.cell_type, c.source or "", c.name, c.name in graded, c.name in solutions)
            for c in source_nb.source_cells]


def _release_answers(coursedir, gb, lesson: str, notebook: str) -> dict[str, str]:
    """grade_id -> the text students were given in each answer cell (the stub)."""
    path = Path(coursedir.format_path(coursedir.release_directory, ".", lesson)) / f"{notebook}.ipynb"
    cells = _read_cells(path) if path.is_file() else None
    if cells:
        return {c.grade_id: c.source for c in cells if c.solution and c.grade_id}
    source_nb = gb.find_notebook(notebook, lesson)
    solutions = {c.name for c in source_nb.solution_cells}
    return {c.name: c.source or "" for c in source_nb.source_cells if c.name in solutions}


def _titles(cells: list[_Cell]) -> dict[str, str]:
    """grade_id -> the exercise's name; graded cells under one heading are told apart by part."""
    headings = headings_above(cells, exercises=True)
    titles = {c.grade_id: h for c, h in zip(cells, headings) if c.grade_id and h}
    groups: dict[str, list[str]] = {}
    for cell, heading in zip(cells, headings):
        if cell.graded and cell.grade_id and heading:
            groups.setdefault(heading, []).append(cell.grade_id)
    for heading, ids in groups.items():
        if len(ids) > 1:
            for k, grade_id in enumerate(ids, 1):
                titles[grade_id] = f"{heading}, part {k} of {len(ids)}"
    return titles


def _note_names(cells: list[_Cell], titles: dict[str, str]) -> dict[str, str]:
    """grade_id -> how grading notes call the cell: the exercise's name and which cell of it."""
    names = {}
    for cell, heading in zip(cells, headings_above(cells, exercises=True)):
        if not cell.grade_id or not heading:
            continue
        if cell.graded and cell.solution:
            names[cell.grade_id] = f"{heading} (the written answer)"
        elif cell.graded:
            names[cell.grade_id] = f"{titles.get(cell.grade_id, heading)} (the test)"
        elif cell.solution:
            names[cell.grade_id] = f"{heading} (the answer)"
        else:
            names[cell.grade_id] = f"{heading} (the instructions)"
    return names


def _lesson_title(cells: list[_Cell]) -> str:
    for cell in cells:
        if cell.kind == "markdown":
            for line in cell.source.splitlines():
                if line.startswith("# "):
                    return heading_text(line) or ""
    return ""


def _ordered_exercises(assignment, titles: dict[str, str]) -> list[Exercise]:
    exercises = []
    for notebook in assignment.notebooks:
        order = {c.name: i for i, c in enumerate(notebook.source_cells)}
        solutions = {c.name for c in notebook.solution_cells}
        cells = sorted(notebook.grade_cells, key=lambda c: order.get(c.name, len(order)))
        for cell in cells:
            manual = cell.cell_type == "markdown" or cell.name in solutions
            exercises.append(Exercise(cell.name, notebook.name, float(cell.max_score), manual,
                                      titles.get(cell.name, "")))
    return exercises


def _named(text: str, names: dict[str, str]) -> str:
    """``text`` with every grade id in it replaced by the cell's name in quotes."""
    ids = sorted((g for g in names if g), key=len, reverse=True)
    if not ids:
        return text
    pattern = re.compile(r"(?<![\w-])(" + "|".join(map(re.escape, ids)) + r")(?![\w-])")
    return pattern.sub(lambda m: f"“{names[m.group(1)]}”", text)


def _where(label: str, graded_cells: list[_Cell], names: dict[str, str]) -> str:
    """A note's cell label (a grade id or "cell 21") in words a teacher can find."""
    if label in names:
        return f"“{names[label]}”"
    match = re.fullmatch(r"cell (\d+)", label)
    if match and graded_cells:
        index = int(match.group(1)) - 1
        headings = headings_above(graded_cells)
        if 0 <= index < len(headings) and headings[index]:
            return f"{label}, under “{headings[index]}”"
    return label


# -- reading the gradebook and the folders --------------------------------------------------------------

def _read_collect_report(path: Path) -> list[tuple[str, str, str]]:
    """(file, student id or "", problem) of each downloaded file that was not collected."""
    if not path.exists():
        return []
    with open(path, newline="", encoding="utf-8") as f:
        return [(row["file"], row.get("student") or "", row["problem"])
                for row in csv.DictReader(f) if not row.get("collected_as")]


def _handed_in_files(folder: Path) -> list[str]:
    """Every file a student handed in, as a path inside the hand-in folder."""
    files = []
    for path in sorted(folder.rglob("*")):
        parts = path.relative_to(folder).parts
        if path.is_file() and path.name not in _NOT_HANDED_IN and not _SKIPPED_FOLDERS & set(parts):
            files.append("/".join(parts))
    return files


def _check_files(hand_in: HandIn, lesson: Lesson, coursedir, notebooks: list[str], names: dict[str, str],
                 stubs: dict[str, dict[str, str]], not_collected: list) -> None:
    submitted = Path(coursedir.format_path(coursedir.submitted_directory, hand_in.student, hand_in.lesson))
    autograded = Path(coursedir.format_path(coursedir.autograded_directory, hand_in.student, hand_in.lesson))
    if not submitted.is_dir():
        if hand_in.handed_in:
            return
        theirs = [(file, problem) for file, sid, problem in not_collected if sid == hand_in.student]
        for file, problem in theirs:
            name = Path(file).name
            if name.lower().endswith(".ipynb"):
                hand_in.add("missing", f"{name} in the LMS download was not collected ({problem})")
            else:
                hand_in.add("not-a-notebook", f"sent {name} (in the LMS download, not collected) instead of "
                                              f"{notebooks[0]}.ipynb: ask for the notebook file")
        if not theirs:
            hand_in.add("missing", "nothing handed in")
        return
    files = _handed_in_files(submitted)
    wanted = {f"{nb}.ipynb" for nb in notebooks}
    other_notebooks = [f for f in files if f.lower().endswith(".ipynb") and f not in wanted]
    other_files = [f for f in files if not f.lower().endswith(".ipynb")]
    untouched = hand_in.handed_in
    for notebook in notebooks:
        source = submitted / f"{notebook}.ipynb"
        if not source.exists():
            untouched = False
            if other_notebooks:
                hand_in.add("missing", f"no {notebook}.ipynb; found {', '.join(other_notebooks)} "
                                       f"(rename it to {notebook}.ipynb and grade again)")
            elif other_files:
                hand_in.add("not-a-notebook", f"{', '.join(other_files)} instead of {notebook}.ipynb: "
                                              "ask for the notebook file")
            else:
                hand_in.add("missing", f"no {notebook}.ipynb (the folder is empty)")
            continue
        handed, read_error = None, None
        try:
            handed = [_cell(c) for c in nbformat.read(str(source), as_version=4).cells]
        except Exception as error:
            untouched, read_error = False, error
        graded = autograded / f"{notebook}.ipynb"
        if not graded.exists():
            if read_error is not None:
                kind = "an empty file" if source.stat().st_size == 0 else "not a notebook"
                hand_in.add("unreadable", f"{notebook}.ipynb is {kind} ({type(read_error).__name__}); "
                                          "ask for it again")
            else:
                hand_in.add("not-graded", f"{notebook}.ipynb has no autograded copy: run nbgrader autograde "
                                          f"{hand_in.lesson} (its log says why if it failed)")
            untouched = False
            continue
        if handed is not None:
            answers = {c.grade_id: c.source.strip() for c in handed if c.solution and c.grade_id}
            given = stubs.get(notebook, {})
            if not given or any(answers.get(g) != text.strip() for g, text in given.items()):
                untouched = False
        try:
            notebook_data = nbformat.read(str(graded), as_version=4)
        except Exception as error:
            hand_in.add("not-graded", f"the autograded copy cannot be read ({error})")
            continue
        graded_cells = [_cell(c) for c in notebook_data.cells]
        for note in notes_of(notebook_data):
            kind = note.get("kind", "")
            if kind in REASONS:
                where = f"{_where(str(note['cell']), graded_cells, names)}: " if note.get("cell") else ""
                hand_in.add(kind, where + _named(str(note.get("detail", "")), names))
    automatic = [e.grade_id for e in lesson.exercises if not e.manual]
    if untouched and not any(hand_in.scores.get(g) for g in automatic):
        hand_in.add("untouched", f"every answer is as it was given out, so it scored {_num(hand_in.total)} of "
                                 f"{_num(lesson.max_score)}: perhaps the student uploaded the file they "
                                 "downloaded, not the one they worked in")


def load(course_dir: Path | str = ".", lessons: list[str] | None = None) -> ClassData:
    """Everything the report shows, from the gradebook and the course folders."""
    from nbgrader.api import Gradebook, MissingEntry
    from nbgrader.coursedir import CourseDirectory

    course_dir = Path(course_dir).resolve()
    config = load_config(course_dir)
    coursedir = CourseDirectory(config=config)
    if "root" not in config.get("CourseDirectory", {}):
        coursedir.root = str(course_dir)
    db_url = coursedir.db_url
    downloaded = config.get("ZipCollectApp", {}).get("downloaded_directory", "downloaded")
    data = ClassData(course=coursedir.course_id or course_dir.name, students=[], lessons=[])
    zone = config.get("LmsCollector", {}).get("timezone") or config.get("NbGraderAPI", {}).get("timezone") or ""
    try:
        data.zone = teacher_zone(zone)
    except ValueError:
        data.zone = teacher_zone("")
    with Gradebook(db_url) as gb:
        students = sorted(gb.students, key=lambda s: s.id)
        data.students = [(s.id, _full_name(s)) for s in students]
        assignments = sorted(gb.assignments, key=lambda a: a.name)
        if lessons:
            unknown = sorted(set(lessons) - {a.name for a in assignments})
            if unknown:
                raise SystemExit(f"The gradebook has no lesson called {', '.join(unknown)}. "
                                 f"It has: {', '.join(a.name for a in assignments) or 'none yet'}.")
            assignments = [a for a in assignments if a.name in lessons]
        for assignment in assignments:
            notebooks = [nb.name for nb in assignment.notebooks]
            titles, names, stubs, lesson_title = {}, {}, {}, ""
            for notebook in notebooks:
                cells = _lesson_cells(coursedir, gb, assignment.name, notebook)
                titles.update(_titles(cells))
                names.update(_note_names(cells, titles))
                lesson_title = lesson_title or _lesson_title(cells)
                stubs[notebook] = _release_answers(coursedir, gb, assignment.name, notebook)
            collect = _read_collect_report(Path(coursedir.root) / downloaded / assignment.name / "collect-report.csv")
            lesson = Lesson(assignment.name, _ordered_exercises(assignment, titles), float(assignment.max_score),
                            assignment.duedate, [], [(file, problem) for file, _, problem in collect], lesson_title)
            for student in students:
                hand_in = HandIn(student.id, _full_name(student), assignment.name)
                try:
                    submission = gb.find_submission(assignment.name, student.id)
                except MissingEntry:
                    submission = None
                if submission is not None:
                    hand_in.handed_in = True
                    hand_in.total = float(submission.score)
                    hand_in.late_seconds = float(submission.total_seconds_late)
                    for notebook in submission.notebooks:
                        for grade in notebook.grades:
                            if grade.auto_score is None and grade.manual_score is None:
                                hand_in.scores[grade.name] = None
                            else:
                                hand_in.scores[grade.name] = float(grade.score)
                    if hand_in.late_seconds > 0:
                        hand_in.add("late", f"{_duration(hand_in.late_seconds)} after the due date")
                _check_files(hand_in, lesson, coursedir, notebooks, names, stubs, collect)
                lesson.hand_ins.append(hand_in)
            # a folder with no notebook in it (a PDF) is never graded, so its student may be unknown
            known = {s.id for s in students}
            for folder in sorted(map(Path, glob.glob(coursedir.format_path(coursedir.submitted_directory, "*",
                                                                           assignment.name)))):
                sid = folder.parent.name
                if folder.is_dir() and sid not in known:
                    hand_in = HandIn(sid, "not in the gradebook", assignment.name)
                    _check_files(hand_in, lesson, coursedir, notebooks, names, stubs, collect)
                    lesson.strangers.append(hand_in)
            data.lessons.append(lesson)
    return data


def _duration(seconds: float) -> str:
    minutes = int(round(seconds / 60))
    days, minutes = divmod(minutes, 24 * 60)
    hours, minutes = divmod(minutes, 60)
    parts = [f"{days} d"] if days else []
    if hours:
        parts.append(f"{hours} h")
    if minutes or not parts:
        parts.append(f"{minutes} min")
    return " ".join(parts)


def _num(x: float) -> str:
    return f"{round(float(x), 2):g}"


# -- numbers ---------------------------------------------------------------------------------------------

def pass_rates(lesson: Lesson) -> list[tuple[Exercise, float | None, int]]:
    """(exercise, share of graded hand-ins that passed it, how many were graded) per exercise."""
    rows = []
    for exercise in lesson.exercises:
        results = [passed(h.scores.get(exercise.grade_id), exercise.points, manual=exercise.manual)
                   for h in lesson.hand_ins if h.handed_in and exercise.grade_id in h.scores]
        results = [r for r in results if r is not None]
        rows.append((exercise, (sum(results) / len(results)) if results else None, len(results)))
    return rows


def passed_all(hand_in: HandIn, lesson: Lesson) -> bool:
    """Whether a hand-in passed every exercise graded so far (a test not graded is not passed)."""
    for exercise in lesson.exercises:
        score = hand_in.scores.get(exercise.grade_id)
        if score is None and exercise.manual:
            continue
        if not passed(score, exercise.points, manual=exercise.manual):
            return False
    return True


def most_failed(data: ClassData, limit: int = 3) -> list[tuple[str, Exercise, float, int]]:
    """Every exercise fewer than half passed, lowest first; if there is none, the ``limit`` lowest.

    Rows are (lesson, exercise, pass rate, hand-ins graded on it).
    """
    rows = [(lesson.name, ex, rate, n) for lesson in data.lessons for ex, rate, n in pass_rates(lesson)
            if rate is not None]
    rows.sort(key=lambda r: (r[2], r[0], r[1].grade_id))
    failing = [r for r in rows if r[2] < 0.5]
    return failing or rows[:limit]


def attention(data: ClassData) -> list[HandIn]:
    """Hand-ins that need the teacher, most serious reason first."""
    order = {key: i for i, key in enumerate(REASONS)}
    rows = [h for lesson in data.lessons for h in lesson.hand_ins + lesson.strangers if h.reasons]
    for h in rows:
        h.reasons.sort(key=lambda r: order.get(r[0], len(order)))
    return sorted(rows, key=lambda h: (order.get(h.reasons[0][0], len(order)), h.lesson, h.student))


def to_grade(lesson: Lesson) -> int:
    """Written answers handed in but not graded yet."""
    manual = [e.grade_id for e in lesson.exercises if e.manual]
    return sum(1 for h in lesson.hand_ins if h.handed_in for g in manual if g in h.scores and h.scores[g] is None)


def score_table(data: ClassData) -> list[list[str]]:
    """Every student's score per lesson: a header row, then one row per student.

    A lesson the student did not hand in has an empty score; the total counts it as 0.
    """
    header = ["student id", "name"]
    for lesson in data.lessons:
        header += [f"{lesson.name} score", f"{lesson.name} max"]
    rows = [header + ["total", "total max"]]
    by_lesson = [{h.student: h for h in lesson.hand_ins} for lesson in data.lessons]
    top = sum(lesson.max_score for lesson in data.lessons)
    for sid, name in data.students:
        row, total = [sid, name], 0.0
        for lesson, hand_ins in zip(data.lessons, by_lesson):
            hand_in = hand_ins.get(sid)
            if hand_in is not None and hand_in.handed_in:
                row.append(_num(hand_in.total))
                total += hand_in.total
            else:
                row.append("")
            row.append(_num(lesson.max_score))
        rows.append(row + [_num(total), _num(top)])
    return rows


def write_csv(rows: list[list[str]], path: Path) -> None:
    # utf-8-sig: spreadsheet programs then read accented names right
    with open(path, "w", newline="", encoding="utf-8-sig") as f:
        csv.writer(f).writerows(rows)


# -- charts ------------------------------------------------------------------------------------------------

def _png(fig: Figure) -> str:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=100)
    return base64.b64encode(buffer.getvalue()).decode("ascii")


def score_chart(lesson: Lesson) -> Figure:
    totals = [h.total for h in lesson.hand_ins if h.handed_in]
    missing = sum(1 for h in lesson.hand_ins if not h.handed_in)
    fig = Figure(figsize=(6, 2.8), layout="constrained")
    ax = fig.add_subplot()
    top = max(lesson.max_score, 1.0)
    bins = [top * i / 10 for i in range(11)] if top > 10 else [i - 0.5 for i in range(int(top) + 2)]
    ax.hist(totals, bins=bins, color="tab:blue", edgecolor="white")
    ax.set_xlabel(f"Score (out of {lesson.max_score:g})")
    ax.set_ylabel("Students")
    title = f"{lesson.name}: scores of {len(totals)} hand-ins"
    ax.set_title(title + (f" ({missing} not handed in)" if missing else ""))
    ax.yaxis.get_major_locator().set_params(integer=True)
    ax.grid(axis="y", alpha=0.3)
    return fig


def _short(text: str, width: int = 45) -> str:
    return text if len(text) <= width else text[:width - 1] + "…"


def pass_chart(lesson: Lesson) -> Figure:
    rows = [(ex, rate) for ex, rate, _ in pass_rates(lesson)]
    fig = Figure(figsize=(7, 0.45 * max(len(rows), 1) + 1.0), layout="constrained")
    ax = fig.add_subplot()
    labels = [_short(ex.label) for ex, _ in rows]
    values = [100 * (rate or 0) for _, rate in rows]
    colors = ["lightgray" if rate is None else "tab:red" if rate < 0.5 else "tab:green" for _, rate in rows]
    ax.barh(range(len(rows)), values, color=colors)
    ax.set_yticks(range(len(rows)), labels)
    ax.invert_yaxis()
    ax.set_xlim(0, 100)
    ax.set_xlabel("Students who passed (%)")
    ax.set_title(f"{lesson.name}: pass rate per exercise")
    ax.grid(axis="x", alpha=0.3)
    return fig


# -- the page ------------------------------------------------------------------------------------------------

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 60em; color: #222; }
h1 { margin-bottom: 0.2em; } h2 { margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.8em 0; } td, th { border: 1px solid #ccc; padding: 0.3em 0.6em;
text-align: left; vertical-align: top; } th { background: #f3f3f3; } .muted { color: #666; }
.reason { font-weight: bold; } img { max-width: 100%; } td ul { margin: 0; padding-left: 1.2em; }
table.scores td:nth-child(n+3) { text-align: right; }
"""


def _count(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


def _e(text) -> str:
    return html.escape(str(text))


def _passed_cell(rate: float | None, n: int) -> str:
    if rate is None:
        return "not graded yet"
    return f"{round(rate * n)} of {n} ({100 * rate:.0f}%)"


def lesson_summary(lesson: Lesson, zone: tuple | None = None) -> list[str]:
    """The sentences under a lesson's heading (due dates in ``zone``, (tzinfo, label), or UTC)."""
    handed = [h for h in lesson.hand_ins if h.handed_in]
    totals = [h.total for h in handed]
    first = f"{len(handed)} of {_count(len(lesson.hand_ins), 'student')} handed in"
    if totals:
        first += (f"; average {statistics.mean(totals):.1f} and median {_num(statistics.median(totals))} "
                  f"out of {_num(lesson.max_score)}")
    sentences = [first + "."]
    if lesson.duedate:
        sentences.append(f"Due {show_time(lesson.duedate, *(zone or teacher_zone('UTC')))}.")
    pending = to_grade(lesson)
    if handed:
        everything = sum(passed_all(h, lesson) for h in handed)
        sentences.append(f"{everything} of the {len(handed)} who handed in passed every exercise"
                         + (" graded so far." if pending else "."))
    if pending:
        sentences.append(f"{_count(pending, 'written answer')} {'is' if pending == 1 else 'are'} "
                         "still to grade in the formgrader.")
    return sentences


def render(data: ClassData, generated: datetime | None = None) -> str:
    """The report as one HTML page (charts embedded as PNG images)."""
    generated = generated or datetime.now()
    out = [f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>Class report: {_e(data.course)}</title>"
           f"<style>{_STYLE}</style></head><body>",
           f"<h1>Class report: {_e(data.course)}</h1>",
           f"<p class='muted'>{_count(len(data.students), 'student')}, {_count(len(data.lessons), 'lesson')}. "
           f"Made {generated:%Y-%m-%d %H:%M} from the gradebook.</p>"]
    if not data.lessons:
        out.append("<p>The gradebook has no lessons yet: run <code>nbgrader generate_assignment</code> "
                   "and <code>nbgrader autograde</code> first.</p></body></html>")
        return "".join(out)

    out.append("<h2 id='attention'>Hand-ins that need your attention</h2>")
    rows = attention(data)
    if rows:
        out.append(f"<p>{_count(len(rows), 'hand-in')} {'needs' if len(rows) == 1 else 'need'} a look, "
                   "the most serious first.</p>")
        out.append("<table id='attention-table'><tr><th>Student</th><th>Lesson</th><th>What happened</th></tr>")
        for h in rows:
            grouped: dict[str, list[str]] = {}
            for key, detail in h.reasons:
                grouped.setdefault(key, []).append(detail)
            items = "".join(f"<li><span class='reason'>{_e(REASONS.get(k, k))}</span>: {_e('; '.join(d))}</li>"
                            for k, d in grouped.items())
            out.append(f"<tr><td>{_e(h.name)}<br><span class='muted'>{_e(h.student)}</span></td>"
                       f"<td>{_e(h.lesson)}</td><td><ul>{items}</ul></td></tr>")
        out.append("</table>")
    else:
        out.append("<p>None: every student handed in on time and every notebook ran normally.</p>")

    out.append("<h2 id='most-failed'>Exercises most students failed</h2>")
    failed = most_failed(data)
    if not failed:
        out.append("<p>No exercise has been graded yet.</p>")
    else:
        if failed[0][2] >= 0.5:
            out.append("<p>None: every exercise was passed by at least half of the students graded on it. "
                       "The lowest pass rates:</p>")
        else:
            out.append(f"<p>{_count(len(failed), 'exercise')} {'was' if len(failed) == 1 else 'were'} passed "
                       "by fewer than half of the students graded on "
                       f"{'it' if len(failed) == 1 else 'them'}:</p>")
        out.append("<table id='most-failed-table'><tr><th>Lesson</th><th>Exercise</th><th>Points</th>"
                   "<th>Passed</th></tr>")
        for lesson_name, ex, rate, n in failed:
            out.append(f"<tr><td>{_e(lesson_name)}</td><td>{_e(ex.label)}</td><td>{_num(ex.points)}</td>"
                       f"<td>{_e(_passed_cell(rate, n))}</td></tr>")
        out.append("</table>")

    for lesson in data.lessons:
        heading = f"{_e(lesson.title)} <span class='muted'>({_e(lesson.name)})</span>" if lesson.title \
            else _e(lesson.name)
        out.append(f"<h2 id='lesson-{_e(lesson.name)}'>{heading}</h2>")
        out.append(f"<p>{_e(' '.join(lesson_summary(lesson, data.zone)))}</p>")
        out.append(f"<img alt='Score distribution of {_e(lesson.name)}' src='data:image/png;base64,"
                   f"{_png(score_chart(lesson))}'>")
        out.append(f"<img alt='Pass rate per exercise of {_e(lesson.name)}' src='data:image/png;base64,"
                   f"{_png(pass_chart(lesson))}'>")
        out.append(f"<table id='exercises-{_e(lesson.name)}'><tr><th>Exercise</th><th>Points</th><th>Passed</th></tr>")
        for ex, rate, n in pass_rates(lesson):
            out.append(f"<tr><td>{_e(ex.label)}</td><td>{_num(ex.points)}</td><td>{_e(_passed_cell(rate, n))}</td></tr>")
        out.append("</table>")
        if lesson.not_collected:
            out.append("<p>Files in the LMS download that were not collected "
                       "(<code>downloaded/" + _e(lesson.name) + "/collect-report.csv</code>):</p><ul>")
            for file, problem in lesson.not_collected:
                out.append(f"<li><code>{_e(file)}</code>: {_e(problem)}</li>")
            out.append("</ul>")

    out.append("<h2 id='scores'>Every student's scores</h2>")
    out.append("<p>The same table is in the CSV file beside this page. An empty score: not handed in "
               "(the total counts it as 0).</p>")
    table = score_table(data)
    out.append("<table id='scores-table' class='scores'><tr>" + "".join(f"<th>{_e(c)}</th>" for c in table[0]) + "</tr>")
    for row in table[1:]:
        out.append("<tr>" + "".join(f"<td>{_e(c)}</td>" for c in row) + "</tr>")
    out.append("</table>")
    out.append("<p class='muted'>An exercise is passed with all its points, a written answer with at least "
               "half of them. Scores are those in the gradebook now, written answers included once graded.</p>")
    out.append("</body></html>")
    return "".join(out)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m grading.classreport",
        description="Write an HTML report of the class's grades, and its table of scores as CSV beside it. "
                    "Run it in the course folder.")
    parser.add_argument("lessons", nargs="*", help="lessons to include (default: every lesson in the gradebook)")
    parser.add_argument("--output", default="reports/class-report.html",
                        help="where to write the page (the CSV file goes beside it, ending in .csv)")
    parser.add_argument("--course", default=".", help="the course folder (default: this folder)")
    args = parser.parse_args(argv)
    course = Path(args.course)
    if not (course / "nbgrader_config.py").exists():
        print(f"There is no nbgrader_config.py in {course.resolve()}: run this in the course folder "
              "(or give it with --course).", file=sys.stderr)
        return 2
    output = Path(args.output)
    if output.suffix.lower() == ".csv":
        print("--output is where the HTML page goes (for example reports/week-3.html); the CSV file is "
              "written beside it.", file=sys.stderr)
        return 2
    data = load(course, args.lessons or None)
    if not output.is_absolute():
        output = course / output
    output.parent.mkdir(parents=True, exist_ok=True)
    output.write_text(render(data), encoding="utf-8")
    table = output.with_suffix(".csv")
    write_csv(score_table(data), table)
    flagged = len(attention(data))
    print(f"Wrote {output} and {table.name} beside it ({_count(len(data.lessons), 'lesson')}, "
          f"{_count(len(data.students), 'student')}, {_count(flagged, 'hand-in')} that "
          f"{'needs' if flagged == 1 else 'need'} your attention).")
    return 0


if __name__ == "__main__":
    sys.exit(main())
