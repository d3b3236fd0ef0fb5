"""One module per group of lessons: the cases, expected answers and scoring of its checks.

A test cell names a check as ``"module.ClassName"``, a :class:`judge.toolkit.Task` in one of
these modules (``"cartpole.BetterAgent"`` is :class:`judge.lessons.cartpole.BetterAgent`).
A lesson module holds only what is special to it; what two lessons share lives beside them in the
toolkit (:mod:`judge.toolkit`, :mod:`judge.verdicts`, :mod:`judge.agents`, :mod:`judge.games`,
:mod:`judge.qupdate`, :mod:`judge.cases`), and no lesson imports another's private names.
"""
