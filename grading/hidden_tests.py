"""A test cell's hidden tests: the lines between ``### BEGIN HIDDEN TESTS`` and ``### END HIDDEN TESTS``.

Students get test cells with these lines taken out; grading puts them back and runs them after
the visible part of the cell.
"""

from __future__ import annotations


def strip_hidden_tests(source: str) -> str:
    """A test cell as students have it: the lines between the hidden-test markers taken out.

    >>> strip_hidden_tests("check(a)\\n### BEGIN HIDDEN TESTS\\ncheck(b)\\n### END HIDDEN TESTS")
    'check(a)'
    """
    out, hidden = [], False
    for line in source.split("\n"):
        if "BEGIN HIDDEN TESTS" in line:
            hidden = True
        elif "END HIDDEN TESTS" in line:
            hidden = False
        elif not hidden:
            out.append(line)
    return "\n".join(out)


def split_hidden_tests(source: str) -> list[tuple[str, bool]] | None:
    r"""A test cell's code in the order it runs: (part, is_hidden); ``None`` without hidden tests.

    >>> split_hidden_tests("check(a)\n### BEGIN HIDDEN TESTS\ncheck(b)\n### END HIDDEN TESTS")
    [('check(a)', False), ('### BEGIN HIDDEN TESTS\ncheck(b)\n### END HIDDEN TESTS', True)]
    """
    lines = source.split("\n")
    begins = [i for i, line in enumerate(lines) if "BEGIN HIDDEN TESTS" in line]
    ends = [i for i, line in enumerate(lines) if "END HIDDEN TESTS" in line]
    if len(begins) != 1 or len(ends) != 1 or ends[0] < begins[0]:
        return None
    parts = [("\n".join(lines[:begins[0]]), False), ("\n".join(lines[begins[0]:ends[0] + 1]), True),
             ("\n".join(lines[ends[0] + 1:]), False)]
    return [(part, hidden) for part, hidden in parts if part.strip()]
