"""The judge: the answer key of every check, run in a process of its own.

Only the judge process imports this package: the grader's judge host (:mod:`grading.judge_host`)
while a class is graded, or the process a student's kernel starts for its checks
(:func:`helpers.checks.client.run_check`). A graded kernel may not import it (the kernel guard
refuses the top-level name ``judge``), and the grading sandbox hides its folder.

* :mod:`judge.session`: one check at a time, asked by a kernel over the wire
  (:mod:`helpers.checks.wire`).
* :mod:`judge.toolkit`: what every lesson's checks use: asking the student's code, plain values,
  the verdicts.
* :mod:`judge.lessons`: one module per lesson group, holding only what is special to it.
"""



