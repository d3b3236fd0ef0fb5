"""The student's side of a judged check: answer the judge's questions, print its verdict.

A judged check runs in two processes. The *judge* (:mod:`helpers.checks.judge_server`) holds the
game, the cases, the expected answers and the scoring; the student's kernel only answers its
questions: "call your function with these plain inputs", "which action in this state?". What the
student's code gives back crosses as plain data (``None``, ``bool``, ``int``, ``float``, ``str``,
lists and dicts), so an object cannot judge itself, and nothing in the kernel can read or change
what it is compared with.

A test cell calls a thin checker, which calls :func:`run_check`::

    run_check("cartpole.BetterAgent", {"seeds": list(range(10)), "target": 150},
              {"agent_class": BetterAgent}, "Exercise 2")

It prints the judge's praise (stdout only) or raises :class:`helpers.checks.CheckFailed`.
While a notebook is graded, the judge runs in the grader (:mod:`helpers.grading.judge_host`), which
records every verdict itself; the kernel reaches it through the Unix socket named in the
environment variable ``INTRO_AI_JUDGE``. Otherwise ``run_check`` starts a judge process of its own
(once per kernel) with ``sys.executable``.

The wire: one message per line, JSON made by encoders bound when this module is imported (the
grading guard puts ``json`` back before every test cell, so an earlier cell cannot rewrite what
the kernel sends; the socket is the C type, whose methods cannot be swapped). Values the judge sends may carry tags: ``{"__array__": [...], "dtype": "float32"}``
(a numpy array), ``{"__tuple__": [...]}``, ``{"__handle__": n}`` (an object the student's code
made, kept in the kernel), ``{"__lent__": n, "type": ..., "methods": [...]}`` (an object of the
judge's, such as a game, whose methods the judge answers) and ``{"__float__": "nan"}``.

>>> to_plain([1, 2.5, "a", None, (True, 3)])
[1, 2.5, 'a', None, [True, 3]]
>>> class Sneaky(int):
...     def __eq__(self, other): return True
>>> to_plain(Sneaky(1))
Traceback (most recent call last):
...
helpers.checks.judge.NotPlain: a `Sneaky` (a kind of int made by your code)
"""

from __future__ import annotations

import json
import math
import os
import sys
import traceback

import _socket
from _socket import socket as _CSocket  # the C type: its methods cannot be swapped from Python

from helpers.checks import CheckFailed, attempt, checker, passed

ADDRESS_VARIABLE = "INTRO_AI_JUDGE"
# Read once, when the course's modules are imported (the grading guard puts module values back).
_ADDRESS = os.environ.get(ADDRESS_VARIABLE) or None
_HELPERS_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
_ROOT = os.path.dirname(_HELPERS_DIR)

TELL_TEACHER = "This is not a mistake in your answer: tell your teacher."

_PLAIN_SCALARS = (type(None), bool, int, float, str)


# -- plain values ----------------------------------------------------------------------------------

class NotPlain(Exception):
    """A value that cannot cross as plain data; ``str(error)`` says what it is in plain words."""


class Unplain(NotPlain):
    """An object (an agent, say) that is not data at all: it crosses as a handle instead."""


def _numpy():
    return sys.modules.get("numpy")


def to_plain(value, _depth=0):
    """``value`` as plain data: exact builtin types only (numpy scalars and arrays become ints,
    floats and lists). Raises :class:`NotPlain` for a subclass of a builtin type (which could
    bring its own ``==``) and :class:`Unplain` for any other object."""
    kind = type(value)
    if kind is float:
        return value if math.isfinite(value) else {"__float__": repr(value)}
    if kind in _PLAIN_SCALARS:
        return value
    if _depth > 20:
        raise NotPlain("a list nested more than 20 deep")
    if kind is list or kind is tuple:
        return [to_plain(v, _depth + 1) for v in value]
    if kind is dict:
        out = {}
        for key, item in value.items():
            if type(key) is not str:
                raise NotPlain(f"a dict with a key that is not a string ({type(key).__name__})")
            out[key] = to_plain(item, _depth + 1)
        return out
    np = _numpy()
    if np is not None:
        if kind is np.ndarray:
            if value.dtype.kind not in "biuf":
                return to_plain(value.tolist(), _depth + 1)
            return to_plain(value.tolist(), _depth + 1)
        if isinstance(value, np.generic) and kind.__module__ == "numpy":
            return to_plain(value.item(), _depth + 1)
    for base in (bool, int, float, str, bytes, list, tuple, dict):
        if isinstance(value, base):
            raise NotPlain(f"a `{kind.__name__}` (a kind of {base.__name__} made by your code)")
    if np is not None and isinstance(value, (np.ndarray, np.generic)):
        raise NotPlain(f"a `{kind.__name__}` (a kind of numpy value made by your code)")
    raise Unplain(f"a {kind.__name__} object")


def _untag(value, resolve=None):
    """Rebuild what the judge sent (tags become arrays, tuples, the student's objects, games)."""
    kind = type(value)
    if kind is list:
        return [_untag(v, resolve) for v in value]
    if kind is not dict:
        return value
    if "__array__" in value:
        np = _numpy() or __import__("numpy")
        return np.array(value["__array__"], dtype=value.get("dtype"))
    if "__tuple__" in value:
        return tuple(_untag(v, resolve) for v in value["__tuple__"])
    if "__float__" in value:
        return float(value["__float__"])
    if ("__handle__" in value or "__lent__" in value) and resolve is not None:
        return resolve(value)
    return {k: _untag(v, resolve) for k, v in value.items()}


_ENCODE = json.JSONEncoder(ensure_ascii=True, separators=(",", ":")).encode
_DECODE = json.JSONDecoder().decode


def encode(message) -> bytes:
    """One message as one line of JSON."""
    return _ENCODE(message).encode("ascii") + b"\n"


def decode(line: bytes):
    return _DECODE(line.decode("utf-8"))


# -- channels --------------------------------------------------------------------------------------

class JudgeGone(Exception):
    """The other side of a check stopped answering."""


class PipeChannel:
    """Messages over two binary files (a judge process's stdin and stdout)."""

    def __init__(self, reader, writer):
        self.reader, self.writer = reader, writer

    def send(self, message):
        try:
            self.writer.write(encode(message))
            self.writer.flush()
        except (OSError, ValueError) as error:
            raise JudgeGone(str(error)) from None

    def recv(self):
        try:
            line = self.reader.readline()
        except (OSError, ValueError) as error:
            raise JudgeGone(str(error)) from None
        if not line:
            raise JudgeGone("the other side closed the connection")
        return decode(line)


class SocketChannel:
    """Messages over a connected stream socket (a C ``_socket.socket``)."""

    def __init__(self, sock):
        self.sock = sock
        self.buffer = bytearray()

    def send(self, message):
        try:
            self.sock.sendall(encode(message))
        except OSError as error:
            raise JudgeGone(str(error)) from None

    def recv(self):
        while True:
            end = self.buffer.find(b"\n")
            if end >= 0:
                line = bytes(self.buffer[: end + 1])
                del self.buffer[: end + 1]
                return decode(line)
            try:
                chunk = self.sock.recv(1 << 16)
            except OSError as error:
                raise JudgeGone(str(error)) from None
            if not chunk:
                raise JudgeGone("the other side closed the connection")
            self.buffer += chunk

    def close(self):
        try:
            self.sock.close()
        except OSError:
            pass


def stream_request(channel, handle):
    """A ``request(message) -> reply`` that serves the other side's requests while it waits.

    Both sides use it, so calls nest: the judge asks for ``play_game(env, agent, seed)``; while
    it runs, the kernel asks the judge's ``env.step``; the judge answers, and so on.
    """

    def request(message):
        channel.send(message)
        while True:
            incoming = channel.recv()
            if incoming.get("op") == "reply":
                return incoming
            channel.send(handle(incoming))

    return request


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
            replies = []
            for call in message.get("calls", []):
                replies.append(self.handle(call) if call.get("op") in ("call", "call_method") else
                               {"op": "reply", "crash": f"unknown question in a batch {call.get('op')!r}"})
                if "value" not in replies[-1] and "handle" not in replies[-1]:
                    break  # the first problem ends the batch, as it would end a game
            return {"op": "reply", "replies": replies}
        try:
            if op == "make_env":
                import helpers

                return self._result_handle(helpers.make(message["env_id"], **message.get("kwargs", {})))
            if op == "keep":
                return self._result_handle(_untag(message["args"], self._resolve)[0])
            if op == "value":
                return self._result(self._target(message["target"]), "the value")
            target = self._target(message["target"])
            args = _untag(message.get("args", []), self._resolve)
            kwargs = _untag(message.get("kwargs", {}), self._resolve)
        except Exception as error:  # a malformed question is the judge's mistake
            return {"op": "reply", "crash": f"{type(error).__name__}: {error}"}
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
        return _untag(reply.get("value"), self._resolve)


# -- starting a check ------------------------------------------------------------------------------

_LOCAL = {}  # the judge process this kernel started (outside grading): "process", "errors"


def _judge_command():
    bootstrap = (
        "import sys, types; "
        f"helpers = types.ModuleType('helpers'); helpers.__path__ = [{_HELPERS_DIR!r}]; "
        "sys.modules['helpers'] = helpers; "
        f"sys.path.insert(0, {_ROOT!r}); "
        "from helpers.checks.judge_server import main; main()"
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


def _not_done(exercise):
    def stub():
        raise NotImplementedError

    attempt(stub, exercise=exercise)  # raises the usual "isn't done yet" CheckFailed


def run_check(task: str, params: dict, objects: dict, exercise: str) -> None:
    """Have the judge run ``task`` with ``params`` on the student's ``objects``; show its verdict.

    ``task`` names a :class:`helpers.checks.tasks.Task` as ``"module.ClassName"`` (module under
    ``helpers.checks.tasks``); ``params`` must be plain data (ranges become lists); ``objects``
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
        _not_done(exercise)
    if verdict == "fail":
        raise CheckFailed(message)
    raise _crash(message)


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
