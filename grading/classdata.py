"""The class report's data: the gradebook, the hand-in folders and the grading notes as plain dataclasses.

:func:`load` reads everything :mod:`grading.classreport` shows: each lesson's exercises (called by
the heading above them in the lesson, ``Exercise 2: a better agent``, read from
``solutions/<lesson>/<lesson>.ipynb``, else from the release in ``notebooks/``, else from the
gradebook), every student's scores, and why a hand-in needs the teacher: missing notebook, a file
that is not a notebook (a PDF), the lesson handed in untouched, late, timed out, kernel died,
tests tampered with, could not be read, ... (from the gradebook, the ``submitted/`` folders and
the notes the autograder writes into each autograded notebook, see :mod:`grading.notes`).

An exercise counts as passed with all its points (autograded tests are all or nothing) or, for a
written answer, with at least half of them; written answers not graded yet are left out.

>>> passed(2.0, 2.0, manual=False), passed(1.0, 2.0, manual=True), passed(None, 2.0, manual=True)
(True, True, None)
>>> heading_text("### Exercise 2: a better agent (3 + 2 points)")
'Exercise 2: a better agent'
"""

from __future__ import annotations

import csv
import glob
import re
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

import nbformat

from grading.lms_collect import teacher_zone
from grading.notes import NOTE_KINDS, notes_of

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


@dataclass
class _LessonFiles:
    """What checking a hand-in's files needs to know about its lesson."""

    coursedir: object
    lesson: Lesson
    notebooks: list  # the lesson's notebook names
    names: dict  # grade id -> what the report calls that cell
    stubs: dict  # notebook -> {grade id: the answer cell as given out}
    not_collected: list  # (file, student id, problem) from the LMS download


def _check_files(hand_in: HandIn, known: _LessonFiles) -> None:
    coursedir = known.coursedir
    submitted = Path(coursedir.format_path(coursedir.submitted_directory, hand_in.student, hand_in.lesson))
    autograded = Path(coursedir.format_path(coursedir.autograded_directory, hand_in.student, hand_in.lesson))
    if not submitted.is_dir():
        if not hand_in.handed_in:
            _nothing_collected(hand_in, known)
        return
    files = _handed_in_files(submitted)
    untouched = hand_in.handed_in
    for notebook in known.notebooks:
        source = submitted / f"{notebook}.ipynb"
        if not source.exists():
            _notebook_missing(hand_in, notebook, files, known)
            untouched = False
            continue
        untouched = _check_notebook(hand_in, notebook, source, autograded / f"{notebook}.ipynb", known) and untouched
    automatic = [e.grade_id for e in known.lesson.exercises if not e.manual]
    if untouched and not any(hand_in.scores.get(g) for g in automatic):
        hand_in.add("untouched", f"every answer is as it was given out, so it scored {short_number(hand_in.total)} of "
                                 f"{short_number(known.lesson.max_score)}: perhaps the student uploaded the file they "
                                 "downloaded, not the one they worked in")


def _nothing_collected(hand_in: HandIn, known: _LessonFiles) -> None:
    theirs = [(file, problem) for file, sid, problem in known.not_collected if sid == hand_in.student]
    for file, problem in theirs:
        name = Path(file).name
        if name.lower().endswith(".ipynb"):
            hand_in.add("missing", f"{name} in the LMS download was not collected ({problem})")
        else:
            hand_in.add("not-a-notebook", f"sent {name} (in the LMS download, not collected) instead of "
                                          f"{known.notebooks[0]}.ipynb: ask for the notebook file")
    if not theirs:
        hand_in.add("missing", "nothing handed in")


def _notebook_missing(hand_in: HandIn, notebook: str, files: list[str], known: _LessonFiles) -> None:
    wanted = {f"{nb}.ipynb" for nb in known.notebooks}
    other_notebooks = [f for f in files if f.lower().endswith(".ipynb") and f not in wanted]
    other_files = [f for f in files if not f.lower().endswith(".ipynb")]
    if other_notebooks:
        hand_in.add("missing", f"no {notebook}.ipynb; found {', '.join(other_notebooks)} "
                               f"(rename it to {notebook}.ipynb and grade again)")
    elif other_files:
        hand_in.add("not-a-notebook", f"{', '.join(other_files)} instead of {notebook}.ipynb: "
                                      "ask for the notebook file")
    else:
        hand_in.add("missing", f"no {notebook}.ipynb (the folder is empty)")


def _check_notebook(hand_in: HandIn, notebook: str, source: Path, graded: Path, known: _LessonFiles) -> bool:
    """Note what is wrong with one handed-in notebook; whether it may still be the lesson untouched."""
    handed, read_error = None, None
    try:
        handed = [_cell(c) for c in nbformat.read(str(source), as_version=4).cells]
    except Exception as error:
        read_error = error
    if not graded.exists():
        if read_error is not None:
            kind = "an empty file" if source.stat().st_size == 0 else "not a notebook"
            hand_in.add("unreadable", f"{notebook}.ipynb is {kind} ({type(read_error).__name__}); "
                                      "ask for it again")
        else:
            hand_in.add("not-graded", f"{notebook}.ipynb has no autograded copy: run nbgrader autograde "
                                      f"{hand_in.lesson} (its log says why if it failed)")
        return False
    untouched = handed is not None
    if handed is not None:
        answers = {c.grade_id: c.source.strip() for c in handed if c.solution and c.grade_id}
        given = known.stubs.get(notebook, {})
        if not given or any(answers.get(g) != text.strip() for g, text in given.items()):
            untouched = False
    try:
        notebook_data = nbformat.read(str(graded), as_version=4)
    except Exception as error:
        hand_in.add("not-graded", f"the autograded copy cannot be read ({error})")
        return untouched
    graded_cells = [_cell(c) for c in notebook_data.cells]
    for note in notes_of(notebook_data):
        kind = note.get("kind", "")
        if kind in REASONS:
            where = f"{_where(str(note['cell']), graded_cells, known.names)}: " if note.get("cell") else ""
            hand_in.add(kind, where + _named(str(note.get("detail", "")), known.names))
    return untouched


def load(course_dir: Path | str = ".", lessons: list[str] | None = None) -> ClassData:
    """Everything the report shows, from the gradebook and the course folders."""
    from nbgrader.api import Gradebook
    from nbgrader.coursedir import CourseDirectory

    course_dir = Path(course_dir).resolve()
    config = load_config(course_dir)
    coursedir = CourseDirectory(config=config)
    if "root" not in config.get("CourseDirectory", {}):
        coursedir.root = str(course_dir)
    downloaded = config.get("ZipCollectApp", {}).get("downloaded_directory", "downloaded")
    data = ClassData(course=coursedir.course_id or course_dir.name, students=[], lessons=[])
    zone = config.get("LmsCollector", {}).get("timezone") or config.get("NbGraderAPI", {}).get("timezone") or ""
    try:
        data.zone = teacher_zone(zone)
    except ValueError:
        data.zone = teacher_zone("")
    with Gradebook(coursedir.db_url) as gb:
        students = sorted(gb.students, key=lambda s: s.id)
        data.students = [(s.id, _full_name(s)) for s in students]
        for assignment in _chosen_lessons(gb, lessons):
            known = _lesson_files(gb, coursedir, assignment, downloaded)
            for student in students:
                hand_in = _hand_in(gb, student, assignment)
                _check_files(hand_in, known)
                known.lesson.hand_ins.append(hand_in)
            # a folder with no notebook in it (a PDF) is never graded, so its student may be unknown
            ids = {s.id for s in students}
            for folder in sorted(map(Path, glob.glob(coursedir.format_path(coursedir.submitted_directory, "*",
                                                                           assignment.name)))):
                sid = folder.parent.name
                if folder.is_dir() and sid not in ids:
                    hand_in = HandIn(sid, "not in the gradebook", assignment.name)
                    _check_files(hand_in, known)
                    known.lesson.strangers.append(hand_in)
            data.lessons.append(known.lesson)
    return data


def _chosen_lessons(gb, lessons: list[str] | None) -> list:
    """The gradebook's assignments, in order of name; only ``lessons`` if given (all of them must exist)."""
    assignments = sorted(gb.assignments, key=lambda a: a.name)
    if not lessons:
        return assignments
    unknown = sorted(set(lessons) - {a.name for a in assignments})
    if unknown:
        raise SystemExit(f"The gradebook has no lesson called {', '.join(unknown)}. "
                         f"It has: {', '.join(a.name for a in assignments) or 'none yet'}.")
    return [a for a in assignments if a.name in lessons]


def _lesson_files(gb, coursedir, assignment, downloaded: str) -> _LessonFiles:
    """A lesson as the report shows it (no hand-ins yet), and what checking its hand-ins needs."""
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
    return _LessonFiles(coursedir, lesson, notebooks, names, stubs, collect)


def _hand_in(gb, student, assignment) -> HandIn:
    """One student's scores for one lesson, from the gradebook."""
    from nbgrader.api import MissingEntry

    hand_in = HandIn(student.id, _full_name(student), assignment.name)
    try:
        submission = gb.find_submission(assignment.name, student.id)
    except MissingEntry:
        return hand_in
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
    return hand_in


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


def short_number(x: float) -> str:
    """A score as the report writes it: 2, 1.5, 0.33."""
    return f"{round(float(x), 2):g}"
