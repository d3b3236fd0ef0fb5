"""Collect hand-ins downloaded from an LMS: ``nbgrader zip_collect`` with the LMS's own file names.

:class:`LmsCollector` (``c.ZipCollectApp.collector_plugin``) reads the names these downloads give
each file (the forms below are the ones the tests use):

* Moodle, "Download all submissions" (mod/assign/classes/downloader.php): the student's full name
  (any "_" turned into a space) and the assignment's participant number, with "Download
  submissions in folders" (the default since Moodle 3.1) or without it::

      Ada Lovelace_4001_assignsubmission_file/sim-basics.ipynb
      Ada Lovelace_4001_assignsubmission_file_sim-basics.ipynb

* Canvas, "Download Submissions" (app/models/content_zipper.rb): one flat folder; the sortable name
  ("Lovelace, Ada") squashed to letters and digits and lower-cased, ``late`` when Canvas counts the
  hand-in late, the Canvas user id, the file's id, then the file's name::

      lovelaceada_4001_91234_sim-basics.ipynb
      lovelaceada_late_4001_91235_sim-basics.ipynb

  With anonymous grading Canvas leaves the name out (``late_4001_91235_...``): such files are not
  guessed.

* Google Classroom, the assignment's Drive folder downloaded as a zip: the student's name after
  " - " (``sim-basics - Ada Lovelace.ipynb``; "Ada Lovelace - sim-basics.ipynb" works too).

* Any other LMS: one folder per student, named after the student's id or full name.

The numbers change from one assignment to the next, so the *name* is matched against the students in
the gradebook (imported with ``nbgrader db student import``): "first last" or "last first", any
case, with or without accents, hyphens and apostrophes; two students with the same name are never
guessed. Lateness comes from the LMS: Canvas's ``late``, and for Moodle, whose zip has no times, the
"grading worksheet" CSV put next to the zip (its "Last modified (submission)" column, in the
teacher's time zone). Every file is accounted for: a notebook saved under another name
("sim-basics (1).ipynb") is collected when it is the student's only one, and each run adds its rows
to ``downloaded/<lesson>/collect-report.csv``, so earlier runs stay listed.

>>> students = [("s01", "Ada", "Lovelace"), ("s02", "Alan", "Turing")]
>>> find_owner("Ada Lovelace_1234567_assignsubmission_file/lesson.ipynb", students)
('s01', 'lesson.ipynb', '')
>>> find_owner("turingalan_late_4002_777_lesson.ipynb", students)
('s02', 'lesson.ipynb', '')
>>> find_owner("lesson - Ada Lovelace.ipynb", students)
('s01', 'lesson.ipynb', '')
>>> find_owner("Grace Hopper_99_assignsubmission_file_lesson.ipynb", students)[2]
'no student called "Grace Hopper" in the gradebook'
"""

from __future__ import annotations

import csv
import io
import os
import re
import unicodedata
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

from nbgrader.plugins import FileNameCollectorPlugin
from traitlets import Unicode

MOODLE_FOLDER = re.compile(r"^(?P<name>[^_]+)_(?P<number>\d+)_assignsubmission_file_?$")
MOODLE_FILE = re.compile(r"^(?P<name>[^_]+)_(?P<number>\d+)_assignsubmission_file_(?P<file>.+)$")
# Canvas keeps only "word" characters of the name (letters, digits, "_") and lower-cases it all.
CANVAS_FILE = re.compile(r"^(?:(?P<name>[^\W_]+)_)?(?:(?P<late>late)_)?(?P<user>\d+)_(?P<attachment>\d+)_(?P<file>.+)$")
DRIVE_COPY = re.compile(r"\s*\(\d+\)$")  # Drive's "name (1)" for a second file of the same name

EXPECTED = ('Moodle\'s "Full Name_1234_assignsubmission_file", Canvas\'s "lastnamefirstname_1234_5678_file", '
            'Google Classroom\'s "file - First Last", or one folder per student named with the id or full name')

WORKSHEET_ID, WORKSHEET_NAME, WORKSHEET_TIME = "Identifier", "Full name", "Last modified (submission)"
COLUMNS = ["run", "file", "student", "collected_as", "problem", "handed_in", "late"]
HAND_IN_TIMES = "hand-in times"  # what a grading worksheet is "collected as" in the report

MONTHS = {name: i + 1 for names in (
    "january february march april may june july august september october november december",
    "jan feb mar apr may jun jul aug sep oct nov dec",
    "januar februar märz april mai juni juli august september oktober november dezember",
) for i, name in enumerate(names.split())}
MOODLE_TIME = re.compile(r"(?P<day>\d{1,2})\.?\s+(?P<month>[^\W\d_]+)\.?\s+(?P<year>\d{4}),?\s+"
                         r"(?P<hour>\d{1,2}):(?P<minute>\d{2})(?::(?P<second>\d{2}))?\s*(?P<ampm>[AaPp]\.?[Mm]\.?)?")
ISO_TIME = re.compile(r"(?P<year>\d{4})-(?P<month>\d{1,2})-(?P<day>\d{1,2})[ T](?P<hour>\d{1,2}):(?P<minute>\d{2})"
                      r"(?::(?P<second>\d{2}))?")


# -- names -------------------------------------------------------------------------------------------

def _plain(text: str) -> str:
    return " ".join(unicodedata.normalize("NFKC", text).casefold().split())


def _loose(text: str) -> str:
    # LMSs drop punctuation and spaces from names (Canvas keeps letters and digits only)
    return "".join(ch for ch in _plain(text) if ch.isalnum())


def _bare(text: str) -> str:
    # the same without accents: "Zoe Olund" for "Zoë Ölund" when a list was typed without them
    return "".join(ch for ch in unicodedata.normalize("NFKD", _loose(text)) if not unicodedata.combining(ch))


def _names(first: str | None, last: str | None) -> list[str]:
    first, last = (first or "").strip(), (last or "").strip()
    return [n for n in {f"{first} {last}", f"{last} {first}", f"{last}, {first}"} if n.strip(" ,")]


def find_student_by_name(name: str, students) -> tuple[str | None, str]:
    """The id of the one student called ``name`` (and "" as the problem), or None and why not."""
    for key in (_plain, _loose, _bare):
        wanted = key(name)
        if not wanted:
            break
        ids = sorted({sid for sid, first, last in students if any(key(n) == wanted for n in _names(first, last))})
        if len(ids) == 1:
            return ids[0], ""
        if len(ids) > 1:
            return None, f'{len(ids)} students are called "{name}" ({", ".join(ids)}): copy this file by hand'
    if _plain(name) == "participant":
        return None, "the download is anonymous (blind marking): reveal identities in Moodle, then download again"
    return None, f'no student called "{name}" in the gradebook'


@dataclass
class Found:
    """Whose a downloaded file is, as far as its name tells."""

    student: str | None
    uploaded: str  # the file's name as the student uploaded it (its path inside their folder)
    problem: str = ""
    platform: str = ""  # "Moodle", "Canvas", "Google Classroom", "folder"
    participant: str = ""  # Moodle's participant number (the grading worksheet's "Participant 4001")
    late: bool = False  # Canvas counts it late


def identify(relpath: str, students) -> Found:
    """Whose hand-in the file at ``relpath`` (its path inside the download) is; see the module docs."""
    parts = [p for p in Path(relpath).parts if p not in ("", ".")]
    if not parts:
        return Found(None, relpath, "empty path")
    moodle = _moodle(parts, students)
    if moodle is not None:
        return moodle
    # Canvas and Google Classroom put the name in the file's name; a folder per student may still
    # hold a file whose name looks like theirs, so a name that matches nobody waits for the folders.
    guess = _canvas(parts[-1], students) or _classroom(parts[-1], students)
    if guess is not None and guess.student:
        return guess
    return _by_folder(parts, students) or guess or Found(
        None, parts[-1], f"its name does not say whose it is (expected {EXPECTED})")


def _moodle(parts: list[str], students) -> Found | None:
    flat = MOODLE_FILE.match(parts[-1])
    if flat:
        sid, problem = find_student_by_name(flat["name"], students)
        return Found(sid, flat["file"], problem, "Moodle", flat["number"])
    for i, part in enumerate(parts[:-1]):
        folder = MOODLE_FOLDER.match(part)
        if folder:
            sid, problem = find_student_by_name(folder["name"], students)
            return Found(sid, "/".join(parts[i + 1:]), problem, "Moodle", folder["number"])
    return None


def _canvas(last: str, students) -> Found | None:
    canvas = CANVAS_FILE.match(last)
    if not canvas:
        return None
    name, late = canvas["name"] or "", bool(canvas["late"])
    if name == "late" and not late:  # anonymous and late: "late_4001_..."
        name, late = "", True
    if not name or name in ("anon", "anonymous"):
        return Found(None, canvas["file"], "Canvas left the name out (anonymous grading): switch anonymous "
                     "grading off for this assignment, then download again", "Canvas", late=late)
    sid, problem = find_student_by_name(name, students)
    if sid is None and problem.startswith("no student"):
        problem = (f'no student in the gradebook matches "{name}" (Canvas writes the last name and '
                   "first name as one word)")
    return Found(sid, canvas["file"], problem, "Canvas", late=late)


def _classroom(last: str, students) -> Found | None:
    stem, ext = os.path.splitext(last)
    if " - " not in stem:
        return None
    title, _, person = stem.rpartition(" - ")
    person = DRIVE_COPY.sub("", person)
    head, _, rest = stem.partition(" - ")
    for who, what in ((person, title), (head, rest)):
        sid, problem = find_student_by_name(who, students)
        if sid or not problem.startswith("no student"):  # found, or two students with that name
            return Found(sid, what.strip() + ext, problem, "Google Classroom")
    return Found(None, last, f'no student called "{person}" in the gradebook', "Google Classroom")


def _by_folder(parts: list[str], students) -> Found | None:
    """A folder on the way to the file named by a student's id or name."""
    ids = {_plain(sid): sid for sid, _, _ in students}
    for i, part in enumerate(parts[:-1]):
        if _plain(part) in ids:
            return Found(ids[_plain(part)], "/".join(parts[i + 1:]), "", "folder")
        sid, problem = find_student_by_name(part, students)
        if sid:
            return Found(sid, "/".join(parts[i + 1:]), "", "folder")
    return None


def find_owner(relpath: str, students) -> tuple[str | None, str, str]:
    """Whose hand-in a downloaded file is: (student id or None, uploaded file name, problem).

    ``relpath`` is the file's path inside the download; ``students`` holds (id, first, last).
    """
    found = identify(relpath, students)
    return found.student, found.uploaded, found.problem


def plan_collection(files: list[str], students, notebooks: list[str]):
    """Decide, for every downloaded file, whether and as what it is collected.

    ``files`` are paths inside the download, ``notebooks`` the lesson's notebook names. Returns
    ``[(file, student id or "", collected as or "", problem or "")]`` in the order of ``files``.

    >>> plan_collection(["Ada Lovelace_1_assignsubmission_file/l (1).ipynb"], [("s01", "Ada", "Lovelace")], ["l.ipynb"])
    [('Ada Lovelace_1_assignsubmission_file/l (1).ipynb', 's01', 'l.ipynb', 'renamed: collected as l.ipynb')]
    """
    rows = {}
    by_student: dict[str, list[tuple[str, str]]] = {}
    for f in files:
        sid, uploaded, problem = find_owner(f, students)
        if sid is None:
            rows[f] = (f, "", "", problem)
        elif not uploaded.lower().endswith(".ipynb"):
            rows[f] = (f, sid, "", "not a notebook (only .ipynb files are collected)")
        else:
            by_student.setdefault(sid, []).append((f, uploaded))
    lower = {n.lower(): n for n in notebooks}
    for sid, items in by_student.items():
        exact = {}
        others = []
        for f, uploaded in items:
            name = lower.get(os.path.basename(uploaded).lower())
            if name and name not in exact:
                exact[name] = f
                rows[f] = (f, sid, name, "")
            else:
                others.append((f, uploaded))
        free = [n for n in notebooks if n not in exact]
        if len(free) == 1 and len(others) == 1:
            f, uploaded = others[0]
            rows[f] = (f, sid, free[0], f"renamed: collected as {free[0]}")
        else:
            for f, uploaded in others:
                if not free:
                    why = "an extra notebook from the same student (the one with the lesson's name was collected)"
                else:
                    why = f"{len(others)} notebooks, none named {' or '.join(free)}: copy the right one by hand"
                rows[f] = (f, sid, "", why)
    return [rows[f] for f in files]


# -- times --------------------------------------------------------------------------------------------

def teacher_zone(name: str = ""):
    """(tzinfo, label) of the time zone called ``name`` ("Europe/Berlin"), or of this computer for "".

    >>> teacher_zone("Europe/Berlin")[1]
    'Europe/Berlin'
    """
    from dateutil import tz

    if not name:
        return tz.tzlocal(), "this computer's time"
    zone = tz.gettz(name)
    if zone is None:
        raise ValueError(f'"{name}" is not a time zone this computer knows. Write it the way the tz database '
                         'does, for example "Europe/Berlin", "America/New_York" or "UTC".')
    return zone, name


def parse_moodle_time(text: str, zone) -> datetime | None:
    """The moment a grading worksheet's time stands for (None for Moodle's "-": nothing handed in).

    Moodle writes times in the teacher's own time zone, in words ("Friday, 7 March 2025, 4:00 PM";
    in German "Freitag, 7. März 2025, 16:00"); numbers (2025-03-07 16:00) are read too.

    >>> from datetime import timezone
    >>> parse_moodle_time("Sunday, 9 March 2025, 8:30 AM", timezone.utc).isoformat()
    '2025-03-09T08:30:00+00:00'
    """
    text = " ".join((text or "").split())
    if text in ("", "-"):
        return None
    iso = ISO_TIME.search(text)
    words = MOODLE_TIME.search(text)
    if iso:
        year, month, day = int(iso["year"]), int(iso["month"]), int(iso["day"])
        hour, minute, second = int(iso["hour"]), int(iso["minute"]), int(iso["second"] or 0)
    elif words and words["month"].casefold() in MONTHS:
        year, month, day = int(words["year"]), MONTHS[words["month"].casefold()], int(words["day"])
        hour, minute, second = int(words["hour"]), int(words["minute"]), int(words["second"] or 0)
        ampm = (words["ampm"] or "").replace(".", "").lower()
        if ampm and not 1 <= hour <= 12:
            raise ValueError(f'"{text}" is not a time of day')
        if ampm == "pm" and hour != 12:
            hour += 12
        elif ampm == "am" and hour == 12:
            hour = 0
    else:
        raise ValueError(f'"{text}" is not a date this tool can read (it reads "Friday, 7 March 2025, 4:00 PM", '
                         '"Freitag, 7. März 2025, 16:00" and "2025-03-07 16:00")')
    try:
        return datetime(year, month, day, hour, minute, second, tzinfo=zone)
    except ValueError:
        raise ValueError(f'"{text}" is not a real date') from None


def read_grading_worksheet(text: str, zone) -> dict[str, datetime | None] | None:
    """Hand-in times from Moodle's grading worksheet (CSV text), or None when ``text`` is not one.

    The keys are the participant number (``"4001"`` from ``"Participant 4001"``) and the full name
    (``"name:"`` and its ``_plain`` form), so a file can be matched by either. A time this tool
    cannot read is left out, and described in the list under the key ``"__problems__"``.
    """
    rows = list(csv.reader(io.StringIO(text.lstrip("\ufeff"))))
    if not rows:
        return None
    header = [h.strip() for h in rows[0]]
    if WORKSHEET_ID not in header or WORKSHEET_TIME not in header:
        return None
    at = {h: header.index(h) for h in (WORKSHEET_ID, WORKSHEET_NAME, WORKSHEET_TIME) if h in header}
    times: dict = {"__problems__": []}
    for row in rows[1:]:
        if len(row) <= at[WORKSHEET_TIME]:
            continue
        ident = row[at[WORKSHEET_ID]].strip()
        try:
            when = parse_moodle_time(row[at[WORKSHEET_TIME]], zone)
        except ValueError as error:
            times["__problems__"].append(f"{ident}: {error}")
            continue
        number = re.search(r"\d+", ident)
        if number:
            times[number.group(0)] = when
        if WORKSHEET_NAME in at and row[at[WORKSHEET_NAME]].strip():
            times["name:" + _plain(row[at[WORKSHEET_NAME]])] = when
    return times


def late_by(seconds: float) -> str:
    """A time span in days, hours and minutes, to the minute.

    >>> late_by(145800.0)
    '1 day 16 hours 30 minutes'
    >>> late_by(59)
    '1 minute'
    """
    minutes = int(round(seconds / 60))
    days, minutes = divmod(minutes, 24 * 60)
    hours, minutes = divmod(minutes, 60)
    parts = [f"{n} {unit}{'s' if n != 1 else ''}"
             for n, unit in ((days, "day"), (hours, "hour"), (minutes, "minute")) if n]
    return " ".join(parts) or "0 minutes"


def show_time(moment: datetime, zone, label: str) -> str:
    """``moment`` as a teacher reads it, in their time zone: "Sunday 9 March 2025, 08:30 Europe/Berlin".

    A naive ``moment`` is UTC (how nbgrader stores due dates).
    """
    if moment.tzinfo is None:
        moment = moment.replace(tzinfo=timezone.utc)
    local = moment.astimezone(zone)
    where = label if label != "this computer's time" else (local.tzname() or label)
    return f"{local:%A} {local.day} {local:%B %Y, %H:%M} {where}"


# -- the nbgrader plugin ---------------------------------------------------------------------------------

def _read_worksheets(extracted: Path, files: list[str], zone) -> tuple[list[str], dict]:
    """The grading worksheets among the downloaded files, and the hand-in times they give."""
    worksheets, times = [], {"__problems__": []}
    for f in files:
        if f.lower().endswith(".csv"):
            sheet = read_grading_worksheet((extracted / f).read_text(encoding="utf-8-sig", errors="replace"), zone)
            if sheet is not None:
                worksheets.append(f)
                times["__problems__"] += sheet.pop("__problems__")
                times.update(sheet)
    return worksheets, times


class LmsCollector(FileNameCollectorPlugin):
    """``nbgrader zip_collect`` plugin: whose hand-in each downloaded file is (see the module docs)."""

    report_name = Unicode("collect-report.csv", help="File (in downloaded/<lesson>/) that lists every "
                          "downloaded file and what became of it; each run adds its rows.").tag(config=True)
    timezone = Unicode("", help="The teacher's time zone, for example \"Europe/Berlin\": Moodle's grading "
                       "worksheet is in it, and collect shows times in it. Empty: c.NbGraderAPI.timezone when "
                       "that is set, else this computer's time zone.").tag(config=True)

    _plan = None

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        app = self.parent
        if app is not None and hasattr(app, "process_extracted_files"):
            process = app.process_extracted_files

            def process_then_check():
                process()
                if self._plan is None:  # no file reached the collector: the archive folder was empty
                    archive = app._format_collect_path(app.archive_directory)
                    app.fail("Nothing was collected: there are no files in %s. Put the zip your LMS gave you "
                             "there, unopened, and run this again.", archive)

            app.process_extracted_files = process_then_check

    def _zone(self):
        name = self.timezone
        if not name and self.parent is not None and "timezone" in self.parent.config.get("NbGraderAPI", {}):
            name = self.parent.config.NbGraderAPI.timezone
        try:
            return teacher_zone(name)
        except ValueError as error:
            self.parent.fail("%s Set it in nbgrader_config.py (c.LmsCollector.timezone).", error)

    def _make_plan(self) -> dict:
        from nbgrader.api import Gradebook, MissingEntry
        from nbgrader.utils import find_all_notebooks

        app = self.parent
        coursedir = app.coursedir
        lesson = coursedir.assignment_id
        zone, label = self._zone()
        now = datetime.now(timezone.utc).astimezone(zone)
        run = f"{now:%Y-%m-%d %H:%M:%S} " + (label if label != "this computer's time" else now.tzname() or label)
        extracted = Path(app._format_collect_path(app.extracted_directory))
        files = sorted(str(p.relative_to(extracted)) for p in extracted.rglob("*") if p.is_file())
        due = None
        with Gradebook(coursedir.db_url, coursedir.course_id) as gb:
            students = [(s.id, s.first_name, s.last_name) for s in gb.students]
            try:
                due = gb.find_assignment(lesson).duedate
            except MissingEntry:
                pass
        release = coursedir.format_path(coursedir.release_directory, ".", lesson)
        notebooks = find_all_notebooks(release) if os.path.isdir(release) else []
        if not notebooks:
            notebooks = [f"{lesson}.ipynb"]

        worksheets, times = _read_worksheets(extracted, files, zone)
        rows = [(f, "", HAND_IN_TIMES, "") for f in worksheets]
        rows += plan_collection([f for f in files if f not in worksheets], students, notebooks)
        rows.sort(key=lambda r: files.index(r[0]))

        report_rows, plan, late, untimed, platforms = [], {}, [], [], set()
        example_zone = label if label != "this computer's time" else "Europe/Berlin"
        for f, sid, name, problem in rows:
            found = identify(f, students) if name != HAND_IN_TIMES else Found(None, f)
            handed_in, lateness, when = "", "", None
            if name and sid:
                platforms.add(found.platform)
                when = times.get(found.participant) if found.participant else None
                if when is None and worksheets:
                    first, last = next((s[1], s[2]) for s in students if s[0] == sid)
                    when = next((times[k] for k in ("name:" + _plain(n) for n in _names(first, last)) if k in times),
                                None)
                    if when is None:
                        untimed.append(sid)
                if when is not None:
                    handed_in = show_time(when, zone, label)
                    seconds = (when.astimezone(timezone.utc).replace(tzinfo=None) - due).total_seconds() if due else 0
                    if seconds > 0:
                        lateness = f"{late_by(seconds)} after the due date"
                        late.append((sid, f"handed in {handed_in}, {lateness}"))
                elif found.late:
                    lateness = "Canvas marks it late (Canvas gives no time)"
                    late.append((sid, f"{lateness}: to have nbgrader count it late, write the time Canvas shows into "
                                 f"submitted/{sid}/{lesson}/timestamp.txt (for example 2025-03-09 08:30:00 "
                                 f"{example_zone}) before autograding"))
            report_rows.append([run, f, sid, name, problem, handed_in, lateness])
            plan[os.path.normpath(str(extracted / f))] = (sid, name if name != HAND_IN_TIMES else "", when)

        report = extracted.parent / self.report_name
        self._append_report(report, report_rows)
        self._log(rows, students, late, untimed, times["__problems__"], worksheets, platforms, due, zone, label,
                  report, lesson)
        return plan

    def _append_report(self, report: Path, rows: list[list[str]]) -> None:
        """Add this run's rows to the report; a report in the old columns is kept, under the new ones."""
        old: list[list[str]] = []
        if report.exists():
            with open(report, newline="", encoding="utf-8") as f:
                table = list(csv.reader(f))
            if table and table[0] == COLUMNS:
                with open(report, "a", newline="", encoding="utf-8") as out:
                    csv.writer(out).writerows(rows)
                return
            if table:
                header = table[0]
                old = [[dict(zip(header, r)).get(c, "earlier run" if c == "run" else "") for c in COLUMNS]
                       for r in table[1:]]
        with open(report, "w", newline="", encoding="utf-8") as out:
            writer = csv.writer(out)
            writer.writerow(COLUMNS)
            writer.writerows(old + rows)

    def _log(self, rows, students, late, untimed, time_problems, worksheets, platforms, due, zone, label, report,
             lesson):
        log = self.log
        collected = [r for r in rows if r[2] and r[2] != HAND_IN_TIMES]
        skipped = [r for r in rows if not r[2]]
        for f, sid, _, problem in skipped:
            log.warning("Not collected: %s (%s)", f, problem)
        for f, sid, name, problem in collected:
            if problem:
                log.warning("%s: %s (%s)", f, problem, sid)
        if due is not None:
            log.info("Due date of %s: %s", lesson, show_time(due, zone, label))
        for sid, what in late:
            log.warning("Late: %s %s", sid, what)
        for problem in time_problems:
            log.warning("A time in the grading worksheet could not be read: %s", problem)
        if untimed:
            log.warning("The grading worksheet has no hand-in time for %s: check that it is the worksheet of this "
                        "assignment", ", ".join(sorted(set(untimed))))
        if "Moodle" in platforms and not worksheets:
            log.info("Moodle's zip has no hand-in times, so nobody can be found late. To have them, switch on "
                     "\"Offline grading worksheet\" under the assignment's Feedback types, choose \"Download grading "
                     "worksheet\" on its submissions page, and put that CSV next to the zip in downloaded/%s/archive/.",
                     lesson)
        if not collected:
            app = self.parent
            reason = ("the gradebook has no students yet" if not students else
                      f"none of the {len(rows)} files has a name that says whose it is and matches a student in "
                      "the gradebook")
            app.fail("Nothing was collected from downloaded/%s/archive/: %s. The names this tool reads are %s. "
                     "Check that the zip is the LMS's download of this lesson and that the class list is imported "
                     "(nbgrader db student import students.csv). Every file and why it was left is in %s.",
                     lesson, reason, EXPECTED, report)
        if skipped:
            log.warning("%d of %d downloaded files were not collected; the list is in %s",
                        len(skipped), len(rows), report)
        else:
            log.info("All %d downloaded files were collected; the list is in %s", len(rows), report)

    def collect(self, submitted_file: str):
        if self._plan is None:
            self._plan = self._make_plan()
        sid, name, when = self._plan.get(os.path.normpath(submitted_file), ("", "", None))
        if not name:
            return None
        info = {"student_id": sid, "file_id": name}
        if when is not None:
            info["timestamp"] = when
        return info
