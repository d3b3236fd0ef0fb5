"""A test cell's hidden tests, taken out and split off."""

import doctest

from grading import hidden_tests


def test_doctests():
    assert doctest.testmod(hidden_tests).failed == 0
