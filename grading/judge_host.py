"""The judge while a notebook is graded: outside the kernel, in the grader, recording every verdict.

:class:`grading.execute.GuardedExecute` starts a :class:`JudgeHost` for each notebook and gives
the kernel its address (a Unix socket) in the environment variable ``INTRO_AI_JUDGE``. The
kernel's checkers (:func:`helpers.checks.client.run_check`) connect to it; the host runs the task
(:mod:`judge.session`) and keeps the verdict. After each test cell the grader asks
:meth:`JudgeHost.cell_problem`: a cell in which the judge failed a check, or which calls a judged
checker whose verdict never arrived, gets an error output (and scores 0), whatever the kernel
printed.

>>> count_calls("check_solved(Agent)\\nprint(1)\\ncheck_solved(Agent, seeds=range(5))", {"check_solved"})
2
"""

from __future__ import annotations

import ast
import os
import shutil
import socket
import tempfile
import threading

from nbformat.notebooknode import from_dict

from grading.notes import add_note
from helpers.checks import not_done_message
from helpers.checks.wire import ADDRESS_VARIABLE, SocketChannel


def judged_checkers() -> set[str]:
    """The names of the checkers whose verdicts come from the judge (marked with ``@judged``)."""
    import importlib
    import pkgutil

    import helpers.checks

    names = set()
    for info in pkgutil.iter_modules(helpers.checks.__path__, "helpers.checks."):
        try:
            module = importlib.import_module(info.name)
        except Exception:
            continue
        names.update(name for name, value in vars(module).items() if getattr(value, "judged", False) is True)
    return names


def count_calls(source: str, names: set[str]) -> int:
    """How many calls to the functions ``names`` the code ``source`` makes (0 if it does not parse)."""
    lines = [line for line in source.split("\n") if not line.lstrip().startswith(("%", "!"))]
    try:
        tree = ast.parse("\n".join(lines))
    except SyntaxError:
        return 0
    count = 0
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            func = node.func
            name = func.id if isinstance(func, ast.Name) else func.attr if isinstance(func, ast.Attribute) else None
            count += name in names
    return count


class JudgeHost:
    """A judge on a Unix socket, for one notebook's kernels; ``sessions`` lists every check it ran.

    Each session is a dict: ``task``, ``exercise``, ``verdict`` (None until it has one: ``pass``,
    ``fail``, ``notdone`` or ``crash``) and ``message``.
    """

    def __init__(self):
        self.folder = tempfile.mkdtemp(prefix="intro-ai-judge-")
        self.path = os.path.join(self.folder, "judge.sock")
        self.sessions: list[dict] = []
        self._lock = threading.Lock()
        if hasattr(socket, "AF_UNIX"):
            self._server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            self._server.bind(self.path)
            os.chmod(self.path, 0o600)
            self._address = self.path  # a plain path: a sandboxed kernel gets its folder bound in
        else:  # Windows
            self._server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            self._server.bind(("127.0.0.1", 0))
            self._address = f"tcp:127.0.0.1:{self._server.getsockname()[1]}"
        self._server.listen(8)
        self._closed = False
        self._names: set[str] | None = None
        threading.Thread(target=self._accept, name="judge-host", daemon=True).start()

    @property
    def address(self) -> str:
        return self._address

    @property
    def environment(self) -> dict:
        """What to add to the kernel's environment so its checkers find this judge."""
        return {ADDRESS_VARIABLE: self.address}

    # -- serving --------------------------------------------------------------------------------------
    def _accept(self):
        while not self._closed:
            try:
                conn, _ = self._server.accept()
            except OSError:
                return
            threading.Thread(target=self._serve, args=(conn,), name="judge-session", daemon=True).start()

    def _serve(self, conn):
        from judge.session import serve

        current = {}

        def record(message, reply):
            with self._lock:
                if reply is None:
                    current["session"] = {"task": str(message.get("task")), "exercise": str(message.get("exercise")),
                                          "verdict": None, "message": ""}
                    self.sessions.append(current["session"])
                else:
                    current["session"].update(verdict=reply.get("verdict"), message=str(reply.get("message", "")))

        channel = SocketChannel(conn)
        try:
            serve(channel, on_verdict=record)
        finally:
            channel.close()

    # -- what the grader asks -----------------------------------------------------------------------
    def mark(self) -> int:
        with self._lock:
            return len(self.sessions)

    def since(self, mark: int) -> list[dict]:
        with self._lock:
            return [dict(s) for s in self.sessions[mark:]]

    def cell_problem(self, mark: int, source: str) -> str | None:
        """Why the test cell that ran since ``mark`` must not score, in words for the feedback (None: it may)."""
        if self._names is None:
            self._names = judged_checkers()
        sessions = self.since(mark)
        for session in sessions:
            verdict = session["verdict"]
            if verdict is None:
                return ("The check did not finish: the code it tested stopped it before the judge gave its "
                        "verdict, so this test does not count.")
            if verdict == "fail":
                return session["message"]
            if verdict == "notdone":
                return not_done_message(session["exercise"])
            if verdict == "crash":
                return f"The checker itself stopped working ({session['message']}). Tell your teacher."
        expected = count_calls(source, self._names)
        if len(sessions) < expected:
            return ("This test's check never reached the judge, so it does not count (the notebook changed "
                    "how checks run).")
        return None

    def close(self):
        self._closed = True
        try:
            self._server.close()
        except OSError:
            pass
        shutil.rmtree(self.folder, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def check_test_cell(host: "JudgeHost | None", nb, cell, mark: int, label: str) -> None:
    """After a test cell: give it an error output if the judge says it must not score."""
    if host is None:
        return
    problem = host.cell_problem(mark, cell.source)
    if problem is None:
        return
    outputs = list(cell.get("outputs", []))
    if any(o.get("output_type") == "error" for o in outputs):
        return  # it fails already, with its own message
    outputs.append(from_dict({"output_type": "error", "ename": "CheckFailed", "evalue": problem,
                              "traceback": [f"\x1b[0;31mCheckFailed\x1b[0m: {problem}"]}))
    cell.outputs = outputs
    add_note(nb, "tests-tampered", "the judge did not pass this test, but the notebook showed no failure", cell=label)
