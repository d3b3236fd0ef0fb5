"""What the lesson gave students, read from the course folder (never from the hand-in).

The release folder holds what students downloaded; the gradebook keeps every graded cell of a
lesson in case that file is gone; the source folder holds the files a lesson gives out beside
its notebook.
"""

from __future__ import annotations

import json
from pathlib import Path

import nbformat
from nbformat.notebooknode import NotebookNode, from_dict
from nbgrader.coursedir import CourseDirectory

from grading.hidden_tests import strip_hidden_tests


def coursedir(config) -> CourseDirectory:
    return CourseDirectory(config=config)


def release_path(config, assignment: str, notebook: str) -> Path:
    """Where the notebook students were given is."""
    course = coursedir(config)
    return Path(course.format_path(course.release_directory, ".", assignment)) / f"{notebook}.ipynb"


def release_cells(config, assignment: str, notebook: str, db_url: str) -> list[NotebookNode]:
    """The cells students were given for this notebook, in order.

    Read from the release folder (what students downloaded); if that file is gone, rebuilt from
    the gradebook, which keeps every graded cell of the lesson.
    """
    path = release_path(config, assignment, notebook)
    if path.exists():
        return list(nbformat.read(str(path), as_version=4).cells)
    from nbgrader.api import Gradebook

    with Gradebook(db_url) as gb:
        source_nb = gb.find_notebook(notebook, assignment)
        points = {c.name: float(c.max_score) for c in source_nb.grade_cells}
        answers = {c.name for c in source_nb.solution_cells}
        return [_release_cell(sc, points, answers) for sc in source_nb.source_cells]


def _release_cell(sc, points: dict[str, float], answers: set[str]) -> NotebookNode:
    """A source cell of the gradebook as students were given it (hidden tests taken out)."""
    meta = {"grade": sc.name in points, "solution": sc.name in answers, "locked": sc.locked,
            "grade_id": sc.name, "schema_version": 3, "checksum": sc.checksum}
    if sc.name in points:
        meta["points"] = points[sc.name]
    cell = {"cell_type": sc.cell_type, "metadata": {"nbgrader": meta}, "source": strip_hidden_tests(sc.source)}
    if sc.cell_type == "code":
        cell.update(outputs=[], execution_count=None)
    return from_dict(cell)


def lesson_cell_timeout(config, assignment: str, notebook: str) -> int:
    """The seconds per cell the lesson's release asks for (``"grading": {"cell_timeout": 30}``), 0 if none."""
    try:
        text = release_path(config, assignment, notebook).read_text(encoding="utf-8")
        lesson = json.loads(text).get("metadata", {}).get("grading", {})
        return int(lesson.get("cell_timeout") or 0)
    except (OSError, ValueError, TypeError, AttributeError):
        return 0


def teacher_files(config, assignment: str | None) -> set[str]:
    """The files (not notebooks) a lesson gives out beside its notebook."""
    if not assignment:
        return set()
    course = coursedir(config)
    source = Path(course.format_path(course.source_directory, ".", assignment))
    if not source.is_dir():
        return set()
    return {p.name for p in source.iterdir() if not p.name.endswith(".ipynb")}
