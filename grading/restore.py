"""Graded cells put back as the lesson has them, before the notebook runs.

* :class:`RestoreCells` runs before nbgrader's OverwriteCells (which puts back the teacher's
  source of every locked cell, hidden tests included, and re-adds deleted graded cells). It puts
  the graded cells of a hand-in back in the lesson's order, with their own metadata, so a dragged
  cell or a cell marked "not graded" costs nothing but what the student got wrong; it notes what
  was missing, moved, relabelled or edited.
* :class:`RestoreDeletedCells` is nbgrader's OverwriteCells, able to put back a graded cell that
  follows a locked cell.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from nbgrader.preprocessors import NbGraderPreprocessor, OverwriteCells

from grading.hidden_tests import strip_hidden_tests
from grading.lesson import release_cells
from grading.notes import NOTES_KEY, add_note, cell_label, grade_id

# The nbgrader metadata that decides how a cell is graded.
_FLAGS = ("grade", "solution", "locked", "task", "points")


@dataclass
class _Sorting:
    """A hand-in's cells cut into the stretches that start at each graded cell, and what was wrong."""

    by_id: dict
    seen: set = field(default_factory=set)
    order: list = field(default_factory=list)  # graded cells in the hand-in's order
    segments: list = field(default_factory=lambda: [[]])
    relabelled: list = field(default_factory=list)
    edited: list = field(default_factory=list)


class RestoreCells(NbGraderPreprocessor):
    """Put the graded cells of a hand-in back in the lesson's order, with their own metadata.

    Cells a student added travel with the graded cell above them; a cell marked as graded that
    the lesson does not have becomes a plain cell.
    """

    def preprocess(self, nb, resources):
        nb.metadata.pop(NOTES_KEY, None)  # a hand-in cannot bring its own notes
        info = resources["nbgrader"]
        reference = [c for c in release_cells(self.config, info["assignment"], info["notebook"], info["db_url"])
                     if grade_id(c)]
        ref_ids = [grade_id(c) for c in reference]
        sorting = _Sorting(by_id={grade_id(c): c for c in reference})
        for index, cell in enumerate(nb.cells):
            _sort_cell(sorting, cell, index)
        moved = sorting.order != [gid for gid in ref_ids if gid in sorting.seen]
        if moved:
            tails = dict(zip(sorting.order, sorting.segments[1:]))
            nb.cells = list(sorting.segments[0]) + [c for gid in ref_ids if gid in tails for c in tails[gid]]
        _note_changes(nb, sorting, ref_ids, moved)
        return nb, resources


def _sort_cell(sorting: _Sorting, cell, index: int) -> None:
    gid = grade_id(cell)
    if gid in sorting.by_id and gid not in sorting.seen:
        sorting.seen.add(gid)
        ref = sorting.by_id[gid].metadata.nbgrader
        meta = cell.metadata.nbgrader
        if any(meta.get(k) != ref.get(k) for k in _FLAGS):
            sorting.relabelled.append(gid)
            for k in _FLAGS:
                if k in ref:
                    meta[k] = ref[k]
                else:
                    meta.pop(k, None)
        if ref.get("locked") and strip_hidden_tests(cell.source).strip() != sorting.by_id[gid].source.strip():
            sorting.edited.append(gid)
        sorting.order.append(gid)
        sorting.segments.append([cell])
        return
    meta = cell.get("metadata", {}).get("nbgrader")
    if isinstance(meta, dict) and meta:
        if gid or meta.get("grade") or meta.get("solution") or meta.get("locked"):
            sorting.relabelled.append(cell_label(cell, index))
        del cell.metadata["nbgrader"]
    sorting.segments[-1].append(cell)


def _note_changes(nb, sorting: _Sorting, ref_ids: list, moved: bool) -> None:
    by_id = sorting.by_id
    missing = [gid for gid in ref_ids if gid not in sorting.seen]
    graded = {gid for gid in ref_ids if by_id[gid].metadata.nbgrader.get("grade")}
    tests = {gid for gid in graded if not by_id[gid].metadata.nbgrader.get("solution")}
    if any(g in tests for g in missing):
        add_note(nb, "tests-tampered", "test cells were deleted; the lesson's tests were put back: "
                 + ", ".join(g for g in missing if g in tests))
    if sorting.edited:
        add_note(nb, "tests-tampered", "test cells were changed; the lesson's tests were used instead: "
                 + ", ".join(sorting.edited))
    if sorting.relabelled:
        add_note(nb, "tests-tampered", "the grading marks of cells were changed and have been put back: "
                 + ", ".join(sorting.relabelled))
    if any(g not in tests for g in missing):
        add_note(nb, "cells-restored", "cells were missing (graded ones are put back, exercises stay empty): "
                 + ", ".join(g for g in missing if g not in tests))
    if moved:
        add_note(nb, "cells-restored", "graded cells were moved; they were put back in the lesson's order")


class RestoreDeletedCells(OverwriteCells):
    """OverwriteCells that can also put back a graded cell that follows a locked cell.

    nbgrader 0.9.6 puts a deleted graded cell back after the graded or solution cell before it,
    and stops grading that student (KeyError) when the cell before it is locked text instead,
    such as the "### Exercise 3" instructions above a written answer. This version puts it back
    after the nearest earlier cell of the source notebook that the submission still has.
    """

    def preprocess(self, nb, resources):
        self._student = resources.get("nbgrader", {}).get("student") or "a student"
        return super().preprocess(nb, resources)

    def preprocess_cell(self, cell, resources, cell_index):
        self._cell = cell
        return super().preprocess_cell(cell, resources, cell_index)

    def report_change(self, name, attr, old, new):
        # nbgrader warns about every test cell with hidden tests, because the release has them
        # cut out; that is how the hidden tests are put back, not a change the student made.
        if attr == "checksum":
            source = self.gradebook.find_source_cell(name, self.notebook_id, self.assignment_id).source
            kept = [line for line in strip_hidden_tests(source).splitlines() if line.strip()]
            if [line for line in self._cell.source.splitlines() if line.strip()] == kept:
                self.log.debug("Putting the hidden tests back into %s", name)
                return
            self.log.warning("%s changed the locked cell %s; the lesson's own cell is used instead",
                             self._student, name)
            return
        self.log.warning("%s changed the %s of the cell %s; the lesson's (%s) is used instead",
                         self._student, attr, name, old)

    def add_missing_grade_cells(self, nb, resources):
        source = self.gradebook.find_notebook(self.notebook_id, self.assignment_id)
        points = {cell.name: cell.max_score for cell in source.grade_cells}
        answers = {cell.name for cell in source.solution_cells}
        insert_at = 0
        for source_cell in source.source_cells:  # in source-notebook order
            ids = [cell.metadata.get("nbgrader", {}).get("grade_id") for cell in nb.cells]
            if source_cell.name in ids:
                insert_at = ids.index(source_cell.name) + 1
            elif source_cell.name in points:
                self.log.warning("Putting back the deleted graded cell %s", source_cell.name)
                restored = self.missing_cell_transform(
                    source_cell, points[source_cell.name], is_solution=source_cell.name in answers
                )
                taken = {cell.get("id") for cell in nb.cells}
                if len(source_cell.name) <= 64 and source_cell.name not in taken:
                    restored["id"] = source_cell.name  # nbformat warns about cells without one
                nb.cells.insert(insert_at, restored)
                insert_at += 1
        return nb, resources
