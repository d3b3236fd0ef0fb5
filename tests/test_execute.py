"""GuardedExecute's pieces one by one: the sandbox switch, the guard's answers, time limits.

Grading whole notebooks with it in nbgrader is in tests/test_hostile.py and tests/test_term.py.
"""

import itertools
import os

import nbformat
import pytest

from grading import notes, sandbox as sandboxing
from grading.execute import GuardedExecute


KERNEL = {"name": "python3", "display_name": "Python 3", "language": "python"}


def _guarded(tmp_path, **settings):
    from traitlets.config import Config

    config = Config()
    config.CourseDirectory.root = str(tmp_path)
    for name, value in settings.items():
        setattr(config.GuardedExecute, name, value)
    executor = GuardedExecute(config=config)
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
    assert [n["kind"] for n in notes.notes_of(nb)] == ["no-sandbox"]


@pytest.mark.skipif(sandboxing.bubblewrap_problem() is not None, reason=str(sandboxing.bubblewrap_problem()))
def test_a_sandboxed_kernel_manager_talks_over_sockets_in_its_own_folder(tmp_path):
    executor = _guarded(tmp_path, sandbox="bubblewrap")
    nb = executor.nb = nbformat.v4.new_notebook(metadata={"kernelspec": KERNEL})
    with executor._sandboxed(nb):
        km = executor.create_kernel_manager()
        assert isinstance(km, sandboxing.SandboxedKernelManager) and km.transport == "ipc"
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
    execute = GuardedExecute()
    execute._student = "a student"
    execute.kc = _KernelClient([ValueError("Invalid Signature: b'0f'"), _guard_reply("someone else", '{"x": 2}'),
                                _guard_reply("asked", '{"x": 1}')])
    assert execute._kernel_call("__grading_guard__('n')") == {"x": 1}
    assert next(execute.kc.replies, None) is None


def test_a_guard_that_never_answers_with_a_good_signature_counts_as_gone():
    execute = GuardedExecute(guard_timeout=1)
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
        execute = GuardedExecute(config=config, timeout=120, time_factor=factor)
        execute._assignment = "03-lesson"
        limits[factor] = (execute._lesson_cell_limit("03-lesson"), execute._lesson_cell_limit(None))
    assert limits == {1: (30, 120), 2: (60, 240), 0.5: (15, 60)}
    with pytest.raises(ValueError, match="time_factor must be above 0"):
        GuardedExecute(config=config, timeout=120, time_factor=0)._lesson_cell_limit(None)
