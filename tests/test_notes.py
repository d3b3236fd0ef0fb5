"""The notes a graded notebook carries for the class report."""

import doctest

import nbformat
import pytest

from grading import notes
from grading.notes import add_note


def test_doctests():
    assert doctest.testmod(notes).failed == 0


def test_notes_have_known_kinds():
    nb = nbformat.v4.new_notebook()
    with pytest.raises(ValueError, match="unknown kind"):
        add_note(nb, "bad-luck", "no such kind")
    add_note(nb, "timed-out", "a cell ran too long", cell="ex1")
    add_note(nb, "timed-out", "a cell ran too long", cell="ex1")  # the same note once
    assert nb.metadata["grading_notes"] == [{"kind": "timed-out", "detail": "a cell ran too long", "cell": "ex1"}]
