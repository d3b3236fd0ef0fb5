"""A term without JupyterHub, end to end: 13 students, two lessons, the LMSs in between.

The steps are the teacher guide's (the book's pages on a term), run with the real commands in a
throw-away course that uses this repo's nbgrader_config.py:

1. import the class from ``students.csv`` (``nbgrader db student import``);
2. hand out ``notebooks/`` (nothing to run: the LMS does it);
3. put the LMS's download in ``downloaded/<lesson>/archive/`` and run ``nbgrader zip_collect``:
   Moodle's "Download all submissions" zip with its grading worksheet (the hand-in times) for one
   lesson, Canvas's "Download Submissions" zip (its ``late`` flag) for the other, and a Google
   Classroom folder zip in a second class; a file it cannot match is reported by name and a late
   hand-in is named with its time;
4. ``nbgrader autograde``, ``generate_feedback`` and ``export``;
5. grade the written answers in the formgrader (through its web API, as its page does);
6. ``python -m grading.classreport``;

and then a late hand-in, collected with the worksheet's time and graded alone, its feedback and the
export made again, with the first collection's report kept. The due date is typed in the teacher's
time zone (Europe/Berlin). The lessons are the simulated one from
tests/simclass.py and one of the course's own (the first with two code exercises), so the journey
is checked on a real lesson too; every student's exact score is asserted for both.
"""

from __future__ import annotations

import ast
import html
import re
import shutil
import time
import zipfile
from datetime import datetime, timezone

import nbformat
import pytest
from IPython.core.inputtransformer2 import TransformerManager

from simclass import (
    hidden_test_lines,
    visible_text,
    ANSWERS, REPO, SIM_LESSON, Course, Formgrader, Student, hand_in, moodle_zip, read_csv,
    sim_expected, sim_source_notebook, to_bytes,
)

DUE = "2025-03-07 16:00:00 Europe/Berlin"  # 15:00 UTC
ZONE_CONFIG = 'c.NbGraderAPI.timezone = "Europe/Berlin"\n'
# Moodle's grading worksheet writes times in the teacher's zone, in words (userdate()).
ON_TIME_MOODLE = "Friday, 7 March 2025, 3:12 PM"
LATE_MOODLE = {"s05": "Saturday, 8 March 2025, 10:00 AM",  # 18 hours after the due date
               "s12": "Sunday, 9 March 2025, 8:30 AM"}  # the late hand-in: 1 day 16 hours 30 minutes
CANVAS_LATE = "s04"  # Canvas counts this hand-in of the course lesson late

CLASS = [
    Student("s01", "Ada", "Lovelace"), Student("s02", "Alan", "Turing"), Student("s03", "Hedy", "Lamarr"),
    Student("s04", "Zoë", "Ölund"), Student("s05", "Li", "Wei"), Student("s06", "Mary-Jane", "O'Neil"),
    Student("s07", "Jan", "de Vries"), Student("s08", "Ana", "García"), Student("s09", "Tom", "Baker"),
    Student("s10", "Sam", "Lee"), Student("s11", "Nia", "Okafor"), Student("s12", "Raj", "Patel"),
    Student("s13", "Eve", "Smith"),
]
BY_ID = {s.id: s for s in CLASS}

# What each student hands in for the simulated lesson (answer names from simclass.ANSWERS).
FULL = {"ex1-double": "right", "ex2-smooth": "right", "ex3-written": "right", "ex4-policy": "right"}
SIM_PLAN = {
    "s01": FULL, "s02": FULL, "s11": FULL, "s12": FULL, "s13": FULL,
    "s03": {"ex1-double": "right", "ex2-smooth": "right"},
    "s04": {"ex1-double": "right"},
    "s05": {"ex1-double": "visible-only", "ex2-smooth": "wrong", "ex4-policy": "weak"},
    "s06": {"ex1-double": "wrong", "ex2-smooth": "wrong", "ex3-written": "right", "ex4-policy": "weak"},
    "s07": {},
    "s09": {**FULL, "ex2-smooth": "raise RuntimeError('broken on purpose')\n" + ANSWERS["ex2-smooth"]["right"]},
}
# What the teacher gives the written answer (ex3, 2 points) in the formgrader.
SIM_MARKS = {"s01": 2, "s02": 1, "s11": 2, "s13": 1}
LATE_STUDENT, LATE_MARK = "s12", 2
# Course-lesson plans: full, partial (the last code exercise left as it was), raises (the last
# code exercise raises), empty (the release untouched); s08 hands in broken files, s10 nothing.
REAL_PLAN = {"s01": "full", "s02": "full", "s11": "full", "s12": "full", "s13": "full",
             "s03": "partial", "s04": "partial", "s09": "raises", "s05": "empty", "s06": "empty", "s07": "empty"}
BROKEN, MISSING, RENAMED, EXTRA_FILE = "s08", "s10", "s11", "s13"


# -- the course's own lesson ----------------------------------------------------------------------------

def _meta(cell):
    return cell.metadata.get("nbgrader", {})


def _code_exercises(nb):
    return [c for c in nb.cells if c.cell_type == "code" and _meta(c).get("solution") and not _meta(c).get("grade")]


def pick_real_lesson() -> str | None:
    """The first lesson (by name) with at least two code exercises, else the first lesson."""
    lessons = sorted(d.name for d in (REPO / "solutions").iterdir() if (d / f"{d.name}.ipynb").is_file()) \
        if (REPO / "solutions").is_dir() else []
    for lesson in lessons:
        nb = nbformat.read(str(REPO / "solutions" / lesson / f"{lesson}.ipynb"), as_version=4)
        if len(_code_exercises(nb)) >= 2:
            return lesson
    return lessons[0] if lessons else None


REAL = pick_real_lesson()
LESSONS = [SIM_LESSON] + ([REAL] if REAL else [])


def _solution_text(cell) -> str:
    lines = [line for line in cell.source.split("\n") if "BEGIN SOLUTION" not in line and "END SOLUTION" not in line]
    return "\n".join(lines)


def _python(source):
    return ast.parse(TransformerManager().transform_cell(source))


def _stored(source) -> set[str]:
    names = set()
    for node in ast.walk(_python(source)):
        if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            names.add(node.id)
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names |= {(a.asname or a.name).split(".")[0] for a in node.names}
    return names


def _loaded(source) -> set[str]:
    return {n.id for n in ast.walk(_python(source)) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)}


def real_answers(source, plan: str) -> dict[str, str]:
    """The sources a student with this plan writes into the course lesson's solution cells."""
    answers = {_meta(c)["grade_id"]: _solution_text(c) for c in source.cells if _meta(c).get("solution")}
    last = _code_exercises(source)[-1] if _code_exercises(source) else None
    if plan == "empty":
        return {}
    if plan == "partial" and last is not None:
        del answers[_meta(last)["grade_id"]]
    if plan == "raises" and last is not None:
        answers[_meta(last)["grade_id"]] = 'raise RuntimeError("broken on purpose")'
    return answers


def real_expected(source, plan: str) -> dict[str, float]:
    """Exact points of each test cell: a test fails when it reads a name the left-out exercise makes."""
    tests = [c for c in source.cells
             if c.cell_type == "code" and _meta(c).get("grade") and not _meta(c).get("solution")]
    if plan in ("empty", "broken"):
        return {_meta(c)["grade_id"]: 0.0 for c in tests}
    exercises = _code_exercises(source)
    missing = _stored(exercises[-1].source) if plan in ("partial", "raises") and exercises else set()
    position = {id(c): i for i, c in enumerate(source.cells)}
    after = position[id(exercises[-1])] if missing else len(source.cells)
    return {_meta(c)["grade_id"]: 0.0 if position[id(c)] > after and _loaded(c.source) & missing
            else float(_meta(c)["points"]) for c in tests}


def _written(nb):
    return [c for c in nb.cells if _meta(c).get("grade") and _meta(c).get("solution")]


# -- the term ---------------------------------------------------------------------------------------------

def participant(lesson: str, sid: str) -> int:
    """Moodle numbers the participants of each assignment anew."""
    return (4000 if lesson == SIM_LESSON else 5000) + int(sid[1:])


NOBODY = 99  # the participant number of an upload from someone not in the class list


def moodle_entries(course, lesson, students):
    """(full name, participant number, uploaded name, bytes) for each student's upload."""
    release = course.release(lesson)
    if lesson == SIM_LESSON:
        notebooks = {sid: to_bytes(hand_in(release, SIM_PLAN[sid])) for sid in SIM_PLAN}
    else:
        source = nbformat.read(str(REPO / "solutions" / lesson / f"{lesson}.ipynb"), as_version=4)
        notebooks = {sid: to_bytes(hand_in(release, real_answers(source, plan))) for sid, plan in REAL_PLAN.items()}
    notebooks[BROKEN] = b'{"cells": [ {"cell_type": "code", '  # a download that broke off
    entries = []
    for sid in students:
        if sid == MISSING or sid not in notebooks:
            continue
        name = f"{lesson} (1).ipynb" if sid == RENAMED else f"{lesson}.ipynb"
        entries.append((BY_ID[sid].full_name, participant(lesson, sid), name, notebooks[sid]))
        if sid == EXTRA_FILE:
            entries.append((BY_ID[sid].full_name, participant(lesson, sid), "my notes.txt", b"remember the deadline"))
    entries.append(("Frank Nobody", participant(lesson, f"s{NOBODY}"), f"{lesson}.ipynb", notebooks["s01"]))
    return entries, notebooks


def zip_name(lesson: str, late: bool = False) -> str:
    return f"INTRO-AI-{lesson}-{231 + LESSONS.index(lesson)}{' (late)' if late else ''}.zip"


def moodle_worksheet(path, lesson, submitted: set[str]):
    """Moodle's "Download grading worksheet" CSV: every participant, with the hand-in time or "-"."""
    lines = ['"Identifier","Full name","Email address","Status","Grade","Maximum Grade","Grade can be changed",'
             '"Last modified (submission)","Last modified (grade)","Feedback comments"']
    for s in CLASS:
        when = (LATE_MOODLE.get(s.id, ON_TIME_MOODLE) if s.id in submitted else "-")
        status = "Submitted for grading" if s.id in submitted else "No submission"
        lines.append(f'"Participant {participant(lesson, s.id)}","{s.full_name}",{s.id}@example.org,"{status}",,'
                     f'8.00,Yes,"{when}",-,')
    path.write_text("\ufeff" + "\n".join(lines) + "\n", encoding="utf-8")
    return path


def canvas_name(student_or_name) -> str:
    """Canvas's sortable name ("Last, First") squashed to word characters, lower case (content_zipper.rb)."""
    first, last = (student_or_name.first_name, student_or_name.last_name) if isinstance(student_or_name, Student) \
        else student_or_name.split(" ", 1)
    return re.sub(r"\W", "", f"{last}, {first}").lower()


def canvas_zip(path, entries, late: set[str]):
    """Canvas's "Download Submissions": flat, ``lastfirst[_late]_<user id>_<file id>_<file name>``."""
    by_name = {s.full_name: s for s in CLASS}
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for k, (full_name, number, filename, content) in enumerate(entries):
            student = by_name.get(full_name)
            flag = "_late" if student and student.id in late else ""
            z.writestr(f"{canvas_name(student or full_name)}{flag}_{number}_{91000 + k}_{filename}", content)
    return path


def classroom_zip(path, lesson, entries):
    """A Google Classroom assignment's Drive folder, downloaded: ``<folder>/<file> - First Last.ipynb``."""
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for full_name, _, filename, content in entries:
            stem, dot, ext = filename.rpartition(".")
            z.writestr(f"{lesson}/{stem} - {full_name}.{ext}", content)
    return path


@pytest.fixture(scope="module")
def term(tmp_path_factory):
    started = time.monotonic()
    course = Course(tmp_path_factory.mktemp("term") / "course", "c.Execute.timeout = 60\n" + ZONE_CONFIG)
    timings = {}
    # 1. the class list
    course.import_class(CLASS)
    for lesson in LESSONS:
        if lesson == SIM_LESSON:
            course.add_lesson(lesson, sim_source_notebook())
        else:
            course.add_lesson(lesson)
        course.nbgrader("db", "assignment", "add", lesson, f"--duedate={DUE}")
    # 3. what the LMS gives back: Moodle's zip (in folders) and worksheet for one lesson, Canvas's for the other
    on_time = [s.id for s in CLASS if s.id != LATE_STUDENT]
    collected, uploads = {}, {}
    for lesson in LESSONS:
        students = on_time if lesson == SIM_LESSON else [s.id for s in CLASS]
        entries, uploads[lesson] = moodle_entries(course, lesson, students)
        archive = course.root / "downloaded" / lesson / "archive"
        archive.mkdir(parents=True)
        if lesson == SIM_LESSON:
            moodle_zip(archive / zip_name(lesson), entries, folders=True)
            moodle_worksheet(archive / f"Grades-INTRO-AI-{lesson}-231.csv", lesson,
                             {sid for sid in students if sid != MISSING})
        else:
            canvas_zip(archive / zip_name(lesson), entries, late={CANVAS_LATE})
        collected[lesson] = course.nbgrader("zip_collect", lesson)
    # 4. grade the whole class, lesson by lesson
    autograde = {}
    for lesson in LESSONS:
        t = time.monotonic()
        autograde[lesson] = course.nbgrader("autograde", lesson, check=False)
        timings[f"autograde {lesson}"] = time.monotonic() - t
    # 5. the written answers, in the formgrader
    real_source = nbformat.read(str(REPO / "solutions" / REAL / f"{REAL}.ipynb"), as_version=4) if REAL else None
    real_written = [_meta(c)["grade_id"] for c in _written(real_source)] if REAL else []
    marks = {(SIM_LESSON, sid, "ex3-written"): score for sid, score in SIM_MARKS.items()}
    if REAL:
        points = {_meta(c)["grade_id"]: float(_meta(c)["points"]) for c in _written(real_source)}
        marks.update({(REAL, "s01", g): points[g] for g in real_written})
        marks.update({(REAL, "s02", g): 0.0 for g in real_written})
    with Formgrader(course) as formgrader:
        typed = 0
        for lesson in LESSONS:
            for submission in formgrader.submissions(lesson):
                for grade in formgrader.grades(submission["id"]):
                    key = (lesson, submission["student"], grade["name"])
                    if key in marks:
                        answer = formgrader.give(grade["id"], marks[key])
                        assert answer["manual_score"] == marks[key] and not answer["needs_manual_grade"]
                        typed += 1
        assert typed == len(marks)
    # 4 (cont.). feedback and grades for everybody
    for lesson in LESSONS:
        course.nbgrader("generate_feedback", lesson, check=False)
    course.nbgrader("export")
    # 6. the class report
    report = course.run("python", "-m", "grading.classreport")
    timings["total"] = time.monotonic() - started
    print(", ".join(f"{k}: {v:.0f} s" for k, v in timings.items()))
    return {"course": course, "collected": collected, "autograde": autograde, "uploads": uploads,
            "real_source": real_source, "marks": marks, "report": report}


def expected_scores(lesson, real_source, marks, late_done=False) -> dict[str, dict[str, float]]:
    out = {}
    if lesson == SIM_LESSON:
        for sid, answers in SIM_PLAN.items():
            if sid == LATE_STUDENT and not late_done:
                continue
            row = sim_expected(answers)
            row["ex3-written"] = float(marks.get((lesson, sid, "ex3-written"), 0.0))
            out[sid] = row
        out[BROKEN] = {"ex1-test": 0.0, "ex2-test": 0.0, "ex3-written": 0.0, "ex4-test": 0.0}
        return out
    for sid, plan in REAL_PLAN.items():
        row = real_expected(real_source, plan)
        for cell in _written(real_source):
            gid = _meta(cell)["grade_id"]
            row[gid] = float(marks.get((lesson, sid, gid), 0.0))
        out[sid] = row
    out[BROKEN] = {g: 0.0 for g in real_expected(real_source, "empty")} | {
        _meta(c)["grade_id"]: 0.0 for c in _written(real_source)}
    return out


def test_simclass_doctests():
    import doctest

    import simclass

    assert doctest.testmod(simclass).failed == 0


@pytest.mark.slow
def test_1_the_class_list_is_imported(term):
    from nbgrader.api import Gradebook

    with Gradebook(f"sqlite:///{term['course'].root / 'gradebook.db'}") as gb:
        assert {(s.id, s.first_name, s.last_name) for s in gb.students} == {
            (s.id, s.first_name, s.last_name) for s in CLASS}


@pytest.mark.slow
def test_3_zip_collect_puts_each_hand_in_in_place_and_names_what_it_left(term):
    course = term["course"]
    for lesson in LESSONS:
        handed = {sid for sid in term["uploads"][lesson] if sid != MISSING}
        if lesson == SIM_LESSON:
            handed.discard(LATE_STUDENT)
        found = {p.parts[-3] for p in (course.root / "submitted").glob(f"*/{lesson}/{lesson}.ipynb")}
        assert found == handed, lesson
        for sid in handed:  # byte for byte what the student uploaded, whatever its file name was
            got = (course.root / "submitted" / sid / lesson / f"{lesson}.ipynb").read_bytes()
            assert got == term["uploads"][lesson][sid], (lesson, sid)
        assert not (course.root / "submitted" / sid / lesson / "my notes.txt").exists()
        rows = read_csv(course.root / "downloaded" / lesson / "collect-report.csv")
        left = {r["file"]: r["problem"] for r in rows if not r["collected_as"]}
        folder = zip_name(lesson)[:-len(".zip")]
        nobody = f"Frank Nobody_{participant(lesson, f's{NOBODY}')}_assignsubmission_file"
        notes = f"{BY_ID[EXTRA_FILE].full_name}_{participant(lesson, EXTRA_FILE)}_assignsubmission_file"
        log = term["collected"][lesson].stderr
        assert "Due date of %s: Friday 7 March 2025, 16:00 Europe/Berlin" % lesson in log  # typed in Berlin time
        if lesson == SIM_LESSON:  # Moodle, "Download submissions in folders", and its grading worksheet
            assert set(left) == {f"{folder}/{nobody}/{lesson}.ipynb", f"{folder}/{notes}/my notes.txt"}
            nobody_problem = 'no student called "Frank Nobody" in the gradebook'
            [sheet] = [r for r in rows if r["file"].endswith(".csv")]
            assert sheet["collected_as"] == "hand-in times"
            # lateness from the worksheet's "Last modified (submission)", in the teacher's time zone
            assert ("Late: s05 handed in Saturday 8 March 2025, 10:00 Europe/Berlin, 18 hours after the due date"
                    in log)
            assert [r["student"] for r in rows if r["late"]] == ["s05"]
            stamps = {sid: datetime.fromisoformat(
                (course.root / "submitted" / sid / lesson / "timestamp.txt").read_text()) for sid in handed}
            assert stamps["s05"] == datetime(2025, 3, 8, 9, 0, tzinfo=timezone.utc)
            assert {stamps[sid] for sid in handed - {"s05"}} == {datetime(2025, 3, 7, 14, 12, tzinfo=timezone.utc)}
        else:  # Canvas: one flat folder, lower-case squashed names, "late" from Canvas
            ids = {re.sub(r"_9\d{4}_", "_<file id>_", f.split("/", 1)[1]) for f in left}
            assert {f.split("/", 1)[0] for f in left} == {folder}
            assert ids == {f"nobodyfrank_{participant(lesson, f's{NOBODY}')}_<file id>_{lesson}.ipynb",
                           f"{canvas_name(BY_ID[EXTRA_FILE])}_{participant(lesson, EXTRA_FILE)}_<file id>_my notes.txt"}
            nobody_problem = ('no student in the gradebook matches "nobodyfrank" (Canvas writes the last name and '
                              "first name as one word)")
            assert f"Late: {CANVAS_LATE} Canvas marks it late" in log
            assert f"submitted/{CANVAS_LATE}/{lesson}/timestamp.txt" in log  # what to do for nbgrader to count it
            assert [r["student"] for r in rows if r["late"]] == [CANVAS_LATE]
            assert not list((course.root / "submitted").glob(f"*/{lesson}/timestamp.txt"))  # Canvas gives no time
        assert sorted(left.values()) == [nobody_problem, "not a notebook (only .ipynb files are collected)"]
        assert ("Frank Nobody" if lesson == SIM_LESSON else "nobodyfrank") in log and "not collected" in log.lower()
        renamed = [r for r in rows if r["student"] == RENAMED and r["collected_as"]]
        assert renamed and "renamed" in renamed[0]["problem"]


@pytest.mark.slow
@pytest.mark.parametrize("lesson", LESSONS)
def test_4_every_student_gets_their_exact_score(term, lesson):
    course = term["course"]
    expected = expected_scores(lesson, term["real_source"], term["marks"])
    assert course.scores(lesson) == expected
    log = term["autograde"][lesson].stdout + term["autograde"][lesson].stderr
    failed = set(re.findall(r"for student '([^']+)'", log))
    assert failed == {BROKEN}, log[-3000:]  # only the broken download could not be graded
    for sid in expected:
        if sid != BROKEN:  # nothing in an honest class needs a grading note
            path = course.root / "autograded" / sid / lesson / f"{lesson}.ipynb"
            notes = nbformat.read(str(path), as_version=4).metadata.get("grading_notes")
            assert notes is None, (sid, notes)


@pytest.mark.slow
@pytest.mark.parametrize("lesson", LESSONS)
def test_4_feedback_for_every_graded_student_without_hidden_tests(term, lesson):
    course = term["course"]
    source = sim_source_notebook() if lesson == SIM_LESSON else term["real_source"]
    hidden = hidden_test_lines(source)
    assert hidden
    expected = expected_scores(lesson, term["real_source"], term["marks"])
    total = sum(float(_meta(c)["points"]) for c in source.cells if _meta(c).get("grade"))
    for sid, scores in expected.items():
        page = course.root / "feedback" / sid / lesson / f"{lesson}.html"
        if sid == BROKEN:
            assert not page.exists()
            continue
        text = visible_text(page)
        assert not [h for h in hidden if h in text], (sid, [h for h in hidden if h in text])
        score = sum(scores.values())
        assert f"{lesson} (Score: {round(score, 2)} / {round(total, 2)})" in text, sid


@pytest.mark.slow
def test_4_export_has_every_students_grade(term):
    course = term["course"]
    rows = {(r["assignment"], r["student_id"]): float(r["score"]) for r in read_csv(course.root / "grades.csv")}
    for lesson in LESSONS:
        expected = expected_scores(lesson, term["real_source"], term["marks"])
        for s in CLASS:
            want = sum(expected[s.id].values()) if s.id in expected else 0.0
            assert rows[(lesson, s.id)] == pytest.approx(want), (lesson, s.id)


@pytest.mark.slow
def test_6_the_class_report(term):
    course = term["course"]
    assert "Wrote" in term["report"].stdout
    page = (course.root / "reports" / "class-report.html").read_text(encoding="utf-8")
    assert page.count("data:image/png;base64,") == 2 * len(LESSONS)  # two charts per lesson
    rows = _attention(page)
    assert "missing notebook" in rows[(SIM_LESSON, MISSING)]
    assert "could not be read" in rows[(SIM_LESSON, BROKEN)]
    assert (SIM_LESSON, LATE_STUDENT) in rows and "missing notebook" in rows[(SIM_LESSON, LATE_STUDENT)]
    assert not {key for key in rows if key[1] in ("s01", "s02", "s03", "s13")}
    assert "late" in rows[(SIM_LESSON, "s05")] and "18 h after the due date" in rows[(SIM_LESSON, "s05")]
    assert "Frank Nobody" in page and "my notes.txt" in page  # what the LMS download had extra
    # the pass rates of the simulated lesson, worked out from what each student handed in
    table = re.search(rf"id='lesson-{SIM_LESSON}'>.*?</table>", page, re.S).group(0)
    shown = re.findall(r"<tr><td>([^<]+)</td><td>[\d.]+</td><td>([^<]+)</td></tr>", table)
    rates = []  # (share passed, hand-ins graded) in lesson order, "70% of 10" or "7 of 10 (70%)"
    for _, cell in shown:
        share, of = re.search(r"(\d+)%", cell).group(1), re.search(r"of (\d+)", cell).group(1)
        rates.append((int(share), int(of)))
    assert rates == [(70, 10), (50, 10), (50, 8), (50, 10)], shown
    assert "written" in shown[2][0]
    assert re.search(r"id='most-failed'>.*?<td>", page, re.S)


@pytest.mark.slow
def test_a_late_hand_in_is_collected_and_graded_alone(term):
    course = term["course"]
    lesson = SIM_LESSON
    before_scores = course.scores(lesson)
    before_files = {p: p.stat().st_mtime_ns for p in (course.root / "autograded").rglob("*") if p.is_file()}
    before_submitted = {p: p.stat().st_mtime_ns for p in (course.root / "submitted").rglob("*") if p.is_file()}
    # Moodle: "Download selected submissions" for the one late student; the first zip goes aside
    downloaded = course.root / "downloaded" / lesson
    (downloaded / "done").mkdir()
    for old in (downloaded / "archive").iterdir():
        shutil.move(str(old), downloaded / "done" / old.name)
    late = hand_in(course.release(lesson), SIM_PLAN[LATE_STUDENT])
    moodle_zip(downloaded / "archive" / zip_name(lesson, late=True),
               [(BY_ID[LATE_STUDENT].full_name, participant(lesson, LATE_STUDENT), f"{lesson}.ipynb", to_bytes(late))])
    # ... and the grading worksheet again, now with the late student's time
    handed = {sid for sid in term["uploads"][lesson] if sid != MISSING}
    moodle_worksheet(downloaded / "archive" / f"Grades-INTRO-AI-{lesson}-231.csv", lesson, handed)
    collect = course.nbgrader("zip_collect", lesson, "--force")
    assert (f"Late: {LATE_STUDENT} handed in Sunday 9 March 2025, 08:30 Europe/Berlin, 1 day 16 hours 30 minutes "
            "after the due date") in collect.stderr
    stamp = (course.root / "submitted" / LATE_STUDENT / lesson / "timestamp.txt").read_text()
    assert datetime.fromisoformat(stamp) == datetime(2025, 3, 9, 7, 30, tzinfo=timezone.utc)
    # the report keeps the first run's rows (the unmatched files) and adds this run's
    rows = read_csv(downloaded / "collect-report.csv")
    runs = list(dict.fromkeys(r["run"] for r in rows))
    assert len(runs) == 2
    assert any("Frank Nobody" in r["file"] and not r["collected_as"] for r in rows if r["run"] == runs[0])
    [again] = [r for r in rows if r["run"] == runs[1] and r["collected_as"] == f"{lesson}.ipynb"]
    assert (again["student"], again["late"]) == (LATE_STUDENT, "1 day 16 hours 30 minutes after the due date")
    course.nbgrader("autograde", lesson, "--student", LATE_STUDENT)
    with Formgrader(course) as formgrader:
        [sub] = [s for s in formgrader.submissions(lesson) if s["student"] == LATE_STUDENT]
        [written] = [g for g in formgrader.grades(sub["id"]) if g["name"] == "ex3-written"]
        formgrader.give(written["id"], LATE_MARK)
    before_feedback = {p: p.stat().st_mtime_ns for p in (course.root / "feedback").rglob("*") if p.is_file()}
    course.nbgrader("generate_feedback", lesson, "--student", LATE_STUDENT)
    course.nbgrader("export")
    after = course.scores(lesson)
    assert {s: v for s, v in after.items() if s != LATE_STUDENT} == before_scores
    marks = {**term["marks"], (lesson, LATE_STUDENT, "ex3-written"): LATE_MARK}
    assert after[LATE_STUDENT] == expected_scores(lesson, term["real_source"], marks, late_done=True)[LATE_STUDENT]
    for path, mtime in before_files.items():  # nobody else was graded again
        assert path.stat().st_mtime_ns == mtime, path
    for path, mtime in before_submitted.items():  # nor collected again
        assert path.stat().st_mtime_ns == mtime, path
    for path, mtime in before_feedback.items():  # nor given new feedback
        assert path.stat().st_mtime_ns == mtime, path
    page = course.root / "feedback" / LATE_STUDENT / lesson / f"{lesson}.html"
    total = sum(after[LATE_STUDENT].values())
    assert f"{lesson} (Score: {round(total, 2)} / 8.0)" in visible_text(page)
    grades = {(r["assignment"], r["student_id"]): float(r["score"]) for r in read_csv(course.root / "grades.csv")}
    assert grades[(lesson, LATE_STUDENT)] == pytest.approx(total)
    course.run("python", "-m", "grading.classreport", lesson)
    rows = _attention((course.root / "reports" / "class-report.html").read_text(encoding="utf-8"))
    assert "late" in rows[(lesson, LATE_STUDENT)] and "1 d 16 h 30 min" in rows[(lesson, LATE_STUDENT)]
    assert "missing notebook" not in rows[(lesson, LATE_STUDENT)]


@pytest.mark.slow
def test_3_a_google_classroom_class_is_collected_too(tmp_path):
    """A second class, whose teacher hands the lesson out in Google Classroom (no grading: the same steps)."""
    course = Course(tmp_path / "classroom", ZONE_CONFIG)
    course.import_class(CLASS)
    course.add_lesson(SIM_LESSON, sim_source_notebook())
    entries, uploads = moodle_entries(course, SIM_LESSON, [s.id for s in CLASS])
    archive = course.root / "downloaded" / SIM_LESSON / "archive"
    archive.mkdir(parents=True)
    classroom_zip(archive / f"{SIM_LESSON}-20250307T150000Z-001.zip", SIM_LESSON, entries)
    result = course.nbgrader("zip_collect", SIM_LESSON)
    handed = {sid for sid in uploads if sid != MISSING}
    found = {p.parts[-3] for p in (course.root / "submitted").glob(f"*/{SIM_LESSON}/{SIM_LESSON}.ipynb")}
    assert found == handed
    for sid in handed:
        got = (course.root / "submitted" / sid / SIM_LESSON / f"{SIM_LESSON}.ipynb").read_bytes()
        assert got == uploads[sid], sid
    rows = read_csv(course.root / "downloaded" / SIM_LESSON / "collect-report.csv")
    left = {r["file"].rsplit("/", 1)[1]: r["problem"] for r in rows if not r["collected_as"]}
    assert left == {f"{SIM_LESSON} - Frank Nobody.ipynb": 'no student called "Frank Nobody" in the gradebook',
                    f"my notes - {BY_ID[EXTRA_FILE].full_name}.txt": "not a notebook (only .ipynb files are collected)"}
    [renamed] = [r for r in rows if r["student"] == RENAMED]
    assert renamed["file"].endswith(f"{SIM_LESSON} (1) - {BY_ID[RENAMED].full_name}.ipynb")
    assert renamed["problem"] == f"renamed: collected as {SIM_LESSON}.ipynb"
    assert "Frank Nobody" in result.stderr
    assert not list((course.root / "submitted").glob("*/*/timestamp.txt"))  # Classroom's folder has no times


def _attention(page) -> dict[tuple[str, str], str]:
    return {(m.group(2), m.group(1)): html.unescape(m.group(3)) for m in re.finditer(
        r"<tr><td>[^<]*<br><span class='muted'>([^<]+)</span></td><td>([^<]*)</td><td>(.*?)</td></tr>", page)}


