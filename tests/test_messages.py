"""The plain words a student reads for what stopped a cell."""

import doctest

from grading import messages


def test_doctests():
    assert doctest.testmod(messages).failed == 0
