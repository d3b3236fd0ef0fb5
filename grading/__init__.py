"""The teacher's side: what ``nbgrader`` runs to collect, grade and report on a class.

Lessons never import these modules (students' notebooks use :mod:`helpers` and
:mod:`helpers.checks`); ``nbgrader_config.py`` plugs them into nbgrader's commands:

* :mod:`grading.lms_collect`: ``nbgrader zip_collect`` for Moodle, Canvas and Google
  Classroom downloads (which student handed in which file, and when).
* The steps of ``nbgrader autograde``, in the order they run: :mod:`grading.restore` (graded
  cells put back in place), :mod:`grading.scan` (student code read for tricks),
  :mod:`grading.execute` (every notebook run with limits and the kernel guard, in the optional
  bubblewrap sandbox of :mod:`grading.sandbox`), :mod:`grading.score` (tests scored by their
  checks). Each writes what it saw as :mod:`grading.notes`.
* :mod:`grading.kernel_guard`: runs inside each graded kernel and puts back what the tests
  rely on before every test.
* :mod:`grading.judge_host`: the judge of the checks, run in the grader, outside the
  student's kernel.
* :mod:`grading.feedback`: ``nbgrader generate_feedback`` without hidden tests, with long
  lines wrapped.
* :mod:`grading.classreport`: ``python -m grading.classreport``, one page (and a
  CSV) about the whole class, from the data :mod:`grading.classdata` reads.
"""
