"""The bubblewrap sandbox a graded kernel may run in."""

import doctest
import os
import subprocess
import sys

import pytest

from grading import sandbox as sandboxing


def test_doctests():
    assert doctest.testmod(sandboxing).failed == 0


def test_a_missing_bubblewrap_is_named_with_how_to_install_it():
    problem = sandboxing.bubblewrap_problem("/nonexistent/bwrap")
    assert "bubblewrap (/nonexistent/bwrap) is not installed" in problem and "apt-get install bubblewrap" in problem


def test_the_sandbox_refuses_to_show_a_folder_that_holds_the_course(tmp_path):
    course = tmp_path / "course"
    course.mkdir()
    with pytest.raises(sandboxing.SandboxUnavailable, match="holds the course folder"):
        sandboxing.Sandbox(course / "autograded", course, readonly=[str(tmp_path)])


def test_the_sandbox_keeps_the_graders_environment_outside(tmp_path, monkeypatch):
    monkeypatch.setenv("TEACHER_TOKEN", "secret")
    sandbox = sandboxing.Sandbox(tmp_path, tmp_path / "course")
    socket_dir = tmp_path / "judge"
    socket_dir.mkdir()
    env = sandbox.environment({**os.environ, "LANG": "C.UTF-8", "GRADING_SOCKET": str(socket_dir / "s.sock")})
    assert "TEACHER_TOKEN" not in env and env["LANG"] == "C.UTF-8" and env["HOME"] == sandboxing.SANDBOX_HOME
    assert env["GRADING_SOCKET"] == str(socket_dir / "s.sock")  # added by the grader: goes in
    assert sandbox.shared == [str(socket_dir)]


@pytest.mark.skipif(sandboxing.bubblewrap_problem() is not None, reason=str(sandboxing.bubblewrap_problem()))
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
    sandbox = sandboxing.Sandbox(folder, tmp_path / "course", hidden=[key / "tasks", key / "server.py"],
                              readonly=[*sandboxing.python_dirs(), os.path.dirname(helpers.__file__), key])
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
