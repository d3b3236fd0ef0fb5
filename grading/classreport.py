"""The class report: one HTML page, with its charts inside, about how a class did.

Run it from the course folder (where ``nbgrader_config.py`` is) after ``nbgrader autograde``::

    python -m grading.classreport                      # every lesson in the gradebook
    python -m grading.classreport 02-cartpole-random   # only this lesson
    python -m grading.classreport --output reports/week-3.html

It writes ``reports/class-report.html`` (open it in any browser, mail it, print it) with

* the students whose hand-ins need you, and why: missing notebook, a file that is not a notebook
  (a PDF), the lesson handed in untouched, late, timed out, kernel died, tests tampered with,
  could not be read, ... (read by :mod:`grading.classdata` from the gradebook, the ``submitted/``
  folders and the notes the autograder writes into each autograded notebook);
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
"""

from __future__ import annotations

import argparse
import base64
import csv
import html
import io
import statistics
import sys
from datetime import datetime
from pathlib import Path

from matplotlib.figure import Figure

from grading.classdata import REASONS, ClassData, Exercise, HandIn, Lesson, load, passed, short_number
from grading.lms_collect import show_time, teacher_zone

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
                row.append(short_number(hand_in.total))
                total += hand_in.total
            else:
                row.append("")
            row.append(short_number(lesson.max_score))
        rows.append(row + [short_number(total), short_number(top)])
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
        first += (f"; average {statistics.mean(totals):.1f} and median {short_number(statistics.median(totals))} "
                  f"out of {short_number(lesson.max_score)}")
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


def _attention_section(data: ClassData) -> list[str]:
    out = ["<h2 id='attention'>Hand-ins that need your attention</h2>"]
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
    return out


def _most_failed_section(data: ClassData) -> list[str]:
    out = ["<h2 id='most-failed'>Exercises most students failed</h2>"]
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
            out.append(f"<tr><td>{_e(lesson_name)}</td><td>{_e(ex.label)}</td><td>{short_number(ex.points)}</td>"
                       f"<td>{_e(_passed_cell(rate, n))}</td></tr>")
        out.append("</table>")
    return out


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

    out += _attention_section(data)

    out += _most_failed_section(data)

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
            out.append(f"<tr><td>{_e(ex.label)}</td><td>{short_number(ex.points)}</td>"
                       f"<td>{_e(_passed_cell(rate, n))}</td></tr>")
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
    out.append("<table id='scores-table' class='scores'><tr>" + "".join(f"<th>{_e(c)}</th>" for c in table[0])
               + "</tr>")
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
