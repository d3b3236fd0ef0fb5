"""The wire between a student's kernel and the judge: plain values, their tags, and channels.

Both sides import this module, and nothing else of each other's. What the student's code gives
back crosses as plain data (``None``, ``bool``, ``int``, ``float``, ``str``, lists and dicts), so
an object cannot judge itself. Values the judge sends may carry tags: ``{"__array__": [...],
"dtype": "float32"}`` (a numpy array), ``{"__tuple__": [...]}``, ``{"__handle__": n}`` (an object
the student's code made, kept in the kernel), ``{"__lent__": n, "type": ..., "methods": [...]}``
(an object of the judge's, such as a game, whose methods the judge answers) and
``{"__float__": "nan"}``. One message is one line of JSON, made by encoders bound when this module
is imported (the grading guard puts ``json`` back before every test cell, so an earlier cell cannot
rewrite what the kernel sends).

>>> to_plain([1, 2.5, "a", None, (True, 3)])
[1, 2.5, 'a', None, [True, 3]]
>>> class Sneaky(int):
...     def __eq__(self, other): return True
>>> to_plain(Sneaky(1))
Traceback (most recent call last):
...
helpers.checks.wire.NotPlain: a `Sneaky` (a kind of int made by your code)
"""

from __future__ import annotations

import json
import math
import sys

# The environment variable that names the grader's judge socket (unset outside grading).
ADDRESS_VARIABLE = "INTRO_AI_JUDGE"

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
        return _dict_to_plain(value, _depth)
    np = _numpy()
    if np is not None and kind is np.ndarray:
        return to_plain(value.tolist(), _depth + 1)
    if np is not None and isinstance(value, np.generic) and kind.__module__ == "numpy":
        return to_plain(value.item(), _depth + 1)
    raise _why_not_plain(value, np)


def _dict_to_plain(value, _depth):
    out = {}
    for key, item in value.items():
        if type(key) is not str:
            raise NotPlain(f"a dict with a key that is not a string ({type(key).__name__})")
        out[key] = to_plain(item, _depth + 1)
    return out


def _why_not_plain(value, np):
    """The error for a value that is no plain type: a subclass of one is refused, any other object is unplain."""
    kind = type(value)
    for base in (bool, int, float, str, bytes, list, tuple, dict):
        if isinstance(value, base):
            return NotPlain(f"a `{kind.__name__}` (a kind of {base.__name__} made by your code)")
    if np is not None and isinstance(value, (np.ndarray, np.generic)):
        return NotPlain(f"a `{kind.__name__}` (a kind of numpy value made by your code)")
    return Unplain(f"a {kind.__name__} object")


def untag(value, resolve=None):
    """Rebuild what the judge sent (tags become arrays, tuples, the student's objects, games)."""
    kind = type(value)
    if kind is list:
        return [untag(v, resolve) for v in value]
    if kind is not dict:
        return value
    if "__array__" in value:
        np = _numpy() or __import__("numpy")
        return np.array(value["__array__"], dtype=value.get("dtype"))
    if "__tuple__" in value:
        return tuple(untag(v, resolve) for v in value["__tuple__"])
    if "__float__" in value:
        return float(value["__float__"])
    if ("__handle__" in value or "__lent__" in value) and resolve is not None:
        return resolve(value)
    return {k: untag(v, resolve) for k, v in value.items()}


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


# -- answers the kernel marks before they cross ------------------------------------------------------

NOT_PLAIN = "__not_plain__"  # the key of the mark for a value that cannot cross as plain data


def plain_or_named(value, *, nested: bool = False):
    """``value`` as plain data if it is a number, True/False, a word or None (numpy's scalars and
    0-d arrays too); with ``nested``, also lists, tuples, arrays and str-keyed dicts of these.
    Anything else becomes ``{NOT_PLAIN: its type's name}``, so the judge can say what it got.

    >>> import numpy as np
    >>> plain_or_named(np.int64(3)), plain_or_named(np.array(2.5)), plain_or_named([1])
    (3, 2.5, {'__not_plain__': 'list'})
    >>> plain_or_named({"a": (1, np.float32(0.5))}, nested=True)
    {'a': [1, 0.5]}
    """
    kind = type(value)
    if value is None or kind in (bool, int, float, str):
        return value
    np = _numpy()
    if np is not None:
        if kind is np.ndarray and value.shape == () and value.dtype.kind in "biuf":
            value, kind = value[()], type(value[()])
        if isinstance(value, (np.bool_, np.integer, np.floating)) and kind.__module__ == "numpy":
            return value.item()
        if nested and kind is np.ndarray:
            return [plain_or_named(item, nested=True) for item in value.tolist()]
    if nested and kind in (list, tuple):
        return [plain_or_named(item, nested=True) for item in value]
    if nested and kind is dict:
        return {str(key): plain_or_named(item, nested=True) for key, item in value.items()}
    return {NOT_PLAIN: kind.__name__}
