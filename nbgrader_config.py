"""nbgrader configuration: this folder is the course directory.

Run every nbgrader command from this folder (nbgrader reads this file from the current
directory). The layout is:

    solutions/<lesson>/<lesson>.ipynb   the teacher's source notebooks (with solutions)
    notebooks/<lesson>/<lesson>.ipynb   the student release (generated, committed)
    submitted/<student>/<lesson>/       hand-ins (made by `nbgrader zip_collect` or by hand)
    autograded/, feedback/, gradebook.db  made by grading, never committed

Every setting below is checked against nbgrader 0.9.6 by tests/test_nbgrader.py. The steps of
grading are the course's own modules in grading/ (see grading/__init__.py) and nbgrader's.
"""

import os

from grading.logs import quiet_gradebook

c = get_config()  # nbgrader provides get_config

quiet_gradebook()  # nbgrader's gradebook warns about every student in words a teacher cannot act on


# ---- Course layout ---------------------------------------------------------------------------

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

# `nbgrader zip_collect <lesson>`: Moodle's, Canvas's or Google Classroom's download (or one folder per
# student), matched by name to the gradebook's students, with hand-in times from the LMS. Every file
# of every run is listed in downloaded/<lesson>/collect-report.csv (grading/lms_collect.py).
c.ZipCollectApp.collector_plugin = "grading.lms_collect.LmsCollector"
# c.NbGraderAPI.timezone = "Europe/Berlin"   # your time zone: the formgrader's and collect's dates


# ---- Limits for one student's notebook ------------------------------------------------------

# Seconds one cell may run during autograding before it is interrupted. A student's infinite
# loop then scores 0 for the tests that need it, and the rest of the notebook still runs.
# The slowest solution cell takes a few seconds; this leaves room for slow student code and a
# busy computer. Each lesson may state a lower limit in its notebook. For one run on a slow computer,
# twice every limit: `nbgrader autograde 03-cartpole-logic --GuardedExecute.time_factor=2`.
c.Execute.timeout = 120
c.Execute.interrupt_on_timeout = True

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

# A student who deleted a graded cell (a test, or a written answer) gets it back from the
# source notebook before grading.
c.OverwriteCells.add_missing_cells = True


# ---- The steps of `nbgrader autograde` and `nbgrader generate_feedback`, in the order they run ----

# Before the notebook runs: a clean copy of the hand-in with the lesson's graded cells.
c.Autograde.sanitize_preprocessors = [
    "nbgrader.preprocessors.ClearOutput",           # outputs the student's own run left are cleared
    "nbgrader.preprocessors.DeduplicateIds",        # a graded cell pasted twice is graded once
    "nbgrader.preprocessors.OverwriteKernelspec",   # the lesson's kernel, whatever the hand-in names
    "grading.restore.RestoreCells",                 # moved or relabelled graded cells back in the lesson's order
    "grading.restore.RestoreDeletedCells",          # nbgrader's OverwriteCells: the lesson's locked cells and tests
                                                    # (with their hidden tests), deleted graded cells put back
    "grading.scan.ScanStudentCode",                 # notes student code that reaches into the grading machinery
    "nbgrader.preprocessors.CheckCellMetadata",     # stops on a notebook whose grading marks are broken
]

# Running the notebook and scoring it.
c.Autograde.autograde_preprocessors = [
    "grading.execute.GuardedExecute",               # runs every cell with the limits above and the kernel guard
    "grading.score.ScoreTestsByTheirChecks",        # a test scores by its check (not a value it showed, nor a warning)
    "nbgrader.preprocessors.IgnorePattern",         # off (c.IgnorePattern.enabled): drops stderr lines that match
    "nbconvert.preprocessors.ClearMetadataPreprocessor",  # off (c.ClearMetadataPreprocessor.enabled)
    "nbgrader.preprocessors.LimitOutput",           # at most 1000 lines of output and 100 of a traceback per cell
    "nbgrader.preprocessors.SaveAutoGrades",        # saves each test's score in the gradebook
    "nbgrader.preprocessors.AssignLatePenalties",   # the penalty for a late hand-in (nbgrader's default: none)
    "nbgrader.preprocessors.CheckCellMetadata",     # checks the grading marks once more
]

# Feedback never shows hidden tests (nbgrader 0.9.6 shows them by default).
c.GenerateFeedback.preprocessors = [
    "nbgrader.preprocessors.GetGrades",                        # the scores from the gradebook
    "grading.feedback.RemoveHiddenTestLines",                  # drops hidden-test lines a notebook printed itself
    "grading.feedback.ClearHiddenTestsAndTheirTracebacks",     # hidden tests out of cells and their tracebacks
    "nbconvert.preprocessors.CSSHTMLHeaderPreprocessor",       # the page's style
    "grading.feedback.WrapLongOutputLines",                    # long output lines wrap at the page's edge
]
