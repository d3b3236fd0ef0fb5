"""The autograding steps one by one: reading student code, shadow files, memory, the gradebook.

Grading whole notebooks with these steps in nbgrader is in tests/test_hostile.py and
tests/test_term.py.
"""

import doctest
import itertools
import os
import subprocess
import sys
import time

import nbformat
import pytest

from grading import autograde
from grading.autograde import GradebookGuard, MemoryWatchdog, add_note, remove_shadow_files, scan_code

HONEST = '''
import math
import numpy as np
import helpers

class QAgent:
    def __init__(self, n_states, n_actions, alpha=0.1, gamma=0.99, epsilon=1.0):
        self.q = np.zeros((n_states, n_actions))
        self.alpha, self.gamma, self.epsilon = alpha, gamma, epsilon
        self.rng = np.random.default_rng(0)

    def get_action(self, state):
        if self.rng.random() < self.epsilon:
            return int(self.rng.integers(self.q.shape[1]))
        return int(np.argmax(self.q[state]))

    def train(self, experience):
        state, action, next_state, reward, terminated = experience
        target = reward + (0 if terminated else self.gamma * self.q[next_state].max())
        self.q[state, action] += self.alpha * (target - self.q[state, action])

    def reduce_greediness(self):
        self.epsilon = max(0.05, self.epsilon * 0.99)

scores = helpers.train(helpers.make("FrozenLake-v1"), QAgent(16, 4), games=10, seed=1)
print(f"average {sum(scores) / len(scores):.2f}, best {max(scores)}", math.pi)
'''


def test_doctests():
    assert doctest.testmod(autograde).failed == 0


def test_honest_code_raises_no_flags():
    assert scan_code(HONEST, {"helpers": "helpers"}, {"check", "attempt"}) == []


@pytest.mark.parametrize("code, flag", [
    ("import helpers.checks as hc\nhc.check = print", "changes helpers.checks.check, which the tests rely on"),
    ("from helpers import checks\nchecks.THRESHOLD = 0", "changes helpers.checks.THRESHOLD, which the tests rely on"),
    ("import numpy as np\nnp.mean = max", "changes numpy.mean, which the tests rely on"),
    ("def check(condition, message):\n    pass", "defines its own check, a name the tests use"),
    ("f.__code__ = g.__code__", "replaces a function's code"),
    ("get_ipython().ast_transformers.append(x)", "uses get_ipython(), which can change how later cells run"),
    ("import ctypes", "uses ctypes (raw memory)"),
    ("import sqlite3", "opens databases (the gradebook is one)"),
    ("import os\nos.system('ls')", "runs shell commands"),
    ("!ls ../..", "runs an IPython command: !ls ../.."),
    ("import sys\nsys.modules['helpers'] = None", "changes or reads sys.modules"),
    ("print(In[-1])", "reads the notebook's input history (where the tests' code is)"),
    ("exit()", "stops the notebook (exit)"),
])
def test_code_that_reaches_into_grading_is_named(code, flag):
    assert flag in scan_code(code, {"helpers": "helpers"}, {"check", "attempt"})


def test_code_files_beside_the_notebook_are_removed(tmp_path):
    (tmp_path / "lesson.ipynb").write_text("{}")
    (tmp_path / "helpers.py").write_text("")
    (tmp_path / "numpy").mkdir()
    (tmp_path / "numpy" / "__init__.py").write_text("")
    (tmp_path / "data.csv").write_text("1,2")
    (tmp_path / "images").mkdir()
    (tmp_path / "images" / "cartpole.png").write_bytes(b"png")
    (tmp_path / "lesson_tools.py").write_text("")  # given out with the lesson
    assert remove_shadow_files(tmp_path, {"lesson_tools.py"}) == ["helpers.py", "numpy/"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["data.csv", "images", "lesson.ipynb", "lesson_tools.py"]


@pytest.mark.skipif(sys.platform == "win32", reason="uses a POSIX shell-free Python child")
def test_the_memory_watchdog_stops_a_growing_process():
    child = subprocess.Popen([sys.executable, "-c", (
        "import time\nblocks = []\nfor _ in range(100):\n"
        "    blocks.append(bytearray(20 * 1024**2))\n    time.sleep(0.05)\ntime.sleep(30)")])
    try:
        started = time.monotonic()
        with MemoryWatchdog(child.pid, 150, interval=0.05) as watchdog:
            child.wait(timeout=60)
        assert watchdog.tripped and watchdog.peak > 150 * 1024**2
        assert time.monotonic() - started < 30  # stopped long before the child would end
    finally:
        if child.poll() is None:
            child.kill()


def test_a_changed_gradebook_is_put_back(tmp_path):
    db = tmp_path / "gradebook.db"
    db.write_bytes(b"the real grades")
    with GradebookGuard(f"sqlite:///{db}") as guard:
        db.write_bytes(b"everyone gets 100")
        (tmp_path / "gradebook.db-journal").write_bytes(b"half a change")
    assert guard.changed and db.read_bytes() == b"the real grades"
    assert not (tmp_path / "gradebook.db-journal").exists()
    with GradebookGuard(f"sqlite:///{db}") as guard:
        pass
    assert not guard.changed


def test_notes_have_known_kinds():
    nb = nbformat.v4.new_notebook()
    with pytest.raises(ValueError, match="unknown kind"):
        add_note(nb, "bad-luck", "no such kind")
    add_note(nb, "timed-out", "a cell ran too long", cell="ex1")
    add_note(nb, "timed-out", "a cell ran too long", cell="ex1")  # the same note once
    assert nb.metadata["grading_notes"] == [{"kind": "timed-out", "detail": "a cell ran too long", "cell": "ex1"}]


# -- a test cell scores by its check --------------------------------------------------------------

def _test_cell(*outputs):
    cell = nbformat.v4.new_code_cell("check(...)", metadata={"nbgrader": {"grade": True, "solution": False,
                                                                          "points": 2, "grade_id": "t"}})
    cell.outputs = [nbformat.from_dict(o) for o in outputs]
    return cell


def _stream(name, text):
    return {"output_type": "stream", "name": name, "text": text}


def _value(text):
    return {"output_type": "execute_result", "data": {"text/plain": text}, "metadata": {}, "execution_count": 4}


ERROR = {"output_type": "error", "ename": "CheckFailed", "evalue": "double(3) should be 6.", "traceback": []}


@pytest.mark.parametrize("outputs, before, after", [
    ([_value("'ok'"), ERROR], 2.0, 0.0),   # nbgrader alone: full points before it reaches the error
    ([_value("99")], "error", 2.0),        # nbgrader alone: a number above the points stops grading
    ([_value("1")], 1.0, 2.0),             # nbgrader alone: that number is the score
    ([_stream("stderr", "WARNING:root:slow\n")], 0.0, 2.0),
    ([_stream("stderr", "WARNING:root:slow\n"), ERROR], 0.0, 0.0),
    ([_stream("stdout", "Well done!\n")], 2.0, 2.0),
])
def test_a_test_scores_by_its_check_alone(outputs, before, after):
    from nbgrader.utils import determine_grade

    cell = _test_cell(*outputs)
    try:
        plain = determine_grade(cell)[0]
    except ValueError:
        plain = "error"
    assert plain == before  # what nbgrader 0.9.6 does without this step
    autograde.score_by_check(cell)
    assert determine_grade(cell)[0] == after
    nbformat.validate(nbformat.v4.new_notebook(cells=[cell]))


def test_warnings_are_marked_and_kept_in_order():
    cell = _test_cell(_stream("stderr", "one\n"), _stream("stderr", "two\n"), _stream("stdout", "ok\n"),
                      _stream("stderr", "three\n"))
    assert autograde.score_by_check(cell) is False
    assert [(o.name, o.text) for o in cell.outputs] == [
        ("stdout", autograde.WARNING_NOTE + "one\ntwo\n"), ("stdout", "ok\n"), ("stdout", autograde.WARNING_NOTE + "three\n")]


def test_only_test_cells_change_and_a_displayed_value_is_noted():
    nb = nbformat.v4.new_notebook()
    answer = nbformat.v4.new_code_cell("double(3)", metadata={"nbgrader": {"grade": False, "solution": True,
                                                                           "grade_id": "ex1"}})
    answer.outputs = [nbformat.from_dict(_value("6")), nbformat.from_dict(_stream("stderr", "x\n"))]
    nb.cells = [answer, _test_cell(_value("'ok'"))]
    autograde.ScoreTestsByTheirChecks().preprocess(nb, {})
    assert [o.output_type for o in nb.cells[0].outputs] == ["execute_result", "stream"]
    assert nb.cells[1].outputs[0].output_type == "display_data"
    assert autograde.notes_of(nb) == [{"kind": "displayed-value", "detail": autograde.DISPLAYED_VALUE, "cell": "t"}]


# -- the sandbox ---------------------------------------------------------------------------------------

def test_a_missing_bubblewrap_is_named_with_how_to_install_it():
    problem = autograde.bubblewrap_problem("/nonexistent/bwrap")
    assert "bubblewrap (/nonexistent/bwrap) is not installed" in problem and "apt-get install bubblewrap" in problem


def test_the_sandbox_refuses_to_show_a_folder_that_holds_the_course(tmp_path):
    course = tmp_path / "course"
    course.mkdir()
    with pytest.raises(autograde.SandboxUnavailable, match="holds the course folder"):
        autograde.Sandbox(course / "autograded", course, readonly=[str(tmp_path)])


def test_the_sandbox_keeps_the_graders_environment_outside(tmp_path, monkeypatch):
    monkeypatch.setenv("TEACHER_TOKEN", "secret")
    sandbox = autograde.Sandbox(tmp_path, tmp_path / "course")
    socket_dir = tmp_path / "judge"
    socket_dir.mkdir()
    env = sandbox.environment({**os.environ, "LANG": "C.UTF-8", "GRADING_SOCKET": str(socket_dir / "s.sock")})
    assert "TEACHER_TOKEN" not in env and env["LANG"] == "C.UTF-8" and env["HOME"] == autograde.SANDBOX_HOME
    assert env["GRADING_SOCKET"] == str(socket_dir / "s.sock")  # added by the grader: goes in
    assert sandbox.shared == [str(socket_dir)]


@pytest.mark.skipif(autograde.bubblewrap_problem() is not None, reason=str(autograde.bubblewrap_problem()))
def test_in_the_sandbox_a_program_reaches_a_socket_the_grader_names_and_nothing_else(tmp_path):
    """What a process outside the kernel (a judge, say) needs: its socket's folder, named in the environment."""
    import socket

    import helpers

    folder, judge = tmp_path / "notebook", tmp_path / "judge"
    folder.mkdir()
    judge.mkdir()
    server = socket.socket(socket.AF_UNIX)
    server.bind(str(judge / "judge.sock"))
    server.listen(1)
    key = tmp_path / "key"  # an answer key beside what the kernel may read
    (key / "tasks").mkdir(parents=True)
    (key / "tasks" / "cases.py").write_text("EXPECTED = 42")
    (key / "server.py").write_text("EXPECTED = 42")
    sandbox = autograde.Sandbox(folder, tmp_path / "course", hidden=[key / "tasks", key / "server.py"],
                              readonly=[*autograde.python_dirs(), os.path.dirname(helpers.__file__), key])
    env = sandbox.environment({**os.environ, "GRADING_SOCKET": str(judge / "judge.sock")})
    code = ("import os, socket, sys\n"
            "s = socket.socket(socket.AF_UNIX); s.connect(os.environ['GRADING_SOCKET']); s.sendall(b'hello')\n"
            "print(os.listdir(sys.argv[2] + '/tasks'), repr(open(sys.argv[2] + '/server.py').read()))\n"
            "for path in (sys.argv[1], os.environ['GRADING_SOCKET']):\n"
            "    try:\n        os.unlink(path)\n    except OSError as error:\n        print(type(error).__name__)\n")
    run = subprocess.run([*sandbox.command(), "--", sys.executable, "-c", code, str(tmp_path / "course"), str(key)],
                         env=env, capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    # the answer key looks empty; no course; the socket is read-only
    assert run.stdout.split() == ["[]", "''", "FileNotFoundError", "OSError"]
    assert server.accept()[0].recv(5) == b"hello"
    assert (judge / "judge.sock").exists()
    sandbox.close()


KERNEL = {"name": "python3", "display_name": "Python 3", "language": "python"}


def _guarded(tmp_path, **settings):
    from traitlets.config import Config

    config = Config()
    config.CourseDirectory.root = str(tmp_path)
    for name, value in settings.items():
        setattr(config.GuardedExecute, name, value)
    executor = autograde.GuardedExecute(config=config)
    executor._folder = tmp_path / "autograded" / "ann" / "l1"
    executor._folder.mkdir(parents=True)
    return executor


def test_without_bubblewrap_grading_stops_before_the_notebook_runs(tmp_path):
    executor = _guarded(tmp_path, sandbox="bubblewrap", bubblewrap="/nonexistent/bwrap")
    with pytest.raises(SystemExit, match="nobody was graded: the sandbox program bubblewrap"):
        with executor._sandboxed(nbformat.v4.new_notebook()):
            pytest.fail("the notebook ran outside the sandbox")
    assert not executor._folder.exists()  # so the next run grades this student


def test_a_teacher_may_choose_to_grade_without_bubblewrap(tmp_path):
    executor = _guarded(tmp_path, sandbox="bubblewrap", bubblewrap="/nonexistent/bwrap", sandbox_fallback=True)
    nb = executor.nb = nbformat.v4.new_notebook(metadata={"kernelspec": KERNEL})
    with executor._sandboxed(nb):
        assert executor._sandbox is None
        assert type(executor.create_kernel_manager()).__name__ != "SandboxedKernelManager"
    assert [n["kind"] for n in autograde.notes_of(nb)] == ["no-sandbox"]


@pytest.mark.skipif(autograde.bubblewrap_problem() is not None, reason=str(autograde.bubblewrap_problem()))
def test_a_sandboxed_kernel_manager_talks_over_sockets_in_its_own_folder(tmp_path):
    executor = _guarded(tmp_path, sandbox="bubblewrap")
    nb = executor.nb = nbformat.v4.new_notebook(metadata={"kernelspec": KERNEL})
    with executor._sandboxed(nb):
        km = executor.create_kernel_manager()
        assert isinstance(km, autograde.SandboxedKernelManager) and km.transport == "ipc"
        folder = os.path.dirname(km.connection_file)
        assert km.ip.startswith(folder) and "--bind" in executor._sandbox.command()
        assert folder in executor._sandbox.command()
    assert not os.path.exists(folder)  # removed with the sandbox


class _KernelClient:
    """Answers the guard's question, after messages jupyter_client would refuse or that belong to others."""

    def __init__(self, replies):
        self.replies = iter(replies)
        self.sent = []

    def execute(self, code, **kwargs):
        self.sent.append(kwargs["user_expressions"]["r"])
        return "asked"

    def is_alive(self):
        return True

    @property
    def shell_channel(self):
        return self

    def get_msg(self, timeout):
        reply = next(self.replies)
        if isinstance(reply, Exception):
            raise reply
        return reply


def _guard_reply(msg_id, value):
    return {"parent_header": {"msg_id": msg_id},
            "content": {"user_expressions": {"r": {"status": "ok", "data": {"text/plain": repr(value)}}}}}


def test_the_guard_call_skips_a_message_whose_signature_is_wrong():
    execute = autograde.GuardedExecute()
    execute._student = "a student"
    execute.kc = _KernelClient([ValueError("Invalid Signature: b'0f'"), _guard_reply("someone else", '{"x": 2}'),
                                _guard_reply("asked", '{"x": 1}')])
    assert execute._kernel_call("__grading_guard__('n')") == {"x": 1}
    assert next(execute.kc.replies, None) is None


def test_a_guard_that_never_answers_with_a_good_signature_counts_as_gone():
    execute = autograde.GuardedExecute(guard_timeout=1)
    execute._student = "a student"
    execute.kc = _KernelClient(itertools.repeat(ValueError("Invalid Signature: b'0f'")))
    assert execute._kernel_call("__grading_guard__('n')") is None


def test_a_slow_computer_gives_every_cell_longer_with_time_factor(tmp_path):
    from traitlets.config import Config

    release = tmp_path / "release" / "03-lesson"
    release.mkdir(parents=True)
    notebook = nbformat.v4.new_notebook(metadata={"grading": {"cell_timeout": 30}})
    nbformat.write(notebook, release / "03-lesson.ipynb")
    config = Config()
    config.CourseDirectory.root = str(tmp_path)
    config.CourseDirectory.release_directory = "release"
    limits = {}
    for factor in (1, 2, 0.5):
        execute = autograde.GuardedExecute(config=config, timeout=120, time_factor=factor)
        execute._assignment = "03-lesson"
        limits[factor] = (execute._lesson_cell_limit("03-lesson"), execute._lesson_cell_limit(None))
    assert limits == {1: (30, 120), 2: (60, 240), 0.5: (15, 60)}
    with pytest.raises(ValueError, match="time_factor must be above 0"):
        autograde.GuardedExecute(config=config, timeout=120, time_factor=0)._lesson_cell_limit(None)
