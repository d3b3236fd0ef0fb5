"""The judge: runs a check's task against the student's objects, which it reaches only by asking.

Started by :func:`helpers.checks.client.run_check` as a process of its own (``main`` reads and
writes messages on stdin/stdout; nothing goes to the kernel's stderr), or by the grader
(:mod:`grading.judge_host`), which records the verdicts itself. :class:`LocalStudent` runs a task
in one process with the same plain-value conversion, for tests::

    >>> from judge.toolkit import Task
    >>> class Doubles(Task):
    ...     def run(self, student):
    ...         return f"double(4) is {student.call('double', 4)}"
    >>> judge_session(Doubles(), LocalStudent({"double": lambda x: 2 * x}), "Exercise 1")["message"]
    'double(4) is 8'
"""

from __future__ import annotations

import importlib
import os
import sys
import traceback

from helpers.checks.client import KernelSession
from helpers.checks.wire import JudgeGone, NotPlain, PipeChannel, decode, encode, stream_request, to_plain, untag
from judge.toolkit import Fail, Handle, Lent, NotDone, Student, StudentError, Task
from judge.verdicts import crash_message, hint_for, unfinished_message


def _tag(value, lend):
    """What the judge sends: plain data, with tags for arrays, tuples, handles and lent objects."""
    kind = type(value)
    if isinstance(value, Handle):
        return {"__handle__": value.number}
    if isinstance(value, Lent):
        return lend(value)
    if kind is tuple:
        return {"__tuple__": [_tag(v, lend) for v in value]}
    if kind is list:
        return [_tag(v, lend) for v in value]
    if kind is dict:
        return {str(k): _tag(v, lend) for k, v in value.items()}
    np = sys.modules.get("numpy")
    if np is not None and kind is np.ndarray:
        if value.dtype.kind == "f" and value.ndim == 1 and np.isfinite(value).all():
            return {"__array__": value.tolist(), "dtype": value.dtype.char}  # already plain floats
        return {"__array__": to_plain(value.tolist()), "dtype": value.dtype.char}
    return to_plain(value)


class Crash(Exception):
    """Something in the check itself went wrong (not in the student's answer)."""


class KernelStudent(Student):
    """:class:`Student` over a ``request(message) -> reply`` function (see :mod:`helpers.checks.client`)."""

    def __init__(self, request=None):
        self.request = request
        self.lent: dict[int, Lent] = {}
        self.pending: Exception | None = None  # a failure found while the student's code ran

    # -- asking -----------------------------------------------------------------------------------
    def _lend(self, lent: Lent):
        number = next((n for n, v in self.lent.items() if v is lent), None)
        if number is None:
            number = len(self.lent) + 1
            self.lent[number] = lent
        return {"__lent__": number, "type": lent.type_name, "methods": list(lent.methods)}

    def _ask(self, message, hint=None):
        return self._answer(self.request(message), hint)

    def _answer(self, reply, hint=None):
        if self.pending is not None:
            raise self.pending
        if "notdone" in reply:
            raise NotDone()
        if "error" in reply:
            error = reply["error"]
            failure = StudentError(error.get("kind", "Error"), error.get("message", ""),
                                   where=error.get("where", ""), label=error.get("label", ""))
            failure.hint = hint_for(hint, failure)
            raise failure
        if "rejected" in reply:
            raise Fail(reply["rejected"])
        if "aborted" in reply:
            raise Crash("the student's code was stopped, but no failure was recorded")
        if "crash" in reply:
            raise Crash(reply["crash"])
        if "handle" in reply:
            return Handle(reply["handle"], reply.get("type", "object"))
        return untag(reply.get("value"))

    def _target(self, target):
        if isinstance(target, Handle):
            return {"__handle__": target.number}
        if type(target) is str:
            return target
        raise TypeError(f"not a name or a Handle: {target!r}")

    def _args(self, args, kwargs):
        return [_tag(a, self._lend) for a in args], {k: _tag(v, self._lend) for k, v in kwargs.items()}

    def call(self, target, *args, label=None, hint=None, **kwargs):
        args, kwargs = self._args(args, kwargs)
        return self._ask({"op": "call", "target": self._target(target), "args": args, "kwargs": kwargs,
                          "label": label}, hint)

    def call_method(self, handle, method: str, *args, label=None, hint=None, **kwargs):
        args, kwargs = self._args(args, kwargs)
        return self._ask({"op": "call_method", "target": self._target(handle), "method": method,
                          "args": args, "kwargs": kwargs, "label": label}, hint)

    def call_many(self, calls, method: str | None = None, label=None, hint=None) -> list:
        """``target(*args)``, or ``target.method(*args)``, for each ``(target, args)`` in one round trip.

        The first call that fails raises, as it would on its own; the calls after it are not made.
        """
        questions = []
        for target, args in calls:
            tagged, _ = self._args(args, {})
            question = {"op": "call", "target": self._target(target), "args": tagged, "kwargs": {}, "label": label}
            if method is not None:
                question.update(op="call_method", method=method)
            questions.append(question)
        if not questions:
            return []
        reply = self.request({"op": "batch", "calls": questions})
        if "replies" not in reply:
            return [self._answer(reply, hint)]  # raises: the kernel could not run the batch
        values = [self._answer(answer, hint) for answer in reply["replies"]]
        if len(values) < len(questions):
            raise Crash("the student's kernel stopped a batch of calls without saying why")
        return values

    def get_attr(self, handle, name: str, label=None, hint=None):
        return self._ask({"op": "get_attr", "target": self._target(handle), "name": name, "label": label}, hint)

    def set_attr(self, handle, name: str, value, label=None, hint=None) -> None:
        args, _ = self._args([value], {})
        self._ask({"op": "set_attr", "target": self._target(handle), "name": name, "args": args, "label": label},
                  hint)

    def make_env(self, env_id: str, **kwargs) -> Handle:
        return self._ask({"op": "make_env", "env_id": env_id, "kwargs": to_plain(kwargs)})

    def keep(self, value) -> Handle:
        return self._ask({"op": "keep", "args": [_tag(value, self._lend)]})

    def value(self, handle: Handle):
        return self._ask({"op": "value", "target": self._target(handle)})

    # -- answering the student's code (methods of lent objects) -----------------------------------
    def handle(self, message):
        if message.get("op") != "lent" or message.get("id") not in self.lent:
            return {"op": "reply", "abort": "the check got a question it does not know"}
        lent = self.lent[message["id"]]
        method = message.get("method")
        if method not in lent.methods:
            return {"op": "reply", "raise": {"kind": "AttributeError", "message": f"no method {method}"}}
        try:
            value = getattr(lent.obj, method)(*untag(message.get("args", [])), **untag(message.get("kwargs", {})))
            return {"op": "reply", "value": _tag(value, self._lend)}
        except Fail as failure:
            if self.pending is None:
                self.pending = failure
            return {"op": "reply", "abort": str(failure)}
        except NotPlain as what:
            return {"op": "reply", "raise": {"kind": "TypeError", "message": str(what)}}
        except Exception as error:
            if self.pending is None:
                self.pending = Crash(f"{type(error).__name__}: {error}")
            return {"op": "reply", "abort": "the check went wrong"}


class LocalStudent(KernelStudent):
    """The student's objects in this same process, through the same plain-value conversion.

    For tests of tasks: ``task.run(LocalStudent({"agent_class": MyAgent}))``.
    """

    def __init__(self, objects: dict):
        super().__init__()
        self.kernel = KernelSession(objects, request=lambda m: self._roundtrip(self.handle, m))
        self.request = lambda m: self._roundtrip(self.kernel.handle, m)

    @staticmethod
    def _roundtrip(handler, message):
        return decode(encode(handler(decode(encode(message)))))


def find_task(name: str) -> type[Task]:
    module_name, _, class_name = name.rpartition(".")
    if not module_name or not class_name.isidentifier() or not all(p.isidentifier() for p in module_name.split(".")):
        raise Crash(f"no such check: {name!r}")
    module = importlib.import_module(f"judge.lessons.{module_name}")
    task = getattr(module, class_name, None)
    if not (isinstance(task, type) and issubclass(task, Task)):
        raise Crash(f"no such check: {name!r}")
    return task


def judge_session(task: Task, student: KernelStudent, exercise: str) -> dict:
    """Run one task; the reply the kernel gets: ``{"op": "reply", "verdict": ..., "message": ...}``.

    Verdicts: ``pass`` (message: the praise), ``fail`` (the mistake, or a crash of the student's
    code in the words of :mod:`judge.verdicts`), ``notdone`` (the exercise still raises
    NotImplementedError; message: the usual sentence), ``crash`` (the check itself went wrong). A
    not-done the task words itself (``NotDone("...")`` or ``task.not_done``) keeps the verdict
    ``fail`` with ``"not_done": True``, so the grader's feedback shows the task's words. A
    :class:`helpers.checks.client.JudgeGone` (the kernel went away) is raised, not judged.
    """
    task.exercise = exercise
    try:
        try:
            message, verdict = task.run(student), "pass"
            if student.pending is not None:
                raise student.pending
        except StudentError:
            if student.pending is not None:
                raise student.pending from None
            raise
    except NotDone as error:
        message = unfinished_message(error, exercise, task.not_done)
        if str(error) or task.not_done:
            return {"op": "reply", "verdict": "fail", "message": message, "not_done": True}
        verdict = "notdone"
    except Fail as failure:
        message, verdict = str(failure), "fail"
    except StudentError as error:
        message, verdict = crash_message(error, task.crash_hint), "fail"
    except JudgeGone:
        raise
    except Exception as error:
        detail = "".join(traceback.format_exception_only(type(error), error)).strip()
        message, verdict = detail[:300], "crash"
    if verdict == "pass" and type(message) is not str:
        message, verdict = f"the check gave no praise ({type(message).__name__})", "crash"
    return {"op": "reply", "verdict": verdict, "message": message}


def serve(channel, on_verdict=None) -> None:
    """Judge every check a kernel asks for on ``channel``, until it goes away."""
    student_box = {}

    def handle(message):
        student = student_box.get("student")
        if student is None:
            return {"op": "reply", "raise": {"kind": "RuntimeError", "message": "no check is running"}}
        return student.handle(message)

    request = stream_request(channel, handle)
    while True:
        try:
            message = channel.recv()
        except JudgeGone:
            return
        if message.get("op") != "start":  # a game kept from a check that has finished, say
            try:
                channel.send({"op": "reply", "raise": {"kind": "RuntimeError",
                                                       "message": "this belonged to a check that has finished"}})
            except JudgeGone:
                return
            continue
        student = KernelStudent(request)
        student_box["student"] = student
        if on_verdict is not None:
            on_verdict(message, None)
        try:
            task = find_task(str(message.get("task")))(**dict(message.get("params") or {}))
            reply = judge_session(task, student, str(message.get("exercise") or "This exercise"))
        except JudgeGone:
            return
        except Exception as error:
            reply = {"op": "reply", "verdict": "crash", "message": f"{type(error).__name__}: {error}"[:300]}
        finally:
            student_box.pop("student", None)
        if on_verdict is not None:
            on_verdict(message, reply)
        try:
            channel.send(reply)
        except JudgeGone:
            return


def main() -> None:
    """Serve checks on stdin/stdout. Anything printed goes to stderr, which the kernel captures."""
    import warnings

    warnings.simplefilter("ignore")
    reader = os.fdopen(os.dup(0), "rb")
    writer = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)  # a stray print must not break the messages
    sys.stdout = sys.stderr
    serve(PipeChannel(reader, writer))


__all__ = ["Crash", "KernelStudent", "LocalStudent", "find_task", "judge_session", "main", "serve"]
