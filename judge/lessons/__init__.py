"""One module per group of lessons: the cases, expected answers and scoring of its checks.

A test cell names a check as ``"module.ClassName"``, a :class:`judge.toolkit.Task` in one of
these modules (``"cartpole.BetterAgent"`` is :class:`judge.lessons.cartpole.BetterAgent`).
"""
