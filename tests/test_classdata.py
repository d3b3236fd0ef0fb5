"""The class report's data, read from the gradebook and the course folders.

Reading whole simulated classes is in tests/test_classreport.py.
"""

import doctest

from grading import classdata


def test_doctests():
    assert doctest.testmod(classdata).failed == 0
