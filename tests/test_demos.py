"""helpers.needs: demo cells wait politely for unfinished exercises."""

import pytest

import helpers


def test_needs_turns_a_stub_into_a_friendly_line(capsys):
    with helpers.needs("Exercise 2"):
        raise NotImplementedError()
    out = capsys.readouterr().out
    assert "waiting for Exercise 2" in out


def test_needs_lets_errors_of_the_demo_itself_through():
    with pytest.raises(ZeroDivisionError):
        with helpers.needs("Exercise 2"):
            1 / 0


@pytest.fixture
def shell():
    """A real IPython shell: each cell is code of its own, as in a notebook."""
    from IPython.core.interactiveshell import InteractiveShell

    instance = InteractiveShell.instance()
    yield lambda source: instance.run_cell(source, store_history=True)
    InteractiveShell.clear_instance()


def test_an_answer_that_crashes_a_demo_is_named_in_two_lines(shell, capsys):
    shell("import helpers\nclass Pilot:\n    def get_action(self, state):\n        return stat[1]\n")
    result = shell("with helpers.needs('Exercise 1'):\n"
                   "    helpers.evaluate(helpers.make('CartPole-v1'), Pilot(), seeds=[0])")
    out = capsys.readouterr().out
    assert result.success, result.error_in_exec
    assert "❌ This cell stopped because of your Exercise 1 answer: NameError: name 'stat' is not defined" in out
    assert "line 4 in get_action: return stat[1]" in out and "Traceback" not in out


@pytest.mark.parametrize("demo, whose", [
    ("with helpers.needs('Exercise 1'):\n    helpers.evaluate(helpers.make('CartPole-v1'), pilot, seeds=[0])",
     "your Exercise 1 answer"),
    ("helpers.show_episode(helpers.make('CartPole-v1'), pilot, seed=0)", "your answer above"),
], ids=["needs", "show_episode"])
def test_an_action_the_game_refuses_is_named_without_a_traceback(shell, capsys, demo, whose):
    shell("import helpers\ndef pilot(state):\n    return 2.0\n")
    result = shell(demo)
    out = capsys.readouterr().out
    assert result.success, result.error_in_exec
    assert f"because of {whose}: CartPole-v1: your agent returned 2.0" in out and "Traceback" not in out


def test_needs_is_silent_when_the_work_is_done(capsys):
    with helpers.needs("Exercise 2"):
        value = 3
    assert value == 3 and capsys.readouterr().out == ""
