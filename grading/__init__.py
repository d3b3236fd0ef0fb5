"""The teacher's side: what ``nbgrader`` runs to collect, grade and report on a class.

Lessons never import these modules (students' notebooks use :mod:`helpers` and
:mod:`helpers.checks`); ``nbgrader_config.py`` plugs them into nbgrader's commands:

* :mod:`grading.lms_collect`: ``nbgrader zip_collect`` for Moodle, Canvas and Google
  Classroom downloads (which student handed in which file, and when).
* :mod:`grading.autograde`: the steps of ``nbgrader autograde``: cells put back in place,
  student code read for tricks, every notebook run with limits and the kernel guard, tests scored
  by their checks, the optional bubblewrap sandbox.
* :mod:`grading.kernel_guard`: runs inside each graded kernel and puts back what the tests
  rely on before every test.
* :mod:`grading.judge_host`: the judge of the checks, run in the grader, outside the
  student's kernel.
* :mod:`grading.feedback`: ``nbgrader generate_feedback`` without hidden tests, with long
  lines wrapped.
* :mod:`grading.classreport`: ``python -m grading.classreport``, one page (and a
  CSV) about the whole class.
"""
