"""Keep each lesson's key results, and gather them for the analysis in Lesson 13.

A lesson saves a few numbers with :func:`save_results`: they go into ``results.json`` in the
lesson's own folder (the folder the notebook runs in). Lesson 13 looks into the lesson folders
beside its own with :func:`gather_results`, and shows what it found as a table and a plot.

>>> import os, tempfile
>>> here, folder = os.getcwd(), tempfile.mkdtemp()
>>> os.mkdir(os.path.join(folder, "02-example"))
>>> os.chdir(os.path.join(folder, "02-example"))
>>> path = save_results("02-example", average=23.5, scores=[10, 30, 25])
Saved 2 results of 02-example in results.json: average, scores.
>>> os.chdir(here)
>>> found = gather_results(folder, expected=(2, 5))
>>> sorted(found.found)
['02-example']
>>> found.missing
[(5, "no folder 05-... beside this lesson's folder")]
"""

from __future__ import annotations

import builtins
import json
import math
import numbers
import os
import re
from dataclasses import dataclass, field
from datetime import datetime, timezone
from html import escape
from pathlib import Path

import numpy as np

from helpers.plots import Figure, moving_average

FILE_NAME = "results.json"
MAX_NUMBERS = 20_000  # a few learning curves; keeps the file small
LESSON_FOLDER = re.compile(r"^(\d\d)-[a-z0-9-]+$")
# The lessons that save something for the analysis (by number: a folder name may change).
EXPECTED_LESSONS = (3, 4, 5, 6, 7, 8, 9, 10, 11, 12)


class ResultsError(ValueError):
    """A value that cannot be saved in a results file."""


def _plain(value, name: str):
    """The value as plain JSON data (numpy numbers and arrays become Python ones)."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    elif isinstance(value, np.generic):
        value = value.item()
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        value = float(value)
        if not math.isfinite(value):
            raise ResultsError(f"{name} is {value}, which is not a usable number. Save real numbers only.")
        return value
    if isinstance(value, (list, tuple)):
        return [_plain(item, f"{name}[{index}]") for index, item in enumerate(value)]
    if isinstance(value, dict):
        plain = {}
        for key, item in value.items():
            if not isinstance(key, str):
                raise ResultsError(f"{name} has the key {key!r}: the names in a saved dictionary must be "
                                   f"text, such as {str(key)!r}.")
            plain[key] = _plain(item, f"{name}[{key!r}]")
        return plain
    raise ResultsError(
        f"{name} is {type(value).__name__}, which cannot be saved. Save plain numbers, text, lists "
        f"or dictionaries of them: for example the agent's scores, not the agent itself."
    )


def _count_numbers(value) -> int:
    if isinstance(value, list):
        return sum(_count_numbers(item) for item in value)
    if isinstance(value, dict):
        return sum(_count_numbers(item) for item in value.values())
    return 1


def save_results(lesson: str, **values) -> Path | None:
    """Save a few of this lesson's results in ``results.json``, in the notebook's folder.

    Values are plain numbers, text, and lists or dictionaries of them (numpy numbers and arrays
    are turned into plain ones). Saving again adds to the file (a name saved twice keeps the
    newer value). When the folder cannot be written, it says so and carries on: nothing in a
    lesson depends on the file. Returns the file's path, or ``None`` if it could not be saved.

    >>> save_results("02-example", agent=object())  # doctest: +NORMALIZE_WHITESPACE
    Traceback (most recent call last):
    ...
    helpers.results.ResultsError: agent is object, which cannot be saved. Save plain numbers, text, lists or
    dictionaries of them: for example the agent's scores, not the agent itself.
    """
    if not isinstance(lesson, str) or not LESSON_FOLDER.match(lesson):
        raise ResultsError(f"The lesson must be the name of its folder, such as '07-q-learning', not {lesson!r}.")
    if not values:
        raise ResultsError("Nothing to save: give each result a name, as in save_results(lesson, average=41.2).")
    plain = {name: _plain(value, name) for name, value in values.items()}
    if _count_numbers(plain) > MAX_NUMBERS:
        raise ResultsError(f"That is more than {MAX_NUMBERS} values: save fewer, for example every "
                           f"10th score of a long learning curve (scores[::10]).")
    path = Path.cwd() / FILE_NAME
    try:
        old = _read(path)
    except (OSError, ValueError):
        old = None  # no file yet, or one that cannot be used: start afresh
    kept = old["values"] if old and old.get("lesson") == lesson else {}
    record = {
        "lesson": lesson,
        "saved": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "values": {**kept, **plain},
    }
    try:
        path.write_text(_dumps(record), encoding="utf-8")
    except OSError as error:
        print(f"Could not save the results in {path.parent} ({error.strerror or error}). Nothing else "
              f"changes: the lesson works as before, but Lesson 13 will not find these results.")
        return None
    print(f"Saved {len(plain)} result{'s' if len(plain) != 1 else ''} of {lesson} in {FILE_NAME}: "
          f"{', '.join(plain)}.")
    return path


def _dumps(record: dict) -> str:
    """JSON with one line per saved value, so a long learning curve stays one line."""
    values = ",\n".join(f"  {json.dumps(name)}: {json.dumps(value)}" for name, value in record["values"].items())
    return (f'{{\n "lesson": {json.dumps(record["lesson"])},\n "saved": {json.dumps(record["saved"])},\n'
            f' "values": {{\n{values}\n }}\n}}\n')


def _read(path: Path) -> dict:
    record = json.loads(path.read_text(encoding="utf-8"))
    if not isinstance(record, dict) or not isinstance(record.get("values"), dict):
        raise ValueError("it has no 'values' in it")
    return record


@dataclass
class Gathered:
    """What :func:`gather_results` found: one entry per lesson.

    ``found`` is ``{lesson folder: {name: value}}``; ``missing`` lists ``(lesson number, why)`` for
    expected lessons without results; ``problems`` lists ``(file, what to do)`` for unreadable files.
    """

    found: dict = field(default_factory=dict)
    missing: list = field(default_factory=list)
    problems: list = field(default_factory=list)

    def rows(self) -> list[tuple[str, str, str]]:
        """(lesson, name, value) for the table; dictionaries are opened one level."""
        rows = []
        for lesson, values in self.found.items():
            for name, value in values.items():
                if isinstance(value, dict):
                    rows += [(lesson, f"{name}: {key}", describe(item)) for key, item in value.items()]
                else:
                    rows.append((lesson, name, describe(value)))
        return rows

    def notes(self) -> list[str]:
        notes = [f"{file}: {what}" for file, what in self.problems]
        if self.missing:
            notes.append("No results yet from lesson " + ", ".join(f"{n:02d} ({why})" for n, why in self.missing)
                         + ". Run those lessons to the end (their results are saved as they run), "
                         "then run this cell again.")
        return notes

    def __str__(self) -> str:
        rows = self.rows()
        width = [max([len(h)] + [len(r[i]) for r in rows]) for i, h in enumerate(("lesson", "result"))]
        lines = [f"{'lesson':<{width[0]}}  {'result':<{width[1]}}  value"]
        lines += [f"{a:<{width[0]}}  {b:<{width[1]}}  {c}" for a, b, c in rows]
        if not rows:
            lines = ["No saved results found yet."]
        return "\n".join(lines + self.notes())

    def _repr_html_(self) -> str:
        rows = self.rows()
        html = "<p>No saved results found yet.</p>"
        if rows:
            body = "".join(f"<tr><td>{escape(a)}</td><td>{escape(b)}</td>"
                           f"<td style='text-align:left'>{escape(c)}</td></tr>"
                           for a, b, c in rows)
            html = f"<table><tr><th>lesson</th><th>result</th><th>value</th></tr>{body}</table>"
        return html + "".join(f"<p>{escape(note)}</p>" for note in self.notes())


def describe(value) -> str:
    """A short text for one saved value: a long list of numbers becomes a summary of it."""
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, list):
        flat = [v for v in value if isinstance(v, (int, float)) and not isinstance(v, bool)]
        if len(value) > 6 and len(flat) == len(value):
            return (f"{len(value)} values: first {describe(float(flat[0]))}, last {describe(float(flat[-1]))}, "
                    f"lowest {describe(float(min(flat)))}, highest {describe(float(max(flat)))}, "
                    f"average {describe(float(np.mean(flat)))}")
        return "[" + ", ".join(describe(v) for v in value) + "]"
    if isinstance(value, dict):
        return ", ".join(f"{k}: {describe(v)}" for k, v in value.items())
    return str(value)


def gather_results(course_folder=os.pardir, *, expected=EXPECTED_LESSONS) -> Gathered:
    """Read the ``results.json`` of every lesson folder (``NN-slug``) in ``course_folder``.

    The default, ``..``, is the folder that holds this lesson's folder and its neighbours.
    A missing, unreadable or broken file never stops it: it is named, with what to do.
    """
    gathered = Gathered()
    course = Path(course_folder)
    if hasattr(builtins, "__grading_guard__"):  # a grading run keeps each notebook to its own folder
        gathered.problems.append((str(course), "not read while this notebook is being graded; "
                                  "nothing graded depends on it."))
        return gathered
    try:
        folders = sorted(p for p in course.iterdir() if p.is_dir() and LESSON_FOLDER.match(p.name))
    except OSError as error:
        gathered.problems.append((str(course), f"cannot look into this folder ({error.strerror or error}). "
                                  "Open the lessons from one folder, side by side, as they came."))
        folders = []
    numbers_seen = {}
    for folder in folders:
        number = int(folder.name[:2])
        numbers_seen[number] = folder.name
        path = folder / FILE_NAME
        try:
            record = _read(path)
        except FileNotFoundError:
            continue
        except OSError as error:
            gathered.problems.append((str(path), f"cannot be read ({error.strerror or error}); "
                                      f"check that the file is yours and not open elsewhere."))
            continue
        except (ValueError, UnicodeDecodeError) as error:
            gathered.problems.append((str(path), f"is damaged ({error}). Delete it and run lesson "
                                      f"{folder.name} again to save its results anew."))
            continue
        gathered.found[folder.name] = record["values"]
    for number in expected:
        name = numbers_seen.get(number)
        if name is None:
            gathered.missing.append((number, f"no folder {number:02d}-... beside this lesson's folder"))
        elif name not in gathered.found and not any(Path(p).parent.name == name for p, _ in gathered.problems):
            gathered.missing.append((number, f"{name} has no {FILE_NAME} yet"))
    return gathered


def curves(gathered: Gathered) -> dict[str, list[float]]:
    """``{"lesson: name": numbers}`` for the learning curves: lists of numbers with "curve" in their name.

    (Other lists, such as the scores of one agent on 100 seeds, are not a curve: the table sums them up.)
    """
    found = {}
    for lesson, values in gathered.found.items():
        for name, value in values.items():
            if ("curve" in name and isinstance(value, list) and len(value) >= 2
                    and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
                found[f"{lesson}: {name}"] = [float(v) for v in value]
    return found


def plot_results(gathered: Gathered, *, window: int | None = None) -> Figure:
    """One panel per saved curve (score of each game and its moving average); a note if none."""
    lines = curves(gathered)
    fig = Figure(figsize=(7, 2.6 * max(1, len(lines))), layout="constrained")
    if not lines:
        ax = fig.add_subplot()
        ax.axis("off")
        ax.text(0.5, 0.5, "No learning curves saved yet.\nRun lesson 07 (and the other lessons) to the end, "
                "then run this cell again.", ha="center", va="center", wrap=True)
        return fig
    axes = fig.subplots(len(lines), 1, squeeze=False)[:, 0]
    for ax, (name, values) in zip(axes, lines.items()):
        size = window or max(1, len(values) // 10)
        games = np.arange(1, len(values) + 1)
        ax.plot(games, values, color="tab:blue", alpha=0.3, linewidth=1, label="each game")
        ax.plot(games, moving_average(values, size), color="tab:blue", linewidth=2, label=f"average of last {size}")
        ax.set_title(name)
        ax.set_xlabel("Game")
        ax.set_ylabel("Score")
        ax.legend(fontsize="small")
    return fig
