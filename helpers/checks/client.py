"""The student's side of a judged check: answer the judge's questions, print its verdict.

A judged check runs in two processes. The *judge* (the top-level package :mod:`judge`) holds the
game, the cases, the expected answers and the scoring; the student's kernel only answers its
questions: "call your function with these plain inputs", "which action in this state?". What
crosses is plain data (:mod:`helpers.checks.wire`), so nothing in the kernel can read or change
what the student's answer is compared with.

A test cell calls a thin checker, which calls :func:`run_check`::

    run_check("cartpole.BetterAgent", {"seeds": list(range(10)), "target": 150},
              {"agent_class": BetterAgent}, "Exercise 2")

It prints the judge's praise (stdout only) or raises :class:`helpers.checks.CheckFailed`.
While a notebook is graded, the judge runs in the grader (:mod:`grading.judge_host`), which
records every verdict itself; the kernel reaches it through the Unix socket named in the
environment variable ``INTRO_AI_JUDGE``. Otherwise ``run_check`` starts a judge process of its own
(once per kernel) with ``sys.executable``; the socket is the C type, whose methods cannot be
swapped from Python.
"""

from __future__ import annotations

import os
import sys
import traceback

import _socket
from _socket import socket as _CSocket  # the C type: its methods cannot be swapped from Python

from helpers.checks import CheckFailed, checker, not_done_message, passed
from helpers.checks.wire import (
    ADDRESS_VARIABLE, JudgeGone, NotPlain, PipeChannel, SocketChannel, Unplain, stream_request, to_plain, untag,
)

# Read once, when the course's modules are imported (the grading guard puts module values back).
_ADDRESS = os.environ.get(ADDRESS_VARIABLE) or None
_HELPERS_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
_ROOT = os.path.dirname(_HELPERS_DIR)

TELL_TEACHER = "This is not a mistake in your answer: tell your teacher."


# -- the kernel's side of one check ----------------------------------------------------------------

class JudgeStopped(BaseException):
    """Raised inside the student's code when the judge has seen enough to fail the check.

    A BaseException, so that ``except Exception`` in a game loop does not swallow it (the judge
    has recorded the failure already; swallowing it changes nothing).
    """


def _where(error) -> str:
    """Where in the student's code an error happened, as ``line 3 of your cell: `x = 1 / 0```."""
    frames = traceback.extract_tb(error.__traceback__)
    skip = (_HELPERS_DIR + os.sep, sys.prefix + os.sep, sys.base_prefix + os.sep)
    for frame in reversed(frames):
        if frame.filename.startswith(skip) or frame.filename.startswith("<frozen"):
            continue
        line = (frame.line or "").strip()
        return f"line {frame.lineno}, in {frame.name}" + (f": `{line}`" if line else "")
    return ""


class _Lent:
    """An object of the judge's (a game, an agent of its own) seen from the student's code."""

    def __init__(self, session, number, type_name, methods):
        object.__setattr__(self, "_lent", (session, number, type_name, tuple(methods)))

    def __getattr__(self, name):
        session, number, type_name, methods = object.__getattribute__(self, "_lent")
        if name not in methods:
            allowed = " and ".join(f".{m}()" for m in methods)
            raise AttributeError(f"the {type_name} in this check only has {allowed}, not .{name}")

        def method(*args, **kwargs):
            __tracebackhide__ = True
            return session.ask_lent(number, name, args, kwargs)

        method.__name__ = name
        return method

    def __setattr__(self, name, value):
        raise AttributeError(f"the {object.__getattribute__(self, '_lent')[2]} in this check cannot be changed")

    def __repr__(self):
        return f"<{object.__getattribute__(self, '_lent')[2]} of the check>"


_EXCEPTIONS = {"ValueError": ValueError, "TypeError": TypeError, "AttributeError": AttributeError,
               "IndexError": IndexError, "KeyError": KeyError}


class KernelSession:
    """The student's objects during one check, and the answers to the judge's questions.

    ``objects`` maps the names the task uses (``"agent_class"``) to the student's objects.
    ``request`` sends a message to the judge and returns its reply (serving nested questions).
    """

    def __init__(self, objects: dict, request=None):
        self.names = dict(objects)
        self.kept = {}
        self.request = request

    # objects the judge refers to
    def _resolve(self, tag):
        if "__handle__" in tag:
            return self.kept[tag["__handle__"]]
        return _Lent(self, tag["__lent__"], tag.get("type", "object"), tag.get("methods", ()))

    def _target(self, target):
        if type(target) is str:
            return self.names[target]
        return self._resolve(target)

    def _keep(self, value) -> int:
        number = len(self.kept) + 1
        self.kept[number] = value
        return number

    def _result(self, value, label):
        try:
            return {"op": "reply", "value": to_plain(value)}
        except Unplain:
            return {"op": "reply", "handle": self._keep(value), "type": type(value).__name__}
        except NotPlain as what:
            return {"op": "reply", "rejected": (
                f"{label} gave back {what}, not plain data. Give back a plain value (a number such as "
                "0, 1 or 2.5, a list, True/False), not an object of a class you made.")}

    def handle(self, message):
        """Answer one question of the judge's."""
        op = message.get("op")
        if op == "batch":  # several calls in one round trip (the games a check plays side by side)
            return self._handle_batch(message)
        try:
            if op == "make_env":
                import helpers

                return self._result_handle(helpers.make(message["env_id"], **message.get("kwargs", {})))
            if op == "keep":
                return self._result_handle(untag(message["args"], self._resolve)[0])
            if op == "value":
                return self._result(self._target(message["target"]), "the value")
            target = self._target(message["target"])
            args = untag(message.get("args", []), self._resolve)
            kwargs = untag(message.get("kwargs", {}), self._resolve)
        except Exception as error:  # a malformed question is the judge's mistake
            return {"op": "reply", "crash": f"{type(error).__name__}: {error}"}
        return self._answer_call(op, message, target, args, kwargs)

    def _handle_batch(self, message):
        replies = []
        for call in message.get("calls", []):
            replies.append(self.handle(call) if call.get("op") in ("call", "call_method") else
                           {"op": "reply", "crash": f"unknown question in a batch {call.get('op')!r}"})
            if "value" not in replies[-1] and "handle" not in replies[-1]:
                break  # the first problem ends the batch, as it would end a game
        return {"op": "reply", "replies": replies}

    def _answer_call(self, op, message, target, args, kwargs):
        """Run the student's code the question asks for: what it gives back, or how it failed."""
        named = message.get("target") if type(message.get("target")) is str else None
        label = message.get("label") or named or type(target).__name__
        try:
            if op == "call":
                value = target(*args, **kwargs)
            elif op == "call_method":
                label = message.get("label") or message["method"]
                value = getattr(target, message["method"])(*args, **kwargs)
            elif op == "get_attr":
                label = message.get("label") or message["name"]
                value = getattr(target, message["name"])
            elif op == "set_attr":
                setattr(target, message["name"], args[0])
                value = None
            else:
                return {"op": "reply", "crash": f"unknown question {op!r}"}
        except NotImplementedError:
            return {"op": "reply", "notdone": True}
        except JudgeStopped:
            return {"op": "reply", "aborted": True}
        except Exception as error:
            return {"op": "reply", "error": {"kind": type(error).__name__, "message": str(error)[:800],
                                              "where": _where(error), "label": str(label)[:80]}}
        return self._result(value, label)

    def _result_handle(self, value):
        return {"op": "reply", "handle": self._keep(value), "type": type(value).__name__}

    def ask_lent(self, number, method, args, kwargs):
        """Call a method of an object the judge lent (``env.step(action)``)."""
        __tracebackhide__ = True
        label = f"{method}()"
        try:
            message = {"op": "lent", "id": number, "method": method,
                       "args": to_plain(list(args)), "kwargs": to_plain(dict(kwargs))}
        except NotPlain as what:
            raise TypeError(f"{label} was given {what}; give it plain values (a number such as 0 or 1)") from None
        reply = self.request(message)
        if "abort" in reply:
            raise JudgeStopped(reply["abort"])
        if "raise" in reply:
            kind = _EXCEPTIONS.get(reply["raise"].get("kind"), RuntimeError)
            raise kind(reply["raise"].get("message", ""))
        return untag(reply.get("value"), self._resolve)


# -- starting a check ------------------------------------------------------------------------------

_LOCAL = {}  # the judge process this kernel started (outside grading): "process", "errors"


def _judge_command():
    bootstrap = (
        "import sys, types; "
        f"helpers = types.ModuleType('helpers'); helpers.__path__ = [{_HELPERS_DIR!r}]; "
        "sys.modules['helpers'] = helpers; "
        f"sys.path.insert(0, {_ROOT!r}); "
        "from judge.session import main; main()"
    )
    return [sys.executable, "-I", "-c", bootstrap]


def _clean_environment():
    keep = ("PATH", "HOME", "LANG", "LC_ALL", "SYSTEMROOT", "TMPDIR", "TEMP", "TMP")
    env = {k: os.environ[k] for k in keep if k in os.environ}
    env.update(PYTHONDONTWRITEBYTECODE="1", PYTHONWARNINGS="ignore", PYTHONIOENCODING="utf-8")
    return env


def _local_judge():
    process = _LOCAL.get("process")
    if process is not None and process.poll() is None:
        return _LOCAL["channel"]
    import subprocess
    import tempfile

    errors = tempfile.TemporaryFile()
    # A session of its own: the kernel's shutdown signals every child in its process group and waits
    # until none is left, which a judge it never reaps made last 5 s. The judge ends when its stdin
    # closes, as it does when the kernel stops or restarts.
    process = subprocess.Popen(_judge_command(), stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=errors,
                               env=_clean_environment(), cwd=_ROOT, close_fds=True,
                               start_new_session=os.name != "nt")
    _LOCAL.update(process=process, errors=errors, channel=PipeChannel(process.stdout, process.stdin))
    return _LOCAL["channel"]


def _forget_local_judge():
    process = _LOCAL.pop("process", None)
    _LOCAL.pop("channel", None)
    if process is not None:
        try:
            process.kill()
            process.wait(timeout=5)
        except Exception:
            pass


def _local_errors() -> str:
    errors = _LOCAL.get("errors")
    if errors is None:
        return ""
    try:
        errors.seek(0)
        text = errors.read().decode("utf-8", "replace").strip()
    except OSError:
        return ""
    return text.splitlines()[-1] if text else ""


def _connect():
    if _ADDRESS is None:
        return _local_judge(), None
    if _ADDRESS.startswith("tcp:"):  # where there are no Unix sockets (Windows): the grader's localhost port
        sock = _CSocket(_socket.AF_INET, _socket.SOCK_STREAM)
        sock.connect(("127.0.0.1", int(_ADDRESS.rsplit(":", 1)[1])))
    else:
        sock = _CSocket(_socket.AF_UNIX, _socket.SOCK_STREAM)
        sock.connect(_ADDRESS[len("unix:"):] if _ADDRESS.startswith("unix:") else _ADDRESS)
    channel = SocketChannel(sock)
    return channel, channel


def _crash(detail: str) -> CheckFailed:
    detail = f" ({detail})" if detail else ""
    return CheckFailed(f"The checker itself stopped working{detail}. {TELL_TEACHER}")


def run_check(task: str, params: dict, objects: dict, exercise: str) -> None:
    """Have the judge run ``task`` with ``params`` on the student's ``objects``; show its verdict.

    ``task`` names a :class:`judge.toolkit.Task` as ``"module.ClassName"`` (module under
    ``judge.lessons``); ``params`` must be plain data (ranges become lists); ``objects``
    maps the names the task calls to the student's objects. Prints the praise, or raises
    :class:`CheckFailed` with the judge's message.
    """
    __tracebackhide__ = True
    start = {"op": "start", "task": task, "params": to_plain(_listed(params)), "exercise": str(exercise),
             "objects": sorted(objects)}
    try:
        channel, closable = _connect()
    except OSError as error:
        raise _crash(f"could not start it: {type(error).__name__}: {error}") from None
    session = KernelSession(objects)
    session.request = stream_request(channel, session.handle)
    finished = False
    try:
        reply = session.request(start)
        finished = True
    except JudgeGone:
        detail = _local_errors() if closable is None else ""
        if closable is None:
            _forget_local_judge()
        raise _crash(detail or "it stopped answering") from None
    finally:
        if closable is not None:
            closable.close()
        elif not finished:
            _forget_local_judge()  # stopped half-way (an interrupt): start afresh next time
    verdict, message = reply.get("verdict"), reply.get("message", "")
    if verdict == "pass":
        passed(message)
        return
    if verdict == "notdone":
        raise CheckFailed(not_done_message(exercise), exercise, not_done=True)
    if verdict == "fail":
        raise CheckFailed(message, not_done=reply.get("not_done") is True)
    raise _crash(message)


def class_name(agent_class) -> str:
    """The name of the student's class (or of an object's class), for the judge's words."""
    return str(getattr(agent_class, "__name__", type(agent_class).__name__))


def run_agent_check(task: str, agent_class, params: dict, exercise: str) -> None:
    """:func:`run_check` for an agent class that the judge makes with a game of its own; the class's
    name goes with ``params`` (as ``agent_name``), for the judge's words."""
    __tracebackhide__ = True
    run_check(task, {**params, "agent_name": class_name(agent_class)}, {"agent_class": agent_class}, exercise)


def _listed(params):
    out = {}
    for key, value in params.items():
        if isinstance(value, range):
            value = list(value)
        elif type(value) is tuple:
            value = list(value)
        elif isinstance(value, (list, tuple)):
            value = [list(v) if isinstance(v, (range, tuple)) else v for v in value]
        out[key] = value
    return out


def judged(function):
    """Mark a checker whose verdict comes from the judge (see :func:`run_check`).

    It is also a :func:`helpers.checks.checker`. While a notebook is graded, a test cell that
    calls a judged checker scores only if the judge itself recorded a passing verdict for it.
    """
    wrapped = checker(function)
    wrapped.judged = True
    return wrapped
