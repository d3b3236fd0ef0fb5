"""The judge: the answer key of every check, run in a process of its own.

Only the judge process imports this package: the grader's judge host (:mod:`grading.judge_host`)
while a class is graded, or the process a student's kernel starts for its checks
(:func:`helpers.checks.client.run_check`). A graded kernel may not import it (the kernel guard
refuses the top-level name ``judge``), and the grading sandbox hides its folder.

* :mod:`judge.session`: one check at a time, asked by a kernel over the wire
  (:mod:`helpers.checks.wire`).
* :mod:`judge.toolkit`: what every check uses: the task, asking the student's code, plain values.
* :mod:`judge.verdicts`: the not-done and crash sentences, written once, and a lesson's hints.
* :mod:`judge.cases`: declared cases for exact-answer exercises (arguments, the right answer, the
  words for a wrong one) and the one runner that asks them.
* :mod:`judge.agents`: the one probe of a student's agent (made with a game of its own, asked for
  actions, trained, read).
* :mod:`judge.games`: the judge's own fast games and their action rules.
* :mod:`judge.qupdate`: the Q-update check that the Q-learning lessons share.
* :mod:`judge.lessons`: one module per lesson group, holding only what is special to it.
"""
