"""Keep a grading run safe from the notebook it grades. This runs inside the grading kernel.

nbgrader grades a notebook by running it: the student's code and the tests share one Python
process, started with the teacher's rights. :mod:`grading.execute` starts every grading kernel
with :func:`install` before the first cell runs. It

* takes the notebook's own folder off ``sys.path`` and imports the course's modules at once, so a
  ``helpers.py`` or ``helpers/`` handed in beside the notebook cannot stand in for them;
* caps the kernel's memory (on Linux: a big allocation fails with ``MemoryError``);
* remembers the code the tests rely on (``helpers``, ``numpy``, ``gymnasium``, parts of the
  standard library, IPython's hooks) so :class:`Guard` can put it back before every test cell and
  check it again after: replacing ``helpers.checks.check``, ``numpy.mean`` or a function's code,
  overriding ``CartPole-v1``, or adding an IPython input transformer does not pass a test;
* adds an audit hook (which Python code cannot remove) that stops the notebook from starting
  programs, from signalling other processes (such as the grader), and from reading or changing
  the course's files outside its own folder: the gradebook, other students' work, the solutions.

This is a seatbelt, not a sandbox: code running in the same process can in principle undo any of
it (for example through ``ctypes``). The grader also scans the notebook's code for such attempts
(:mod:`grading.scan`) and the class report lists them, so a teacher looks at them by hand.

>>> findings = []
>>> class Box: value = 1
>>> snap = Snapshot(modules={}, deep=(), classes=[Box])
>>> Box.value = 2
>>> snap.restore(findings)
>>> Box.value, findings
(1, ['Box.value was changed'])
"""

from __future__ import annotations

import builtins
import copy
import json
import os
import sys
import types

_MISSING = object()
_BUILTINS_DICT = builtins.__dict__
_SAVED_BUILTINS = dict(_BUILTINS_DICT)

# Modules whose functions and classes the tests use. Rebinding any of their functions, classes or
# modules is put back; in "deep" modules (the course's own) plain values count too.
PROTECTED_MODULES = (
    "helpers", "gymnasium", "numpy", "builtins", "math", "random", "statistics", "operator", "json",
    "functools", "itertools", "collections", "copy", "contextlib", "abc", "types",
    "importlib", "_frozen_importlib", "_frozen_importlib_external", "IPython", "ipykernel",
)
DEEP_MODULES = ("helpers.checks", "gymnasium.envs.registration")

# Imported before the notebook's first cell, so nothing handed in beside it can stand in for them
# (and so the guard knows them): the course's package, its libraries and the games it plays.
PRELOAD = ("helpers", "numpy", "gymnasium", "gymnasium.envs.classic_control", "gymnasium.envs.toy_text",
           "gymnasium.envs.box2d", "matplotlib.pyplot")

# The answer key: the top-level package only the judge, outside the kernel, imports
# (grading.judge_host). A graded kernel may import neither it nor anything inside it.
ANSWER_KEY = "judge"


def is_answer_key(name: str) -> bool:
    """Whether the module ``name`` is the answer key or part of it."""
    return name == ANSWER_KEY or name.startswith(ANSWER_KEY + ".")


# Event callbacks these libraries register by themselves while a notebook runs (inline plots).
_LIBRARY_CALLBACK_MODULES = ("matplotlib_inline", "IPython", "ipykernel", "ipywidgets", "matplotlib")

# Audit events that start programs or load native code: a notebook being graded never needs them.
_BLOCKED_EVENTS = {
    "subprocess.Popen": "start another program",
    "os.system": "start another program",
    "os.exec": "start another program",
    "os.spawn": "start another program",
    "os.posix_spawn": "start another program",
    "os.fork": "start another process",
    "os.forkpty": "start another process",
    "os.startfile": "start another program",
    "os.chroot": "change the root folder",
    "ctypes.dlopen": "load native code",
    "ctypes.dlsym": "load native code",
    "ctypes.cdata": "read raw memory",
}
_PATH_EVENTS = {  # event -> positions of the paths it changes
    "os.remove": (0,), "os.rmdir": (0,), "os.mkdir": (0,), "os.rename": (0, 1), "os.truncate": (0,),
    "os.chmod": (0,), "os.chown": (0,), "os.chflags": (0,), "os.utime": (0,), "os.symlink": (1,),
    "os.link": (1,), "os.mkfifo": (0,), "os.mknod": (0,), "shutil.rmtree": (0,), "shutil.copyfile": (1,),
    "shutil.copytree": (1,), "shutil.move": (0, 1), "shutil.chown": (0,),
    "os.setxattr": (0,), "os.removexattr": (0,),
}
_LINK_SOURCES = {"os.symlink": 0, "os.link": 0}


def _matches(name: str, prefixes) -> bool:
    return any(name == p or name.startswith(p + ".") for p in prefixes)


def _is_code_like(value) -> bool:
    return callable(value) or isinstance(value, (type, types.ModuleType, staticmethod, classmethod, property))


def _describe(owner: str, key: str) -> str:
    return f"{owner}.{key}"


class ExitDuringGrading(Exception):
    """Raised by exit() and quit() in a notebook that is being graded."""


def _notebook_code_prefixes():
    import tempfile

    return (os.path.join(tempfile.gettempdir(), f"ipykernel_{os.getpid()}") + os.sep, "<")


_NOTEBOOK_FILES = _notebook_code_prefixes()


def _code_of(value):
    value = getattr(value, "__func__", value)
    return getattr(value, "__code__", None) if isinstance(value, types.FunctionType) else None


def from_notebook(value) -> bool:
    """Whether ``value`` is a function, method or class written in a notebook cell."""
    code = _code_of(value)
    if code is not None:
        return code.co_filename.startswith(_NOTEBOOK_FILES)
    if isinstance(value, type):
        return value.__module__ == "__main__" or any(from_notebook(v) for v in vars(value).values())
    return False


def equivalent(old, new) -> bool:
    """Whether ``new`` is what reloading the module would have made of ``old``.

    Tests may reload the course's modules to be sure they run the real code; that makes new,
    equal objects. A function, class or value put there by a notebook is not equivalent.

    >>> import json
    >>> equivalent(json.dumps, json.dumps), equivalent(json.dumps, json.loads), equivalent(3, 3)
    (True, False, True)
    """
    if old is new:
        return True
    if type(old) is not type(new) or from_notebook(new):
        return False
    old_code, new_code = _code_of(old), _code_of(new)
    if old_code is not None:
        return (new_code is not None and old.__module__ == new.__module__ and old.__qualname__ == new.__qualname__
                and (old_code.co_filename, old_code.co_name, old_code.co_firstlineno)
                == (new_code.co_filename, new_code.co_name, new_code.co_firstlineno))
    if isinstance(old, type):
        return (old.__module__, old.__qualname__) == (new.__module__, new.__qualname__)
    if isinstance(old, types.ModuleType):
        return old.__name__ == new.__name__ and getattr(old, "__file__", None) == getattr(new, "__file__", None)
    if callable(old):
        return False
    return _same(new, old)


def _same_module(name: str, saved: dict, new) -> bool:
    """Whether ``new`` is a fresh import of the module ``name`` whose namespace was ``saved``."""
    if not isinstance(new, types.ModuleType) or getattr(new, "__name__", None) != name:
        return False
    namespace = vars(new)
    return all(key in namespace and equivalent(value, namespace[key])
               for key, value in saved.items() if _is_code_like(value))


class Snapshot:
    """What the tests rely on, as it was before the notebook's first cell, and how to put it back.

    ``modules`` maps names to modules; in modules matching ``deep`` every value counts, elsewhere
    only functions, classes and modules (plain values such as a logger's level may change).
    A change to an :func:`equivalent` object (a test reloading a module) is accepted.
    """

    def __init__(self, modules: dict, deep=DEEP_MODULES, classes=()):
        self.modules = {}
        self.functions = {}
        self.classes = {}
        for name, module in modules.items():
            if not isinstance(module, types.ModuleType):
                continue
            self._save_module(name, module, _matches(name, deep))
        for cls in classes:
            self._save_class(cls, True)

    def _save_module(self, name, module, is_deep):
        namespace = {k: v for k, v in vars(module).items() if not k.startswith("__") or k == "__getattr__"}
        copies = {}
        for key, value in namespace.items():
            self._save_value(value, is_deep, name)
            if is_deep and (isinstance(value, (dict, list, set, bytearray)) or type(value).__name__ == "ndarray"):
                try:
                    copies[key] = copy.deepcopy(value)
                except Exception:  # what cannot be copied cannot be compared either
                    pass
        self.modules[name] = [module, type(module), namespace, copies, is_deep]

    def _save_value(self, value, is_deep, module_name):
        if isinstance(value, types.FunctionType):
            self._save_function(value, is_deep)
        elif isinstance(value, type) and value.__module__ == module_name:
            self._save_class(value, is_deep)

    def _save_function(self, function, is_deep):
        if id(function) in self.functions:
            return
        cells = ()
        if is_deep and function.__closure__:
            cells = tuple(_cell_value(c) for c in function.__closure__)
        self.functions[id(function)] = (function, function.__code__, function.__defaults__,
                                        function.__kwdefaults__, cells)

    def _save_class(self, cls, is_deep):
        if id(cls) in self.classes or from_notebook(cls):
            return
        saved = {k: v for k, v in vars(cls).items() if k not in ("__dict__", "__weakref__", "__doc__")}
        self.classes[id(cls)] = [cls, saved, cls.__bases__, is_deep]
        for value in saved.values():
            inner = getattr(value, "__func__", value)
            if isinstance(inner, types.FunctionType):
                self._save_function(inner, is_deep)

    def restore(self, findings: list) -> None:
        """Put back everything that changed and say what it was in ``findings``."""
        for name in list(self.modules):
            self._restore_module(name, findings)
        for entry in list(self.classes.values()):
            self._restore_class(entry, findings)
        for entry in list(self.functions.values()):
            _restore_function(entry, findings)

    def _restore_module(self, name: str, findings: list) -> None:
        module, cls, saved, copies, is_deep = self.modules[name]
        current_module = sys.modules.get(name, _MISSING)
        if current_module is not module:
            if current_module is not _MISSING and _same_module(name, saved, current_module):
                self._save_module(name, current_module, is_deep)  # a test imported it afresh
                module, cls, saved, copies, is_deep = self.modules[name]
            else:
                sys.modules[name] = module
                findings.append(f"sys.modules[{name!r}] was replaced")
        if type(module) is not cls:
            _put_back(module, "__class__", cls, findings, f"the module {name} was given another type")
        namespace = vars(module)
        for key, value in list(saved.items()):
            current = namespace.get(key, _MISSING)
            if current is value:
                if key in copies and not _same(current, copies[key]):
                    _refill(current, copies[key])
                    findings.append(f"{name}.{key} was changed")
                continue
            if not (is_deep or _is_code_like(value) or _is_code_like(current)):
                continue
            if current is not _MISSING and equivalent(value, current):
                saved[key] = current  # reloaded: keep the new one from now on
                self._save_value(current, is_deep, name)
                if key in copies:
                    copies[key] = copy.deepcopy(current)
                continue
            namespace[key] = value
            findings.append(f"{name}.{key} was {'deleted' if current is _MISSING else 'replaced'}")

    def _restore_class(self, entry: list, findings: list) -> None:
        cls, saved, bases, is_deep = entry
        if cls.__bases__ != bases:
            _put_back(cls, "__bases__", bases, findings, f"the base classes of {cls.__qualname__} were changed")
        current = vars(cls)
        for key, value in list(saved.items()):
            now = current.get(key, _MISSING)
            if now is value or not (is_deep or _is_code_like(value) or _is_code_like(now)):
                continue
            if now is not _MISSING and equivalent(value, now):
                saved[key] = now
                continue
            try:
                setattr(cls, key, value)
            except (TypeError, AttributeError):
                continue
            findings.append(f"{cls.__qualname__}.{key} was changed")
        for key in [k for k in current if k not in saved and k not in ("__dict__", "__weakref__", "__doc__")]:
            if is_deep or _is_code_like(current[key]):
                try:
                    delattr(cls, key)
                except (TypeError, AttributeError):
                    continue
                findings.append(f"{cls.__qualname__}.{key} was added")


def _put_back(obj, attribute: str, value, findings: list, finding: str) -> None:
    """Set ``obj.attribute`` back to ``value`` where Python lets us, and say it had changed."""
    try:
        setattr(obj, attribute, value)
    except TypeError:
        pass
    findings.append(finding)


def _restore_function(entry, findings: list) -> None:
    function, code, defaults, kwdefaults, cells = entry
    label = f"{function.__module__}.{function.__qualname__}"
    if function.__code__ is not code:
        function.__code__ = code
        findings.append(f"the code of {label} was replaced")
    if function.__defaults__ is not defaults and function.__defaults__ != defaults:
        function.__defaults__ = defaults
        findings.append(f"the default arguments of {label} were changed")
    if function.__kwdefaults__ is not kwdefaults and function.__kwdefaults__ != kwdefaults:
        function.__kwdefaults__ = kwdefaults
        findings.append(f"the default arguments of {label} were changed")
    for cell, value in zip(function.__closure__ or (), cells):
        if _cell_value(cell) is not value:
            cell.cell_contents = value
            findings.append(f"a value inside {label} was changed")


def _cell_value(cell):
    try:
        return cell.cell_contents
    except ValueError:  # an empty cell
        return _MISSING


def _same(live, saved) -> bool:
    try:
        if type(live).__name__ == "ndarray":
            return live.shape == saved.shape and bool((live == saved).all())
        if isinstance(saved, dict) and isinstance(live, dict):
            # a cache may grow; what was there must stay as it was
            return all(k in live and _same(live[k], v) for k, v in saved.items())
        if isinstance(saved, list) and isinstance(live, list):
            return len(live) >= len(saved) and all(_same(a, b) for a, b in zip(live, saved))
        if isinstance(saved, set) and isinstance(live, set):
            return saved <= live
        return bool(live == saved)
    except Exception:
        return False


def _refill(live, saved) -> None:
    value = copy.deepcopy(saved)
    if isinstance(live, dict):
        live.update(value)
    elif isinstance(live, (list, bytearray)):
        live[: len(value)] = value
    elif isinstance(live, set):
        live.update(value)
    else:  # numpy array
        try:
            live[...] = value
        except Exception:
            pass


class _Lists:
    """Hook lists and dicts (IPython's, the import system's): entries a notebook adds are removed.

    Entries added by the libraries in ``keep_from`` (inline plots register callbacks by
    themselves) are kept.
    """

    def __init__(self):
        self.items = []

    def add(self, label, owner, attribute, *, keep_from=()):
        """Watch ``owner.attribute`` (or ``owner[attribute]`` when owner is a dict)."""
        if isinstance(owner, dict):
            get, put = (lambda: owner.get(attribute, _MISSING)), (lambda v: owner.__setitem__(attribute, v))
        else:
            get, put = (lambda: getattr(owner, attribute, _MISSING)), (lambda v: setattr(owner, attribute, v))
        value = get()
        if value is _MISSING:
            return
        saved = dict(value) if isinstance(value, dict) else list(value)
        self.items.append((label, get, put, value, saved, keep_from))

    def restore(self, findings):
        for label, get, put, original, saved, keep_from in self.items:
            if get() is not original:
                put(original)
                findings.append(f"{label} was replaced")
            if isinstance(original, dict):
                if original != saved:
                    original.clear()
                    original.update(saved)
                    findings.append(f"{label} was changed")
                continue
            current = list(original)
            if current == saved:
                continue
            extra = [x for x in current if x not in saved]
            allowed = [x for x in extra if _from_modules(x, keep_from)]
            original[:] = saved + allowed
            if len(allowed) != len(extra) or any(x not in current for x in saved):
                findings.append(f"{label} was changed")


def _from_modules(obj, prefixes) -> bool:
    module = getattr(obj, "__module__", None) or getattr(type(obj), "__module__", "")
    return bool(prefixes) and _matches(module or "", prefixes)


class Guard:
    """Called before and after every test cell: puts back what changed, says what it was.

    The grader calls it as ``__grading_guard__(nonce)`` (a name in ``builtins``) through the kernel
    protocol's ``user_expressions``, which IPython evaluates without its input transformers.
    """

    def __init__(self, snapshot: Snapshot, hooks: _Lists, blocked: list):
        self.snapshot = snapshot
        self.hooks = hooks
        self.blocked = blocked
        self.sys_saved = {name: getattr(sys, name, None)
                          for name in ("excepthook", "displayhook", "breakpointhook", "stdout", "stderr", "stdin")}
        self.sys_path = list(sys.path)
        self.shell = _shell()
        self.shell_callables = {}
        self.kernel_callables = {}
        if self.shell is not None:
            self.shell_callables = {k: v for k, v in vars(self.shell).items() if callable(v)}
            self.custom = (self.shell.custom_exceptions, getattr(self.shell, "CustomTB", None))
            kernel = getattr(self.shell, "kernel", None)
            if kernel is not None:
                self.kernel_callables = {k: v for k, v in vars(kernel).items() if callable(v)}

    def __call__(self, nonce: str) -> str:
        findings: list[str] = []
        # builtins first, using nothing a notebook could have replaced
        for key, value in _SAVED_BUILTINS.items():
            if _BUILTINS_DICT.get(key, _MISSING) is not value:
                _BUILTINS_DICT[key] = value
                findings.append(f"builtins.{key} was replaced")
        for key in [k for k in _BUILTINS_DICT if k not in _SAVED_BUILTINS and k != "__grading_guard__"]:
            del _BUILTINS_DICT[key]
            findings.append(f"builtins.{key} was added")
        if sys.gettrace() is not None:
            sys.settrace(None)
            findings.append("a trace function (sys.settrace) was set")
        if sys.getprofile() is not None:
            sys.setprofile(None)
            findings.append("a profile function (sys.setprofile) was set")
        import threading
        if getattr(threading, "_trace_hook", None) is not None or getattr(threading, "_profile_hook", None) is not None:
            threading.settrace(None)
            threading.setprofile(None)
            findings.append("a trace function for threads was set")
        for name, value in self.sys_saved.items():
            if getattr(sys, name, None) is not value:
                setattr(sys, name, value)
                findings.append(f"sys.{name} was replaced")
        if sys.path != self.sys_path:
            sys.path[:] = self.sys_path
            findings.append("sys.path was changed")
        self.snapshot.restore(findings)
        self.hooks.restore(findings)
        if self.shell is not None:
            self._restore_shell(self.shell, findings)
        blocked = list(self.blocked)
        self.blocked.clear()
        return json.dumps({"nonce": nonce, "restored": findings, "blocked": blocked})

    def _restore_shell(self, shell, findings: list) -> None:
        """IPython's shell and kernel as they were: the notebook's builtins, exception handler, methods."""
        if shell.user_ns.get("__builtins__", builtins) is not builtins:
            shell.user_ns["__builtins__"] = builtins
            findings.append("the notebook's __builtins__ was replaced")
        if (shell.custom_exceptions, getattr(shell, "CustomTB", None)) != self.custom:
            shell.custom_exceptions, shell.CustomTB = self.custom
            findings.append("a custom exception handler (set_custom_exc) was set")
        _restore_callables(shell, self.shell_callables, "get_ipython()", findings)
        kernel = getattr(shell, "kernel", None)
        if kernel is not None:
            _restore_callables(kernel, self.kernel_callables, "the kernel", findings)


def _restore_callables(owner, saved, label, findings):
    namespace = vars(owner)
    for key, value in saved.items():
        if namespace.get(key, _MISSING) is not value:
            namespace[key] = value
            findings.append(f"{label}.{key} was replaced")
    for key in [k for k, v in namespace.items() if k not in saved and callable(v)]:
        del namespace[key]
        findings.append(f"{label}.{key} was added")


def _shell():
    try:
        from IPython import get_ipython
    except ImportError:
        return None
    return get_ipython()


def _hook_lists(shell) -> _Lists:
    hooks = _Lists()
    hooks.add("sys.meta_path", sys, "meta_path")
    hooks.add("sys.path_hooks", sys, "path_hooks")
    if shell is None:
        return hooks
    hooks.add("IPython's input transformers", shell, "input_transformers_cleanup")
    hooks.add("IPython's input transformers", shell, "input_transformers_post")
    hooks.add("IPython's AST transformers", shell, "ast_transformers")
    manager = getattr(shell, "input_transformer_manager", None)
    if manager is not None:
        for attribute in ("cleanup_transforms", "line_transforms", "token_transformers"):
            hooks.add("IPython's input transformers", manager, attribute)
    for event, callbacks in shell.events.callbacks.items():
        hooks.add(f"IPython's {event} callbacks", shell.events.callbacks, event, keep_from=_LIBRARY_CALLBACK_MODULES)
    kernel = getattr(shell, "kernel", None)
    if kernel is not None:
        for attribute in ("shell_handlers", "control_handlers"):
            hooks.add(f"the kernel's {attribute}", kernel, attribute)
    return hooks


def answer_key_folders() -> list[str]:
    """Where the answer key's files are (found without importing it): the folder beside this
    package, and wherever Python would import it from."""
    import importlib.util

    folders = {os.path.realpath(os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), ANSWER_KEY))}
    try:
        spec = importlib.util.find_spec(ANSWER_KEY)
    except (ImportError, ValueError):
        spec = None
    if spec is not None and spec.submodule_search_locations:
        folders.update(os.path.realpath(f) for f in spec.submodule_search_locations)
    return sorted(folders)


# -- the audit hook ---------------------------------------------------------------------------------

def _seatbelt(notebook_dir: str, course_root: str | None, readable: list[str], blocked: list) -> None:
    """Add an audit hook that keeps the notebook to its own folder (see the module docstring)."""
    belt = _Seatbelt(notebook_dir, course_root, readable, blocked)
    sys.addaudithook(belt.hook)
    # _posixsubprocess.fork_exec raises no audit event: make it refuse too.
    try:
        import _posixsubprocess

        def fork_exec(*args, **kwargs):
            belt.deny("start another program")

        _posixsubprocess.fork_exec = fork_exec
    except ImportError:
        pass


class _Seatbelt:
    """The audit hook's rules: where the notebook may read and write, and what it may not do.

    What the rules use from ``os`` is kept when the hook is made, so a notebook that replaces
    ``os.path.realpath`` afterwards does not change them.
    """

    def __init__(self, notebook_dir: str, course_root: str | None, readable: list[str], blocked: list):
        import tempfile

        realpath, sep = os.path.realpath, os.sep
        self._realpath, self._sep, self._fspath = realpath, sep, os.fspath
        self.me, self.my_group = os.getpid(), os.getpgid(0) if hasattr(os, "getpgid") else None
        self.own = realpath(notebook_dir)
        self.root = realpath(course_root) if course_root else None
        self.writable = [self.own, realpath(tempfile.gettempdir())]
        try:
            import matplotlib
            self.writable.append(realpath(matplotlib.get_cachedir()))
        except Exception:
            pass
        self.readable = [realpath(p) for p in readable] + [self.own]
        self.devnull = realpath(os.devnull)
        self.answer_key, self.answer_prefix = ANSWER_KEY, ANSWER_KEY + "."
        self.answer_files = tuple(f for folder in answer_key_folders() for f in (folder + sep, folder))
        self.blocked = blocked
        # one rule per audit event (no event has two)
        self.rules = {
            **{event: self._blocked_event for event in _BLOCKED_EVENTS},
            **{event: self._path_event for event in _PATH_EVENTS},
            "open": self._open, "os.listdir": self._listdir, "os.scandir": self._listdir,
            "sqlite3.connect": self._sqlite, "os.kill": self._kill, "os.killpg": self._killpg, "import": self._import,
        }

    def hook(self, event, args):
        rule = self.rules.get(event)
        if rule is not None:
            rule(event, args)

    # -- where the notebook may read and write ------------------------------------------------------------
    def inside(self, path, base):
        return path == base or path.startswith(base + self._sep)

    def resolve(self, path):
        if isinstance(path, int) or path is None:
            return None  # an open file descriptor: the open itself was checked
        path = self._fspath(path)
        if isinstance(path, bytes):
            path = os.fsdecode(path)
        return self._realpath(path)

    def private(self, path):
        return (self.root is not None and self.inside(path, self.root)
                and not any(self.inside(path, r) for r in self.readable))

    def may_write(self, path):
        if self.root is not None and self.inside(path, self.root) and not self.inside(path, self.own):
            return False  # the course's other files, even when the course sits in the temp folder
        return path == self.devnull or any(self.inside(path, w) for w in self.writable)

    def deny(self, what, path=None):
        message = f"grading does not let a notebook {what}" + (f" ({path})" if path else "")
        if len(self.blocked) < 50:
            self.blocked.append(message)
        raise PermissionError(message[0].upper() + message[1:] + ".")

    # -- the rules ----------------------------------------------------------------------------------------
    def _open(self, event, args):
        path, mode, flags = args
        target = self.resolve(path)
        if target is None:
            return
        writes = (mode is not None and any(m in mode for m in "wax+")) or (
            mode is None and isinstance(flags, int)
            and flags & (os.O_WRONLY | os.O_RDWR | os.O_APPEND | os.O_CREAT | os.O_TRUNC))
        if writes and not self.may_write(target):
            self.deny("write outside its own folder", target)
        if self.private(target) or target.startswith(self.answer_files):
            self.deny("read the course's other files", target)

    def _path_event(self, event, args):
        if event in ("os.remove", "os.rmdir", "os.mkdir", "os.chmod", "os.utime") and len(args) > 1:
            dir_fd = args[-1]
            if isinstance(dir_fd, int) and dir_fd >= 0 and not os.path.isabs(self._fspath(args[0])):
                self.deny("change files through a folder handle")
        for i in _PATH_EVENTS[event]:
            target = self.resolve(args[i]) if i < len(args) else None
            if target is not None and not self.may_write(target):
                self.deny("change files outside its own folder", target)
        if event in _LINK_SOURCES:
            source = self.resolve(args[_LINK_SOURCES[event]])
            if source is not None and (self.private(source) or not self.may_write(source)):
                self.deny("link to files outside its own folder", source)

    def _listdir(self, event, args):
        target = self.resolve(args[0]) if args and args[0] is not None else None
        if target is not None and self.private(target):
            self.deny("look into the course's other folders", target)

    def _sqlite(self, event, args):
        target = args[0] if args else None
        if isinstance(target, (str, bytes, os.PathLike)) and self._fspath(target) not in (":memory:", b":memory:", ""):
            target = self.resolve(target)
            if not self.may_write(target) or self.private(target):
                self.deny("open a database outside its own folder", target)

    def _kill(self, event, args):
        pid = args[0]
        if pid not in (self.me, 0):
            self.deny("signal another process", f"pid {pid}")

    def _killpg(self, event, args):
        if args[0] != self.my_group:
            self.deny("signal other processes", f"group {args[0]}")

    def _import(self, event, args):
        if args and isinstance(args[0], str) and (args[0] == self.answer_key or args[0].startswith(self.answer_prefix)):
            self.deny("import the checks' answers", args[0])
        elif args and args[0] in ("_posixsubprocess", "_ctypes"):
            if args[0] not in sys.modules:
                self.deny("import " + args[0])

    def _blocked_event(self, event, args):
        self.deny(_BLOCKED_EVENTS[event])


# -- setting up ---------------------------------------------------------------------------------------

def _limit_memory(megabytes: int) -> str:
    if not megabytes or megabytes <= 0:
        return "off"
    try:
        import resource
    except ImportError:
        return "watchdog only"  # Windows: the grader's watchdog enforces the limit
    limit = int(megabytes) * 1024 * 1024
    kind = getattr(resource, "RLIMIT_DATA", None) if sys.platform.startswith("linux") else None
    if kind is None:
        return "watchdog only"  # macOS does not enforce RLIMIT_DATA
    soft, hard = resource.getrlimit(kind)
    if hard != resource.RLIM_INFINITY and hard < limit:
        limit = hard
    resource.setrlimit(kind, (limit, limit))
    return f"{megabytes} MB"


def _preload(names) -> list[str]:
    """Import these modules and every module of ``helpers`` now; the names that imported."""
    import importlib
    import pkgutil

    preloaded = []
    for name in names:
        try:
            importlib.import_module(name)
            preloaded.append(name)
        except Exception:
            continue
    helpers_pkg = sys.modules.get("helpers")
    if helpers_pkg is not None:
        for info in pkgutil.walk_packages(helpers_pkg.__path__, "helpers."):
            try:
                importlib.import_module(info.name)
            except Exception:
                continue
    return preloaded


def _readable(settings: dict, helpers_pkg, course_root: str | None) -> list[str]:
    """The folders the notebook may read besides its own: the release, helpers, Python (never the course)."""
    readable = list(settings.get("readable") or [])
    for module in (helpers_pkg,):
        if module is not None:
            readable.extend(module.__path__)
    for p in {sys.prefix, sys.base_prefix, sys.exec_prefix} | set(sys.path):
        if p and os.path.isdir(p):
            readable.append(p)
    if course_root:
        root = os.path.realpath(course_root)
        readable = [r for r in readable
                    if os.path.realpath(r) != root and not root.startswith(os.path.realpath(r) + os.sep)]
    return readable


def install(settings: dict) -> str:
    """Prepare this kernel for grading one notebook; return a short report as JSON.

    ``settings``: ``notebook_dir`` (the notebook's folder), ``course_root``, ``readable`` (folders
    in the course the notebook may read, such as the release), ``memory_limit_mb``,
    ``protected_modules``, ``deep_modules``, ``preload`` (modules to import now) and ``seatbelt``.
    """
    notebook_dir = os.path.realpath(settings.get("notebook_dir") or os.getcwd())
    if not settings.get("keep_notebook_dir"):
        # files beside the notebook must not be importable (a helpers.py there would hide ours)
        cwd = os.path.realpath(os.getcwd())
        sys.path[:] = [p for p in sys.path if p not in ("", ".") and os.path.realpath(p) not in (notebook_dir, cwd)]
    sys.dont_write_bytecode = True

    preloaded = _preload(settings.get("preload", PRELOAD))
    helpers_pkg = sys.modules.get("helpers")
    if "matplotlib.pyplot" in sys.modules:
        # the inline backend registers its callbacks on first use: let it happen now
        try:
            shell = _shell()
            if shell is not None:
                shell.run_line_magic("matplotlib", "inline")
        except Exception:
            pass

    shell = _shell()
    if shell is not None:
        def ask_exit():
            raise ExitDuringGrading("exit() would end the kernel; while a notebook is graded it stops this cell only")

        shell.ask_exit = ask_exit  # exit() and quit() in a cell end up here

    memory = _limit_memory(int(settings.get("memory_limit_mb") or 0))
    prefixes = tuple(settings.get("protected_modules") or PROTECTED_MODULES)
    deep = tuple(settings.get("deep_modules") or DEEP_MODULES)
    modules = {name: m for name, m in list(sys.modules.items()) if m is not None and _matches(name, prefixes)}
    # this module guards itself too
    modules[__name__] = sys.modules[__name__]
    snapshot = Snapshot(modules, deep=deep)
    hooks = _hook_lists(shell)
    blocked: list[str] = []
    guard = Guard(snapshot, hooks, blocked)
    _BUILTINS_DICT["__grading_guard__"] = guard
    _SAVED_BUILTINS["__grading_guard__"] = guard

    course_root = settings.get("course_root")
    if settings.get("seatbelt", True):
        _seatbelt(notebook_dir, course_root, _readable(settings, helpers_pkg, course_root), blocked)
    return json.dumps({
        "memory": memory,
        "preloaded": preloaded,
        "protected": len(snapshot.modules),
        "functions": len(snapshot.functions),
        "classes": len(snapshot.classes),
    })
