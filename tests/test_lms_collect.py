"""Whose hand-in each file of an LMS download is, and when it came (the zip_collect plugin's rules).

The names and times are checked on their own; a few runs of the real ``nbgrader zip_collect`` check
the exit code, the log and the report. The whole term, with grading, is in tests/test_term.py.
"""

import csv
import doctest
import os
import subprocess
import sys
import zipfile
from datetime import datetime, timezone
from pathlib import Path

import pytest
from dateutil import tz

from grading import lms_collect
from grading.lms_collect import (
    COLUMNS, find_owner, find_student_by_name, identify, late_by, parse_moodle_time, plan_collection,
    read_grading_worksheet, show_time, teacher_zone,
)

REPO = Path(__file__).resolve().parents[1]
STUDENTS = [("s01", "Ada", "Lovelace"), ("s02", "Zoë", "Ölund"), ("s03", "Mary-Jane", "O'Neil"),
            ("s04", "Li", "Wei"), ("s05", "Sam", "Lee"), ("s06", "Sam", "Lee"), ("s07", "Jan", "de Vries")]
BERLIN = tz.gettz("Europe/Berlin")


def test_doctests():
    assert doctest.testmod(lms_collect).failed == 0


def test_moodle_names_in_folders_and_flat():
    assert find_owner("Course-Lesson-12/Ada Lovelace_4001_assignsubmission_file/l.ipynb", STUDENTS) == \
        ("s01", "l.ipynb", "")
    # Moodle before 4.x ended the folder with an underscore
    assert find_owner("Ada Lovelace_4001_assignsubmission_file_/l.ipynb", STUDENTS) == ("s01", "l.ipynb", "")
    assert find_owner("Ada Lovelace_4001_assignsubmission_file_l.ipynb", STUDENTS) == ("s01", "l.ipynb", "")
    # a student's own file name may have underscores; the name part cannot (Moodle makes them spaces)
    assert find_owner("Ada Lovelace_4001_assignsubmission_file_my_l.ipynb", STUDENTS) == ("s01", "my_l.ipynb", "")
    found = identify("z/Ada Lovelace_4001_assignsubmission_file/l.ipynb", STUDENTS)
    assert (found.platform, found.participant, found.late) == ("Moodle", "4001", False)


def test_canvas_names_with_and_without_late():
    # content_zipper.rb: sortable name squashed to word characters, lower case; "late" before the user id
    on_time = identify("submissions/lovelaceada_4001_90001_l.ipynb", STUDENTS)
    assert (on_time.student, on_time.uploaded, on_time.platform, on_time.late) == ("s01", "l.ipynb", "Canvas", False)
    late = identify("lovelaceada_late_4001_90002_l.ipynb", STUDENTS)
    assert (late.student, late.uploaded, late.late) == ("s01", "l.ipynb", True)
    # accents kept (Canvas keeps letters), hyphens and apostrophes dropped, either name first
    assert find_owner("ölundzoë_4002_90003_l.ipynb", STUDENTS) == ("s02", "l.ipynb", "")
    assert find_owner("oneilmaryjane_late_4003_90004_l.ipynb", STUDENTS) == ("s03", "l.ipynb", "")
    assert find_owner("devriesjan_4007_90005_my_l-1.ipynb", STUDENTS) == ("s07", "my_l-1.ipynb", "")
    # a class list typed without accents still finds her
    assert find_owner("olundzoe_4002_90006_l.ipynb", [("x2", "Zoe", "Olund")]) == ("x2", "l.ipynb", "")
    assert find_owner("olundzoe_4002_90006_l.ipynb", STUDENTS) == ("s02", "l.ipynb", "")


def test_canvas_names_that_say_nobody_are_not_guessed():
    sid, _, problem = find_owner("hoppergrace_late_4009_90007_l.ipynb", STUDENTS)
    assert sid is None and '"hoppergrace"' in problem and "one word" in problem
    sid, _, problem = find_owner("leesam_4005_90008_l.ipynb", STUDENTS)
    assert sid is None and "2 students are called" in problem
    for anonymous in ("late_4005_90009_l.ipynb", "4005_90009_l.ipynb", "anon_4005_90009_l.ipynb"):
        found = identify(anonymous, STUDENTS)
        assert found.student is None and "anonymous grading" in found.problem, anonymous
    assert identify("late_4005_90009_l.ipynb", STUDENTS).late


def test_google_classroom_flat_names():
    assert find_owner("Lesson 3/l - Ada Lovelace.ipynb", STUDENTS) == ("s01", "l.ipynb", "")
    assert find_owner("l - Mary-Jane O'Neil.ipynb", STUDENTS) == ("s03", "l.ipynb", "")
    assert find_owner("sim-basics - Zoe Olund.ipynb", STUDENTS) == ("s02", "sim-basics.ipynb", "")
    assert find_owner("Li Wei - l.ipynb", STUDENTS) == ("s04", "l.ipynb", "")  # the name first
    assert find_owner("l - Ada Lovelace (1).ipynb", STUDENTS) == ("s01", "l.ipynb", "")  # Drive's second copy
    assert identify("l - Ada Lovelace.ipynb", STUDENTS).platform == "Google Classroom"
    sid, _, problem = find_owner("l - Grace Hopper.ipynb", STUDENTS)
    assert sid is None and problem == 'no student called "Grace Hopper" in the gradebook'
    sid, _, problem = find_owner("l - Sam Lee.ipynb", STUDENTS)
    assert sid is None and "2 students are called" in problem


def test_names_match_in_either_order_with_any_case_accents_and_punctuation():
    assert find_student_by_name("zoë ölund", STUDENTS) == ("s02", "")
    assert find_student_by_name("Ölund Zoë", STUDENTS) == ("s02", "")
    assert find_student_by_name("Zoe Olund", STUDENTS) == ("s02", "")
    assert find_student_by_name("Mary-Jane ONeil", STUDENTS) == ("s03", "")  # Moodle may drop the '
    assert find_student_by_name("Wei  Li", STUDENTS) == ("s04", "")
    assert find_student_by_name("Jan de Vries", STUDENTS) == ("s07", "")


def test_names_that_match_nobody_or_two_students_are_not_guessed():
    sid, problem = find_student_by_name("Sam Lee", STUDENTS)
    assert sid is None and "2 students are called" in problem and "s05, s06" in problem
    # without accents, two names can become one: never a guess
    sid, problem = find_student_by_name("Rene Roy", [("a", "René", "Roy"), ("b", "Rene", "Röy")])
    assert sid is None
    sid, problem = find_student_by_name("Participant", STUDENTS)
    assert sid is None and "blind marking" in problem
    sid, problem = find_owner("random upload.ipynb", STUDENTS)[0::2]
    assert sid is None and "does not say whose it is" in problem
    for form in ("Moodle", "Canvas", "Google Classroom", "folder per student"):
        assert form in problem


def test_a_folder_per_student_named_by_id_or_name():
    assert find_owner("Student Work/s04/l.ipynb", STUDENTS) == ("s04", "l.ipynb", "")
    assert find_owner("Student Work/Ada Lovelace/Lesson 2/l.ipynb", STUDENTS) == ("s01", "Lesson 2/l.ipynb", "")
    # file names that look like Canvas's or Classroom's do not hide the folder's owner
    assert find_owner("Student Work/s04/2_3_l.ipynb", STUDENTS) == ("s04", "2_3_l.ipynb", "")
    assert find_owner("Student Work/s04/l - final.ipynb", STUDENTS) == ("s04", "l - final.ipynb", "")


def test_every_file_gets_a_decision():
    files = [
        "z/Ada Lovelace_1_assignsubmission_file/l.ipynb",
        "z/Ada Lovelace_1_assignsubmission_file/l (1).ipynb",  # an older copy: the exact name wins
        "z/Zoë Ölund_2_assignsubmission_file/Copy of l.ipynb",  # renamed, but her only notebook
        "z/Li Wei_4_assignsubmission_file/a.ipynb",
        "z/Li Wei_4_assignsubmission_file/b.ipynb",  # two renamed notebooks: which one?
        "z/Jan de Vries_7_assignsubmission_file/notes.pdf",
        "z/Grace Hopper_9_assignsubmission_file/l.ipynb",
    ]
    rows = {f.split("/", 1)[1]: (sid, name, problem) for f, sid, name, problem in
            plan_collection(files, STUDENTS, ["l.ipynb"])}
    assert rows["Ada Lovelace_1_assignsubmission_file/l.ipynb"] == ("s01", "l.ipynb", "")
    assert rows["Ada Lovelace_1_assignsubmission_file/l (1).ipynb"][1] == ""
    assert "extra notebook" in rows["Ada Lovelace_1_assignsubmission_file/l (1).ipynb"][2]
    assert rows["Zoë Ölund_2_assignsubmission_file/Copy of l.ipynb"] == (
        "s02", "l.ipynb", "renamed: collected as l.ipynb")
    for f in ("a.ipynb", "b.ipynb"):
        sid, name, problem = rows[f"Li Wei_4_assignsubmission_file/{f}"]
        assert (sid, name) == ("s04", "") and "2 notebooks, none named l.ipynb" in problem
    assert rows["Jan de Vries_7_assignsubmission_file/notes.pdf"] == (
        "s07", "", "not a notebook (only .ipynb files are collected)")
    assert rows["Grace Hopper_9_assignsubmission_file/l.ipynb"] == (
        "", "", 'no student called "Grace Hopper" in the gradebook')


# -- times ----------------------------------------------------------------------------------------------

def test_moodle_times_are_read_in_the_teachers_time_zone():
    # userdate() with strftimedaydatetime: "%A, %d %B %Y, %I:%M %p", day and hour without leading zeros
    assert parse_moodle_time("Friday, 7 March 2025, 4:00 PM", BERLIN) == datetime(
        2025, 3, 7, 15, 0, tzinfo=timezone.utc)
    assert parse_moodle_time("Sunday, 9 March 2025, 12:05 AM", BERLIN) == datetime(
        2025, 3, 8, 23, 5, tzinfo=timezone.utc)
    assert parse_moodle_time("Monday, 10 March 2025, 12:30 PM", timezone.utc).hour == 12
    assert parse_moodle_time("Freitag, 7. März 2025, 16:00", BERLIN) == datetime(2025, 3, 7, 15, 0, tzinfo=timezone.utc)
    summer = datetime(2025, 7, 1, 14, 0, tzinfo=timezone.utc)
    assert parse_moodle_time("2025-07-01 16:00", BERLIN) == summer
    assert parse_moodle_time("-", BERLIN) is None and parse_moodle_time("", BERLIN) is None
    with pytest.raises(ValueError, match="not a date this tool can read"):
        parse_moodle_time("vendredi 7 mars 2025, 16:00", BERLIN)
    with pytest.raises(ValueError, match="not a real date"):
        parse_moodle_time("Friday, 31 February 2025, 4:00 PM", BERLIN)


WORKSHEET = (
    '\ufeff"Identifier","Full name","Email address","Status","Grade","Maximum Grade","Grade can be changed",'
    '"Last modified (submission)","Last modified (grade)","Feedback comments"\n'
    '"Participant 4001","Ada Lovelace",ada@example.org,"Submitted for grading",,10.00,Yes,'
    '"Friday, 7 March 2025, 3:59 PM",-,\n'
    '"Participant 4012","Raj Patel",raj@example.org,"Submitted for grading - 1 day 16 hours late",,10.00,Yes,'
    '"Sunday, 9 March 2025, 8:30 AM",-,\n'
    '"Participant 4010","Sam Lee",sam@example.org,"No submission",,10.00,Yes,-,-,\n'
    '"Participant 4013","Eve Smith",eve@example.org,"Submitted for grading",,10.00,Yes,"sometime in March",-,\n'
)


def test_the_grading_worksheet_gives_each_participants_time():
    times = read_grading_worksheet(WORKSHEET, BERLIN)
    assert times["4001"] == datetime(2025, 3, 7, 14, 59, tzinfo=timezone.utc)
    assert times["name:raj patel"] == times["4012"] == datetime(2025, 3, 9, 7, 30, tzinfo=timezone.utc)
    assert times["4010"] is None
    assert "4013" not in times and times["__problems__"] == [
        'Participant 4013: "sometime in March" is not a date this tool can read (it reads "Friday, 7 March 2025, '
        '4:00 PM", "Freitag, 7. März 2025, 16:00" and "2025-03-07 16:00")']
    assert read_grading_worksheet("id,first_name,last_name\ns01,Ada,Lovelace\n", BERLIN) is None  # a class list


def test_lateness_and_times_in_plain_words():
    assert late_by(145800.0) == "1 day 16 hours 30 minutes"
    assert late_by(2 * 86400 + 3600) == "2 days 1 hour"
    assert late_by(20) == "0 minutes"
    due = datetime(2025, 3, 7, 15, 0)  # nbgrader stores due dates in UTC, without a zone
    assert show_time(due, BERLIN, "Europe/Berlin") == "Friday 7 March 2025, 16:00 Europe/Berlin"
    assert show_time(due, tz.gettz("America/New_York"), "America/New_York") == (
        "Friday 7 March 2025, 10:00 America/New_York")
    with pytest.raises(ValueError, match='"Europe/Berln" is not a time zone this computer knows'):
        teacher_zone("Europe/Berln")


# -- through nbgrader zip_collect ---------------------------------------------------------------------------

LESSON = "l1"
CLASS = [("s01", "Ada", "Lovelace"), ("s03", "Mary-Jane", "O'Neil"), ("s12", "Raj", "Patel")]


@pytest.fixture
def course(tmp_path):
    """A course folder with the repo's config, three students and lesson l1 due 7 March 16:00 Berlin time."""
    from nbgrader.api import Gradebook

    root = tmp_path / "course"
    root.mkdir()
    config = (REPO / "nbgrader_config.py").read_text(encoding="utf-8")
    (root / "nbgrader_config.py").write_text(config + '\nc.NbGraderAPI.timezone = "Europe/Berlin"\n', encoding="utf-8")
    with Gradebook(f"sqlite:///{root / 'gradebook.db'}", "intro-to-ai") as gb:
        for sid, first, last in CLASS:
            gb.add_student(sid, first_name=first, last_name=last)
        gb.add_assignment(LESSON, duedate=datetime(2025, 3, 7, 15, 0))
    (root / "notebooks" / LESSON).mkdir(parents=True)
    (root / "notebooks" / LESSON / f"{LESSON}.ipynb").write_text("{}", encoding="utf-8")
    (root / "downloaded" / LESSON / "archive").mkdir(parents=True)
    return root


def zip_collect(root, *args):
    env = {**os.environ, "PATH": os.pathsep.join([str(Path(sys.executable).parent), os.environ.get("PATH", "")]),
           "JUPYTER_CONFIG_DIR": str(root / ".jupyter")}
    return subprocess.run([sys.executable, "-m", "nbgrader", "zip_collect", LESSON, *args], cwd=root, env=env,
                          capture_output=True, text=True, timeout=300)


def put_zip(root, name, entries: dict[str, bytes]):
    with zipfile.ZipFile(root / "downloaded" / LESSON / "archive" / name, "w") as z:
        for entry, data in entries.items():
            z.writestr(entry, data)


def report(root):
    with open(root / "downloaded" / LESSON / "collect-report.csv", newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


@pytest.mark.slow
def test_a_zip_that_gives_nothing_fails_and_says_what_names_it_reads(course):
    put_zip(course, "export.zip", {"export/Lesson one.ipynb": b"{}", "export/notes.txt": b"x"})
    result = zip_collect(course)
    assert result.returncode != 0
    assert "Nothing was collected from downloaded/l1/archive/" in result.stderr
    assert "Canvas's \"lastnamefirstname_1234_5678_file\"" in result.stderr and "Google Classroom" in result.stderr
    assert "collect-report.csv" in result.stderr
    assert not (course / "submitted").exists()
    empty = course / "downloaded" / LESSON / "archive" / "export.zip"
    empty.unlink()
    result = zip_collect(course, "--force")
    assert result.returncode != 0 and "there are no files in" in result.stderr and "unopened" in result.stderr


@pytest.mark.slow
def test_canvas_late_flag_moodle_worksheet_times_and_a_report_that_keeps_every_run(course):
    # Canvas: one on time, one it counts late; a file of someone not in the class
    put_zip(course, "submissions.zip", {
        "lovelaceada_4001_90001_l1.ipynb": b'{"ada": 1}',
        "oneilmaryjane_late_4003_90002_l1-1.ipynb": b'{"mj": 1}',
        "hoppergrace_4009_90003_l1.ipynb": b"{}",
    })
    first = zip_collect(course)
    assert first.returncode == 0, first.stderr
    assert (course / "submitted" / "s03" / LESSON / f"{LESSON}.ipynb").read_bytes() == b'{"mj": 1}'
    assert "Due date of l1: Friday 7 March 2025, 16:00 Europe/Berlin" in first.stderr
    assert "Late: s03 Canvas marks it late" in first.stderr and "submitted/s03/l1/timestamp.txt" in first.stderr
    rows = report(course)
    assert list(rows[0]) == COLUMNS
    by_file = {r["file"].split("/")[-1]: r for r in rows}
    assert by_file["oneilmaryjane_late_4003_90002_l1-1.ipynb"]["late"].startswith("Canvas marks it late")
    assert by_file["lovelaceada_4001_90001_l1.ipynb"]["late"] == ""
    assert "hoppergrace" in by_file["hoppergrace_4009_90003_l1.ipynb"]["problem"]
    # Raj hands in late through Moodle; the grading worksheet beside the zip has the time
    done = course / "downloaded" / LESSON / "done"
    done.mkdir()
    (course / "downloaded" / LESSON / "archive" / "submissions.zip").rename(done / "submissions.zip")
    put_zip(course, "INTRO-AI-l1-7 (late).zip", {"Raj Patel_4012_assignsubmission_file/l1.ipynb": b'{"raj": 1}'})
    (course / "downloaded" / LESSON / "archive" / "Grades-INTRO-AI-l1-7.csv").write_text(WORKSHEET, encoding="utf-8")
    second = zip_collect(course, "--force")
    assert second.returncode == 0, second.stderr
    assert "Late: s12 handed in Sunday 9 March 2025, 08:30 Europe/Berlin, 1 day 16 hours 30 minutes after " \
           "the due date" in second.stderr
    stamp = (course / "submitted" / "s12" / LESSON / "timestamp.txt").read_text()
    assert datetime.fromisoformat(stamp) == datetime(2025, 3, 9, 7, 30, tzinfo=timezone.utc)
    assert (course / "submitted" / "s01" / LESSON / f"{LESSON}.ipynb").read_bytes() == b'{"ada": 1}'  # untouched
    rows = report(course)
    runs = list(dict.fromkeys(r["run"] for r in rows))
    assert len(runs) == 2 and all(run.endswith("Europe/Berlin") for run in runs)
    first_run = [r for r in rows if r["run"] == runs[0]]
    assert len(first_run) == 3 and any("hoppergrace" in r["problem"] for r in first_run)  # still listed
    late_row = next(r for r in rows if r["student"] == "s12")
    assert late_row["handed_in"] == "Sunday 9 March 2025, 08:30 Europe/Berlin"
    assert late_row["late"] == "1 day 16 hours 30 minutes after the due date"
    sheet = next(r for r in rows if r["file"].endswith(".csv"))
    assert sheet["collected_as"] == "hand-in times" and sheet["problem"] == ""


def test_a_report_in_the_old_columns_is_kept_under_the_new_ones(tmp_path):
    path = tmp_path / "collect-report.csv"
    path.write_text('file,student,collected_as,problem\nz/a.ipynb,,,"no student called ""A"" in the gradebook"\n',
                    encoding="utf-8")
    lms_collect.LmsCollector._append_report(None, path, [["now", "z/b.ipynb", "s01", "l.ipynb", "", "", ""]])
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert [(r["run"], r["file"], r["problem"]) for r in rows] == [
        ("earlier run", "z/a.ipynb", 'no student called "A" in the gradebook'), ("now", "z/b.ipynb", "")]
