"""nbgrader configuration: this folder is the course directory.

Run every nbgrader command from this folder (nbgrader reads this file from the current
directory). The layout is:

    solutions/<lesson>/<lesson>.ipynb   the teacher's source notebooks (with solutions)
    notebooks/<lesson>/<lesson>.ipynb   the student release (generated, committed)
    submitted/<student>/<lesson>/       hand-ins (made by `nbgrader zip_collect` or by hand)
    autograded/, feedback/, gradebook.db  made by grading, never committed

Every setting below is checked against nbgrader 0.9.6 by tests/test_nbgrader.py.
"""

import os

from nbgrader.preprocessors import ClearHiddenTests, OverwriteCells

from grading.autograde import strip_hidden_tests

c = get_config()  # noqa: F821 (nbgrader provides get_config)


# ---- Course layout, autograding and feedback ------------------------------------------------

c.CourseDirectory.course_id = "intro-to-ai"
# The folder this file is in, so the gradebook is always ./gradebook.db next to it.
c.CourseDirectory.root = os.path.dirname(os.path.abspath(__file__))
c.CourseDirectory.source_directory = "solutions"
c.CourseDirectory.release_directory = "notebooks"
# What generate_assignment never copies into the release: besides nbgrader's own list, the
# results.json a lesson writes when its solution runs (helpers.results).
c.CourseDirectory.ignore = [".ipynb_checkpoints", "*.pyc", "__pycache__", "feedback", "results.json"]

# What students see in place of a solution.
c.ClearSolutions.code_stub = {"python": "# YOUR CODE HERE\nraise NotImplementedError()"}
c.ClearSolutions.text_stub = "YOUR ANSWER HERE"

# Seconds one cell may run during autograding before it is interrupted. A student's infinite
# loop then scores 0 for the tests that need it, and the rest of the notebook still runs.
# The slowest solution cell takes a few seconds; this leaves room for slow student code and a
# busy computer. Each lesson may state a lower limit in its notebook. For one run on a slow computer,
# twice every limit: `nbgrader autograde 03-cartpole-logic --GuardedExecute.time_factor=2`.
c.Execute.timeout = 120
c.Execute.interrupt_on_timeout = True

# A student who deleted a graded cell (a test, or a written answer) gets it back from the
# source notebook before grading.
c.OverwriteCells.add_missing_cells = True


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
            self.log.warning("%s changed the locked cell %s; the lesson's own cell is used instead", self._student, name)
            return
        self.log.warning("%s changed the %s of the cell %s; the lesson's (%s) is used instead", self._student, attr, name, old)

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


# nbgrader's own list, with RestoreDeletedCells in place of OverwriteCells.
c.Autograde.sanitize_preprocessors = [
    "nbgrader.preprocessors.ClearOutput",
    "nbgrader.preprocessors.DeduplicateIds",
    "nbgrader.preprocessors.OverwriteKernelspec",
    RestoreDeletedCells,
    "nbgrader.preprocessors.CheckCellMetadata",
]


class ClearHiddenTestsAndTheirTracebacks(ClearHiddenTests):
    """Remove hidden tests from feedback, including from the error messages of those cells.

    IPython prints the lines around the failing line of a cell, so the traceback of a failed
    test cell would show its hidden tests. In a cell that had hidden tests the traceback is
    cut down to the error's name and message (our checkers' messages explain the mistake).
    """

    def preprocess_cell(self, cell, resources, cell_index):
        had_hidden_tests = self.begin_test_delimeter in cell.source
        cell, resources = super().preprocess_cell(cell, resources, cell_index)
        if had_hidden_tests and cell.cell_type == "code":
            for output in cell.outputs:
                if output.output_type == "error":
                    output.traceback = [f"\x1b[0;31m{output.ename}\x1b[0m: {output.evalue}"]
        return cell, resources


# A test cell scores by whether its check failed. nbgrader 0.9.6 reads the first value a test
# cell displays as its score (student code can display one: `sys.displayhook("ok")`) and gives 0
# to a cell that wrote to stderr (a correct answer that logs a warning). This step, after the
# notebook ran and before the scores are saved, shows such a value as a plain display and a
# warning as marked text; the class report names a test that displayed a value.
from nbgrader.converters import Autograde  # noqa: E402
from nbgrader.preprocessors import Execute  # noqa: E402

from grading.autograde import ScoreTestsByTheirChecks  # noqa: E402

_autograde_steps = list(Autograde.class_traits()["autograde_preprocessors"].default())
_autograde_steps.insert(_autograde_steps.index(Execute) + 1, ScoreTestsByTheirChecks)
c.Autograde.autograde_preprocessors = _autograde_steps

# Feedback never shows hidden tests (nbgrader 0.9.6 shows them by default).
c.GenerateFeedback.preprocessors = [
    "nbgrader.preprocessors.GetGrades",
    ClearHiddenTestsAndTheirTracebacks,
    "nbconvert.preprocessors.CSSHTMLHeaderPreprocessor",
]

# ---- end of course layout, autograding and feedback -----------------------------------------


# ---- A term without JupyterHub: LMS hand-ins, safe autograding, feedback, class report --------
# The teacher tools in helpers/ (lms_collect, grading, kernel_guard, grading_feedback,
# classreport) and the README's "A term without JupyterHub". This block only adds steps to the
# lists set above; it keeps every step they have.

import importlib  # noqa: E402

from nbgrader.converters import Autograde as _Autograde  # noqa: E402
from nbgrader.converters import GenerateFeedback as _GenerateFeedback  # noqa: E402
from nbgrader.preprocessors import Execute as _Execute  # noqa: E402
from nbgrader.preprocessors import GetGrades as _GetGrades  # noqa: E402
from nbgrader.preprocessors import OverwriteCells as _OverwriteCells  # noqa: E402

from grading.autograde import GuardedExecute, RestoreCells, ScanStudentCode  # noqa: E402
from grading.feedback import RemoveHiddenTestLines, WrapLongOutputLines  # noqa: E402
from grading.lms_collect import LmsCollector  # noqa: E402


def _steps(section, trait, owner):
    """The list of steps set above (or nbgrader's own list when nothing above sets it)."""
    if trait in c[section]:
        return list(c[section][trait])
    return list(owner.class_traits()[trait].default())


def _is(step, cls):
    if isinstance(step, str):
        module, _, name = step.rpartition(".")
        step = getattr(importlib.import_module(module), name)
    return isinstance(step, type) and issubclass(step, cls)


# `nbgrader zip_collect <lesson>`: files from Moodle's "Download all submissions" (with or
# without "Download submissions in folders"), matched by name to the students in the gradebook.
# Files it cannot match are logged and listed in downloaded/<lesson>/collect-report.csv.
# `nbgrader zip_collect <lesson>`: Moodle's, Canvas's or Google Classroom's download (or one folder per
# student), matched by name to the gradebook's students, with hand-in times from the LMS. Every file
# of every run is listed in downloaded/<lesson>/collect-report.csv.
c.ZipCollectApp.collector_plugin = LmsCollector
# c.NbGraderAPI.timezone = "Europe/Berlin"   # your time zone: the formgrader's and collect's dates

# Before nbgrader restores the tests: put moved or relabelled graded cells back in the lesson's
# order. After: note student code that reaches into the grading machinery.
_sanitize = [s for s in _steps("Autograde", "sanitize_preprocessors", _Autograde) if s not in (RestoreCells, ScanStudentCode)]
_restore_at = next((i for i, s in enumerate(_sanitize) if _is(s, _OverwriteCells)), len(_sanitize) - 1)
_sanitize[_restore_at:_restore_at + 1] = [RestoreCells, _sanitize[_restore_at], ScanStudentCode]
c.Autograde.sanitize_preprocessors = _sanitize

# Run each notebook with limits, a guard for the tests and notes for the class report.
c.Autograde.autograde_preprocessors = [
    GuardedExecute if _is(s, _Execute) else s for s in _steps("Autograde", "autograde_preprocessors", _Autograde)
]

# Limits for one student's notebook (the time one cell may run is c.Execute.timeout above).
# Change a number here, for example on a laptop with little memory.
c.GuardedExecute.memory_limit_mb = 2048    # memory one kernel may use, in MB (0: no limit)
c.GuardedExecute.notebook_timeout = 900    # seconds one notebook may run in all (0: no limit)
c.GuardedExecute.max_output_kb = 1024      # output kept per cell, in kB (0: no limit)
c.GuardedExecute.max_kernel_restarts = 2   # new kernels after a crash, per notebook
c.GuardedExecute.seatbelt = True           # keep notebooks out of the course's other files
c.GuardedExecute.draw_animations = False   # True: graded copies and feedback show the games' GIFs (slower)
c.GuardedExecute.time_factor = 1           # 2: every cell may run twice its limit (a slow or busy computer)
# For a class you do not trust: run each notebook in a bubblewrap sandbox (Linux, `apt-get install
# bubblewrap`) that sees only its own folder, the Python installation and helpers/, with no network.
# Without bubblewrap, grading stops and says so (c.GuardedExecute.sandbox_fallback = True grades anyway).
c.GuardedExecute.sandbox = ""              # "bubblewrap" to switch it on

# Feedback: also drop hidden-test lines a notebook printed itself (for example print(In[-1])).
_feedback = [s for s in _steps("GenerateFeedback", "preprocessors", _GenerateFeedback) if s is not RemoveHiddenTestLines]
_feedback.insert(next((i + 1 for i, s in enumerate(_feedback) if _is(s, _GetGrades)), 0), RemoveHiddenTestLines)
# ... and wrap long output lines (a checker's message) at the page's edge instead of cutting them.
_feedback = [s for s in _feedback if s is not WrapLongOutputLines] + [WrapLongOutputLines]
c.GenerateFeedback.preprocessors = _feedback

# ---- end of a term without JupyterHub ---------------------------------------------------------
