"""helpers.checks: the shared pieces every checker uses, and how a failure looks in Jupyter."""

import re

import nbformat
import pytest
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError

import helpers.checks
from helpers.checks import WIDTH, CheckFailed, attempt, check, checker, passed, render_failure

ANSI = re.compile(r"\x1b\[[0-9;]*m")


def run(*sources, allow_errors=True):
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(src) for src in sources]
    NotebookClient(nb, allow_errors=allow_errors, kernel_name="python3", timeout=60).execute()
    return nb


def errors(cell):
    return [o for o in cell.outputs if o.output_type == "error"]


def test_doctests():
    import doctest

    assert doctest.testmod(helpers.checks).failed == 0


def test_passed_prints_to_stdout(capsys):
    passed("well done")
    out, err = capsys.readouterr()
    assert out == "✅ well done\n" and err == ""


def test_check_raises_the_message():
    check(True, "never shown")
    with pytest.raises(CheckFailed, match="^the mistake$"):
        check(False, "the mistake")


def test_attempt_names_the_exercise_of_a_stub():
    def stub():
        raise NotImplementedError()

    with pytest.raises(CheckFailed, match="Exercise 4 isn't done yet"):
        attempt(stub, exercise="Exercise 4")
    assert attempt(lambda x, y=1: x + y, 2, y=3) == 5


def test_attempt_lets_real_bugs_through():
    with pytest.raises(ZeroDivisionError):
        attempt(lambda: 1 / 0)


def test_checker_keeps_the_message_and_drops_the_inner_frames():
    def deep_inside():
        check(False, "your agent pushed left")

    @checker
    def check_something(answer):
        """Docs survive wrapping."""
        deep_inside()

    with pytest.raises(CheckFailed, match="pushed left") as failure:
        check_something(1)
    frames = [entry.name for entry in failure.traceback]
    assert "deep_inside" not in frames and "check" not in frames
    assert check_something.__doc__ == "Docs survive wrapping."
    assert checker(lambda: 7)() == 7


def test_checker_names_the_exercise_of_its_failure():
    @checker
    def check_thing(answer, *, exercise="Exercise 3"):
        check(answer == 1, "not one")

    with pytest.raises(CheckFailed) as failure:
        check_thing(2)
    assert failure.value.exercise == "Exercise 3"
    with pytest.raises(CheckFailed) as failure:
        check_thing(2, exercise="Exercise 7")
    assert failure.value.exercise == "Exercise 7"


LONG = ("With q-values [0.2, 0.7, 0.2, 0.7] and epsilon=0, actions [1, 3] tie for best, but your function always "
        "chose [1]. Break ties at random: rng.choice(...) among the positions of the best value "
        "(np.flatnonzero(q_values == np.max(q_values))). Otherwise a new agent always walks the same way.")


def test_a_failure_renders_as_one_short_wrapped_block():
    text = render_failure(LONG, "Exercise 2")
    lines = text.split("\n")
    assert lines[0] == "❌ Exercise 2 is not right yet (CheckFailed)"
    assert all(len(line) <= WIDTH for line in lines) and len(lines) >= 4
    assert " ".join(" ".join(lines[1:-1]).split()) == " ".join(LONG.split())  # every word kept, in order
    assert lines[-1] == "→ Change your answer in the Exercise 2 cell, run that cell, then run this test again."
    assert "Traceback" not in text and "File" not in text


def test_a_list_of_mistakes_keeps_its_bullets():
    message = "2 of the 5 steps need another look:\n• " + LONG + "\n• step 3 is 'clean'."
    lines = render_failure(message, "Exercise 3").split("\n")
    assert lines[1] == "2 of the 5 steps need another look:"
    assert lines[2].startswith("• With q-values") and lines[3].startswith("  ")
    assert "• step 3 is 'clean'." in lines


def test_an_unfinished_exercise_says_so_once():
    text = render_failure(helpers.checks.not_done_message("Exercise 1"), "Exercise 1", not_done=True)
    assert text.startswith("⏳ Exercise 1 is not done yet (CheckFailed)\nExercise 1 isn't done yet:")
    assert text.count("run this test again") == 1


def test_a_broken_check_does_not_send_the_student_back_to_their_answer():
    text = render_failure("The checker itself stopped working. This is not a mistake in your answer: "
                          "tell your teacher.", "Exercise 1")
    assert "Change your answer" not in text


def test_a_failure_without_an_exercise_still_renders():
    assert CheckFailed("your agent pushed left.")._render_traceback_() == [
        "❌ Not right yet (CheckFailed)", "your agent pushed left.",
        "→ Change your answer above, run that cell, then run this test again."]
    assert str(CheckFailed("the message", "Exercise 1")) == "the message"  # the message alone, for nbgrader


@pytest.mark.slow
def test_in_jupyter_a_failed_check_shows_its_block_and_no_traceback():
    nb = run(
        "from helpers.checks.quiz import check_workflow\n"
        "workflow = ['train', 'get data', 'clean', 'test', 'improve']\n"
        "check_workflow(workflow)",
        "from helpers.checks import check\ncheck(False, " + repr(LONG) + ")",
        "def broken():\n    return 1 / 0\nbroken()",
    )
    (failure,) = errors(nb.cells[0])
    assert failure.ename == "CheckFailed"  # nbgrader scores the cell 0
    lines = ANSI.sub("", "\n".join(failure.traceback)).split("\n")
    assert lines[0] == "❌ Exercise 3 is not right yet (CheckFailed)"
    assert lines[1] == "3 of the 5 steps need another look:"
    assert "step 1 is 'train', which is too early" in lines[2]
    assert not [line for line in lines if "---->" in line or "File " in line or "helpers/checks" in line]
    assert all(len(line) <= WIDTH for line in lines)
    (long,) = errors(nb.cells[1])
    long_lines = ANSI.sub("", "\n".join(long.traceback)).split("\n")
    assert len(long_lines) >= 4 and all(len(line) <= WIDTH for line in long_lines)
    assert long.evalue == LONG  # the message itself, which the feedback of hidden-test cells shows
    (bug,) = errors(nb.cells[2])  # a student's own bug keeps its full traceback
    assert bug.ename == "ZeroDivisionError"
    assert "broken()" in ANSI.sub("", "\n".join(bug.traceback))
    with pytest.raises(CellExecutionError, match="pushed left"):
        run("from helpers.checks import check\ncheck(False, 'your agent pushed left')", allow_errors=False)


@pytest.mark.slow
def test_in_jupyter_the_judges_verdict_decides_between_not_done_and_not_right():
    nb = run(
        "from helpers.checks.qlearning import check_decay_epsilon\n"
        "def decay_epsilon(epsilon, epsilon_decay, epsilon_min):\n    raise NotImplementedError()\n"
        "check_decay_epsilon(decay_epsilon)",
        "from helpers.checks.mountaincar_q import check_trained_agent\ncheck_trained_agent(None, object)",
        "def decay_epsilon(epsilon, epsilon_decay, epsilon_min):\n    return 1 / 0\n"
        "check_decay_epsilon(decay_epsilon)",
    )
    heads = [ANSI.sub("", errors(cell)[0].traceback[0]) for cell in nb.cells]
    assert heads == ["⏳ Exercise 3 is not done yet (CheckFailed)",  # the stub (the judge's notdone verdict)
                     "⏳ Exercise 4 is not done yet (CheckFailed)",  # no trained agent (the lesson's own words)
                     "❌ Exercise 3 is not right yet (CheckFailed)"]  # a crash


@pytest.fixture
def shell():
    """A real IPython shell, as a notebook's kernel has one."""
    from IPython.core.interactiveshell import InteractiveShell

    instance = InteractiveShell.instance()
    yield instance
    InteractiveShell.clear_instance()


def hc_failure():
    from helpers.checks import CheckFailed

    return CheckFailed


def run_in(shell, source):
    return shell.run_cell(source, store_history=True)  # as a kernel runs a cell: In[...] keeps it


CHECK_CELL = "from helpers.checks import stale_answer_note\nnote = stale_answer_note()\nto_box, ROWS"


def test_a_check_after_a_cell_with_a_syntax_error_says_it_tests_the_old_answer(shell):
    run_in(shell, "def to_box(value):\n    return 0\nROWS = 162\n")
    run_in(shell, "def to_box(value)\n    return 1\nROWS = 200\n")  # missing colon: nothing ran
    run_in(shell, CHECK_CELL)
    note = shell.user_ns["note"]
    assert "stopped with SyntaxError (line 1)" in note and "`ROWS`, `to_box`" in note


def test_only_the_names_after_the_error_are_old(shell):
    run_in(shell, "ROWS = 1\ndef to_box(value):\n    return 0\n")
    run_in(shell, "ROWS = 2\nboom\ndef to_box(value):\n    return 1\n")  # NameError on line 2
    run_in(shell, CHECK_CELL)
    note = shell.user_ns["note"]
    assert "stopped with NameError" in note and "`to_box`" in note and "ROWS" not in note


@pytest.mark.parametrize("before", [
    "def to_box(value):\n    return 1\n",   # ran fine
    "raise NotImplementedError()",          # an untouched stub cell defines nothing
    "def other():\n    pass\nboom\n",       # failed, but defines nothing the check uses
])
def test_no_note_when_the_check_tests_the_latest_answer(shell, before):
    run_in(shell, "def to_box(value):\n    return 0\nROWS = 162\n")
    run_in(shell, before)
    run_in(shell, CHECK_CELL)
    assert shell.user_ns["note"] == ""


def test_a_checker_adds_the_note_to_its_verdict(shell, capsys):
    run_in(shell, "import helpers.checks as hc\n"
                   "@hc.checker\ndef check_it(x, exercise='Exercise 1'):\n    hc.check(x == 1, 'x should be 1.')\n"
                   "    hc.passed('x is 1.')\n")
    run_in(shell, "x = 1")
    run_in(shell, "x = 2 +")
    run_in(shell, "check_it(x)")
    out = capsys.readouterr().out
    assert out.index("tested what `x` held from an earlier run") < out.index("x is 1.")  # said before the ✅
    run_in(shell, "x = 3")
    run_in(shell, "x = 1 +")
    failed = run_in(shell, "check_it(x)")
    assert isinstance(failed.error_in_exec, hc_failure()) and "tested what `x` held" in capsys.readouterr().out
