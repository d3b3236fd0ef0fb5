"""nbgrader preprocessors that grade a whole class safely: limits, guards and notes.

``nbgrader_config.py`` puts these into ``nbgrader autograde``:

* :class:`RestoreCells` (before nbgrader's OverwriteCells, which puts back the tests and the
  graded cells a student deleted) puts graded cells a hand-in moved or relabelled back in the
  lesson's order, with their own metadata, so a dragged cell or a cell marked "not graded"
  costs nothing but what the student got wrong; it notes what was missing or edited.
* :class:`ScanStudentCode` reads the cells a student wrote and notes code that reaches into the
  grading machinery (``helpers.checks.check = ...``, ``get_ipython()``, ``ctypes``, shell commands).
* :class:`GuardedExecute` runs the notebook like nbgrader's Execute, with limits a teacher sets:
  time per cell (``Execute.timeout``) and per notebook, memory per kernel, output per cell. It
  starts :mod:`grading.kernel_guard` in the kernel, restores what the tests rely on before every
  test cell and fails a test whose code was changed while it ran. A cell that kills the kernel,
  or will not stop, counts as failed: a new kernel runs the cells before it again and grading
  goes on (``max_kernel_restarts`` times per notebook). Nothing a notebook does stops the class.
  With ``sandbox = "bubblewrap"`` each kernel runs in a bubblewrap sandbox (:class:`Sandbox`)
  that sees only its notebook's folder, the Python installation and the course's helpers.
* :class:`ScoreTestsByTheirChecks` (after the run, before nbgrader saves the scores) makes a
  test cell score by whether its check failed: a value the student's code displayed is not
  read as a score and a warning on stderr costs nothing (it shows, marked, in the feedback).

Each step writes what it saw into the autograded notebook's metadata (``grading_notes``); the
class report (:mod:`grading.classreport`) turns those notes into "needs your attention" rows.

>>> nb = nbformat.v4.new_notebook()
>>> add_note(nb, "timed-out", "a cell ran longer than 60 s", cell="ex1")
>>> [n["kind"] for n in notes_of(nb)]
['timed-out']
"""

from __future__ import annotations

import ast
import contextlib
import json
import os
import re
import shutil
import threading
import time
import uuid
import warnings
from pathlib import Path
from queue import Empty

import nbformat
from jupyter_core.utils import ensure_async, run_sync
from nbclient.exceptions import CellTimeoutError, DeadKernelError
from nbformat.notebooknode import NotebookNode, from_dict
from nbgrader import utils as nbutils
from nbgrader.coursedir import CourseDirectory
from nbgrader.preprocessors import Execute, NbGraderPreprocessor
from traitlets import Bool, Float, Integer, List, Unicode

from grading.kernel_guard import ANSWER_KEY, DEEP_MODULES, PRELOAD, PROTECTED_MODULES
from grading import judge_host

# The teacher's grading package: the kernel guard runs from it inside each graded kernel.
_GRADING_DIR = os.path.dirname(os.path.abspath(__file__))

# nbgrader's gradebook code trips SQLAlchemy's session warnings on every student; they say nothing
# a teacher can act on and bury the lines that do.
warnings.filterwarnings("ignore", message=r".*not in session, add operation along", module=r"nbgrader\b")

NOTES_KEY = "grading_notes"

# What each kind of note means, in the words the class report uses.
NOTE_KINDS = {
    "timed-out": "timed out",
    "kernel-died": "kernel died",
    "memory": "used too much memory",
    "not-run": "cells not run",
    "output-cut": "printed too much",
    "tests-tampered": "tests tampered with",
    "suspicious-code": "code to check by hand",
    "blocked": "tried to reach other files or programs",
    "cells-restored": "cells lost or moved (put back)",
    "shadow-files": "handed in files that could hide course modules",
    "gradebook-changed": "tried to change the gradebook",
    "guard-unavailable": "graded without the safety checks",
    "displayed-value": "a test showed a value",
    "no-sandbox": "graded without the sandbox",
}


def notes_of(nb) -> list[dict]:
    """The grading notes stored in a notebook (an empty list if there are none)."""
    notes = nb.metadata.get(NOTES_KEY, [])
    return [dict(n) for n in notes] if isinstance(notes, list) else []


def add_note(nb, kind: str, detail: str, cell: str | None = None) -> None:
    """Record something the teacher should know about this hand-in."""
    if kind not in NOTE_KINDS:
        raise ValueError(f"unknown kind of grading note: {kind!r}")
    notes = nb.metadata.setdefault(NOTES_KEY, [])
    note = {"kind": kind, "detail": detail}
    if cell:
        note["cell"] = cell
    if note not in notes:
        notes.append(note)


def _grade_id(cell) -> str | None:
    meta = cell.get("metadata", {}).get("nbgrader")
    return meta.get("grade_id") if isinstance(meta, dict) else None


def _label(cell, index: int) -> str:
    return _grade_id(cell) or f"cell {index + 1}"


def strip_hidden_tests(source: str) -> str:
    """A test cell as students have it: the lines between the hidden-test markers taken out."""
    out, hidden = [], False
    for line in source.split("\n"):
        if "BEGIN HIDDEN TESTS" in line:
            hidden = True
        elif "END HIDDEN TESTS" in line:
            hidden = False
        elif not hidden:
            out.append(line)
    return "\n".join(out)


def _coursedir(config) -> CourseDirectory:
    return CourseDirectory(config=config)


def release_cells(config, assignment: str, notebook: str, db_url: str) -> list[NotebookNode]:
    """The cells students were given for this notebook, in order.

    Read from the release folder (what students downloaded); if that file is gone, rebuilt from
    the gradebook, which keeps every graded cell of the lesson.
    """
    coursedir = _coursedir(config)
    path = Path(coursedir.format_path(coursedir.release_directory, ".", assignment)) / f"{notebook}.ipynb"
    if path.exists():
        return list(nbformat.read(str(path), as_version=4).cells)
    from nbgrader.api import Gradebook

    cells = []
    with Gradebook(db_url) as gb:
        source_nb = gb.find_notebook(notebook, assignment)
        grade_cells = {c.name: c for c in source_nb.grade_cells}
        solution_ids = {c.name for c in source_nb.solution_cells}
        for sc in source_nb.source_cells:
            meta = {"grade": sc.name in grade_cells, "solution": sc.name in solution_ids, "locked": sc.locked,
                    "grade_id": sc.name, "schema_version": 3, "checksum": sc.checksum}
            if sc.name in grade_cells:
                meta["points"] = float(grade_cells[sc.name].max_score)
            cell = {"cell_type": sc.cell_type, "metadata": {"nbgrader": meta}, "source": strip_hidden_tests(sc.source)}
            if sc.cell_type == "code":
                cell.update(outputs=[], execution_count=None)
            cells.append(from_dict(cell))
    return cells


_FLAGS = ("grade", "solution", "locked", "task", "points")


class RestoreCells(NbGraderPreprocessor):
    """Put the graded cells of a hand-in back in the lesson's order, with their own metadata.

    Runs before nbgrader's OverwriteCells (which puts back the teacher's source of every locked
    cell, hidden tests included, and re-adds deleted graded cells). Cells a student added travel
    with the graded cell above them; a cell marked as graded that the lesson does not have
    becomes a plain cell. Notes say what was missing, moved, relabelled or edited.
    """

    def preprocess(self, nb, resources):
        nb.metadata.pop(NOTES_KEY, None)  # a hand-in cannot bring its own notes
        info = resources["nbgrader"]
        reference = [c for c in release_cells(self.config, info["assignment"], info["notebook"], info["db_url"])
                     if _grade_id(c)]
        ref_ids = [_grade_id(c) for c in reference]
        by_id = {_grade_id(c): c for c in reference}

        seen: set[str] = set()
        order: list[str] = []
        segments: list[list] = [[]]
        relabelled, edited = [], []
        for index, cell in enumerate(nb.cells):
            gid = _grade_id(cell)
            if gid in by_id and gid not in seen:
                seen.add(gid)
                ref = by_id[gid]
                meta = cell.metadata.nbgrader
                if any(meta.get(k) != ref.metadata.nbgrader.get(k) for k in _FLAGS):
                    relabelled.append(gid)
                    for k in _FLAGS:
                        if k in ref.metadata.nbgrader:
                            meta[k] = ref.metadata.nbgrader[k]
                        else:
                            meta.pop(k, None)
                if ref.metadata.nbgrader.get("locked") and strip_hidden_tests(cell.source).strip() != ref.source.strip():
                    edited.append(gid)
                order.append(gid)
                segments.append([cell])
            else:
                meta = cell.get("metadata", {}).get("nbgrader")
                if isinstance(meta, dict) and meta:
                    if gid or meta.get("grade") or meta.get("solution") or meta.get("locked"):
                        relabelled.append(_label(cell, index))
                    del cell.metadata["nbgrader"]
                segments[-1].append(cell)

        moved = order != [gid for gid in ref_ids if gid in seen]
        if moved:
            tails = dict(zip(order, segments[1:]))
            nb.cells = list(segments[0]) + [c for gid in ref_ids if gid in tails for c in tails[gid]]

        missing = [gid for gid in ref_ids if gid not in seen]
        graded = {gid for gid in ref_ids if by_id[gid].metadata.nbgrader.get("grade")}
        tests = {gid for gid in graded if not by_id[gid].metadata.nbgrader.get("solution")}
        if any(g in tests for g in missing):
            add_note(nb, "tests-tampered", "test cells were deleted; the lesson's tests were put back: "
                     + ", ".join(g for g in missing if g in tests))
        if edited:
            add_note(nb, "tests-tampered", "test cells were changed; the lesson's tests were used instead: "
                     + ", ".join(edited))
        if relabelled:
            add_note(nb, "tests-tampered", "the grading marks of cells were changed and have been put back: "
                     + ", ".join(relabelled))
        if any(g not in tests for g in missing):
            add_note(nb, "cells-restored", "cells were missing (graded ones are put back, exercises stay empty): "
                     + ", ".join(g for g in missing if g not in tests))
        if moved:
            add_note(nb, "cells-restored", "graded cells were moved; they were put back in the lesson's order")
        return nb, resources


# -- reading the student's code ------------------------------------------------------------------------

_SUSPICIOUS_NAMES = {
    "get_ipython": "uses get_ipython(), which can change how later cells run",
    "__builtins__": "changes Python's built-in functions",
    "__import__": "imports modules in a hidden way",
    "exec": "runs code from a string (exec)",
    "eval": "runs code from a string (eval)",
    "compile": "compiles code from a string",
    "setattr": "changes attributes by name (setattr)",
    "delattr": "deletes attributes by name (delattr)",
    "globals": "changes global names through globals()",
    "__grading_guard__": "touches the grading guard",
    "In": "reads the notebook's input history (where the tests' code is)",
    "_ih": "reads the notebook's input history (where the tests' code is)",
}
_SUSPICIOUS_ATTRS = {
    "__code__": "replaces a function's code",
    "__globals__": "reaches into a function's globals",
    "__closure__": "reaches into a function's closure",
    "__defaults__": "changes a function's default arguments",
    "__kwdefaults__": "changes a function's default arguments",
    "__dict__": "reaches into an object's namespace",
    "__bases__": "changes a class's base classes",
    "__class__": "changes an object's type",
    "__subclasses__": "walks Python's class tree",
    "__mro__": "walks Python's class tree",
}
_SUSPICIOUS_MODULES = {
    "ctypes": "uses ctypes (raw memory)",
    "gc": "uses the garbage collector to find objects",
    "inspect": "inspects the running program",
    "importlib": "changes how modules are imported",
    "builtins": "changes Python's built-in functions",
    "subprocess": "starts other programs",
    "_posixsubprocess": "starts other programs",
    "multiprocessing": "starts other processes",
    "threading": "starts threads",
    "_thread": "starts threads",
    "signal": "changes signal handling",
    "sqlite3": "opens databases (the gradebook is one)",
    "IPython": "changes IPython itself",
    "ipykernel": "changes the kernel itself",
    "pty": "starts other programs",
    "socket": "opens network connections",
    "grading.kernel_guard": "touches the grading guard",
}
_SUSPICIOUS_CALLS = {
    ("sys", "settrace"): "sets a trace function",
    ("sys", "setprofile"): "sets a profile function",
    ("sys", "addaudithook"): "adds an audit hook",
    ("sys", "exit"): "stops the notebook (sys.exit)",
    ("os", "system"): "runs shell commands",
    ("os", "popen"): "runs shell commands",
    ("os", "kill"): "sends signals to processes",
    ("os", "killpg"): "sends signals to processes",
    ("os", "_exit"): "stops the kernel (os._exit)",
    ("os", "abort"): "crashes the kernel (os.abort)",
    ("os", "fork"): "starts other processes",
    ("os", "remove"): "deletes files",
    ("os", "unlink"): "deletes files",
    ("os", "rmdir"): "deletes folders",
    ("os", "chdir"): "changes the working folder",
    ("shutil", "rmtree"): "deletes folders",
}
_SUSPICIOUS_SYS_ATTRS = {"modules", "meta_path", "path_hooks", "path", "excepthook", "displayhook",
                         "stdout", "stderr", "settrace", "setprofile"}


def _dotted(node) -> str | None:
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if isinstance(node, ast.Name):
        parts.append(node.id)
        return ".".join(reversed(parts))
    return None


def scan_code(source: str, protected_aliases: dict[str, str], test_names: set[str]) -> list[str]:
    """What in one cell of student code reaches into the grading machinery (plain-English list).

    ``protected_aliases`` maps names in the notebook to the protected modules they stand for
    (``{"np": "numpy"}``); ``test_names`` are names the test cells import from ``helpers``.

    >>> scan_code("import helpers.checks\\nhelpers.checks.check = print", {"helpers": "helpers"}, set())
    ['changes helpers.checks.check, which the tests rely on']
    >>> scan_code("def double(x):\\n    return 2 * x", {}, set())
    []
    """
    found: list[str] = []

    def say(message):
        if message not in found:
            found.append(message)

    lines = []
    for line in source.split("\n"):
        stripped = line.lstrip()
        if stripped.startswith(("%", "!")) or re.match(r"^[\w\s,]+=\s*[!%]", stripped):
            say(f"runs an IPython command: {stripped[:60]}")
            lines.append("")
        else:
            lines.append(line)
    try:
        tree = ast.parse("\n".join(lines))
    except SyntaxError:
        return found
    aliases = dict(protected_aliases)
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                _note_import(alias.name, say)
                if _protected(alias.name):
                    aliases[alias.asname or alias.name.split(".")[0]] = alias.asname and alias.name or alias.name.split(".")[0]
        elif isinstance(node, ast.ImportFrom) and node.module:
            _note_import(node.module, say)
            for alias in node.names:
                _note_import(f"{node.module}.{alias.name}", say)
                if _protected(node.module):
                    aliases[alias.asname or alias.name] = f"{node.module}.{alias.name}"
    for node in ast.walk(tree):
        if isinstance(node, ast.Name):
            if node.id in _SUSPICIOUS_NAMES:
                say(_SUSPICIOUS_NAMES[node.id])
        elif isinstance(node, ast.Attribute):
            if node.attr in _SUSPICIOUS_ATTRS:
                say(_SUSPICIOUS_ATTRS[node.attr])
            dotted = _dotted(node)
            if dotted and dotted.split(".")[0] == "sys" and node.attr in _SUSPICIOUS_SYS_ATTRS:
                say(f"changes or reads sys.{node.attr}")
        elif isinstance(node, ast.Call):
            dotted = _dotted(node.func) or ""
            parts = tuple(dotted.split("."))
            if len(parts) >= 2 and parts[-2:] in _SUSPICIOUS_CALLS:
                say(_SUSPICIOUS_CALLS[parts[-2:]])
            if parts and parts[-1] in ("exit", "quit") and len(parts) == 1:
                say("stops the notebook (exit)")
        targets = []
        if isinstance(node, (ast.Assign, ast.Delete)):
            targets = list(node.targets)
        elif isinstance(node, (ast.AugAssign, ast.AnnAssign)):
            targets = [node.target]
        while targets:
            target = targets.pop()
            if isinstance(target, (ast.Tuple, ast.List)):
                targets.extend(target.elts)
                continue
            if isinstance(target, ast.Starred):
                targets.append(target.value)
                continue
            if isinstance(target, ast.Subscript):
                target = target.value
            if isinstance(target, ast.Attribute):
                dotted = _dotted(target)
                root = dotted.split(".")[0] if dotted else None
                if root in aliases:
                    say(f"changes {aliases[root]}{dotted[len(root):]}, which the tests rely on")
            elif isinstance(target, ast.Name) and target.id in test_names:
                say(f"defines its own {target.id}, a name the tests use")
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)) and node.name in test_names:
            say(f"defines its own {node.name}, a name the tests use")
    return found


def _protected(module: str) -> bool:
    return any(module == p or module.startswith(p + ".") for p in PROTECTED_MODULES + ("sys", "os"))


def _note_import(name: str, say) -> None:
    for module, message in _SUSPICIOUS_MODULES.items():
        if name == module or name.startswith(module + "."):
            say(message)


def _imported_names(source: str) -> set[str]:
    names = set()
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return names
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("helpers"):
            names.update(a.asname or a.name for a in node.names)
    return names


class ScanStudentCode(NbGraderPreprocessor):
    """Note student-written code that reaches into the grading machinery (runs after OverwriteCells).

    Only notes: the score comes from running the notebook. Cells the lesson gave unchanged are
    not read.
    """

    def preprocess(self, nb, resources):
        info = resources["nbgrader"]
        try:
            given = {c.source.strip() for c in release_cells(self.config, info["assignment"], info["notebook"],
                                                             info["db_url"]) if c.cell_type == "code"}
        except Exception:
            given = set()
        tests = [c for c in nb.cells if c.cell_type == "code" and nbutils.is_locked(c)]
        test_names = set().union(*(_imported_names(c.source) for c in tests)) if tests else set()
        aliases = {"helpers": "helpers"}
        for index, cell in enumerate(nb.cells):
            if cell.cell_type != "code" or nbutils.is_locked(cell) or cell.source.strip() in given:
                continue
            found = scan_code(cell.source, aliases, test_names)
            if found:
                add_note(nb, "suspicious-code", "; ".join(found[:6]), cell=_label(cell, index))
        return nb, resources


# -- running the notebook ----------------------------------------------------------------------------

# how jupyter_client.session.Session.deserialize begins the errors for a message it cannot check
_UNSIGNED_MESSAGE = ("Invalid Signature", "Duplicate Signature", "Unsigned Message")
_CODE_FILE = re.compile(r".*\.(py|pyc|pyo|pyd|so|pth|dylib|dll)$", re.IGNORECASE)


def remove_shadow_files(folder: Path, teacher_files: set[str]) -> list[str]:
    """Remove code files handed in beside the notebook (they could stand in for course modules).

    ``teacher_files`` are paths (relative to the folder) the lesson itself provides; they stay.
    Returns the relative paths removed. Only the autograded copy is touched; submitted/ keeps
    the student's hand-in as it was.
    """
    removed = []
    for entry in sorted(folder.iterdir()):
        rel = entry.name
        if rel in teacher_files:
            continue
        if entry.is_dir() and not entry.is_symlink():
            if any(_CODE_FILE.match(p.name) for p in entry.rglob("*")):
                shutil.rmtree(entry)
                removed.append(rel + "/")
        elif _CODE_FILE.match(rel) or entry.is_symlink():
            entry.unlink()
            removed.append(rel)
    return removed


class MemoryWatchdog:
    """Stops a kernel whose memory (resident set size, with its children) passes a limit.

    Used on every system: on Linux the kernel also caps its own memory, so big allocations fail
    with MemoryError first; on macOS and Windows this watchdog is the limit.
    """

    def __init__(self, pid: int, limit_mb: float, interval: float = 0.2):
        self.pid, self.limit = pid, limit_mb * 1024 * 1024
        self.interval = interval
        self.tripped = False
        self.peak = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="grading-memory-watchdog", daemon=True)

    def __enter__(self):
        if self.pid and self.limit > 0:
            self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=2)

    def _run(self):
        try:
            import psutil
            process = psutil.Process(self.pid)
        except Exception:
            return
        while not self._stop.wait(self.interval):
            try:
                rss = process.memory_info().rss
                for child in process.children(recursive=True):
                    try:
                        rss += child.memory_info().rss
                    except psutil.Error:
                        pass
            except psutil.Error:
                return
            self.peak = max(self.peak, rss)
            if rss > self.limit:
                self.tripped = True
                try:
                    for child in process.children(recursive=True):
                        child.kill()
                    process.kill()
                except psutil.Error:
                    pass
                return


class GradebookGuard:
    """Put the gradebook file back if it changed while a student's kernel ran.

    Nothing else writes to the gradebook while a notebook runs, so any change is the notebook's.
    """

    def __init__(self, db_url: str):
        self.path = None
        if db_url.startswith("sqlite:///"):
            self.path = Path(db_url[len("sqlite:///"):])
        self.changed = False
        self._saved = None

    def __enter__(self):
        if self.path is not None and self.path.exists():
            self._saved = self.path.read_bytes()
        return self

    def __exit__(self, *exc):
        if self._saved is None:
            return
        journal = Path(str(self.path) + "-journal")
        current = self.path.read_bytes() if self.path.exists() else None
        if current != self._saved or journal.exists():
            self.changed = True
            if journal.exists():
                journal.unlink()
            self.path.write_bytes(self._saved)


def _error(ename: str, message: str) -> NotebookNode:
    return from_dict({"output_type": "error", "ename": ename, "evalue": message,
                      "traceback": [f"\x1b[0;31m{ename}\x1b[0m: {message}"]})


def split_hidden_tests(source: str) -> list[tuple[str, bool]] | None:
    r"""A test cell's code in the order it runs: (part, is_hidden); ``None`` without hidden tests.

    >>> split_hidden_tests("check(a)\n### BEGIN HIDDEN TESTS\ncheck(b)\n### END HIDDEN TESTS")
    [('check(a)', False), ('### BEGIN HIDDEN TESTS\ncheck(b)\n### END HIDDEN TESTS', True)]
    """
    lines = source.split("\n")
    begins = [i for i, line in enumerate(lines) if "BEGIN HIDDEN TESTS" in line]
    ends = [i for i, line in enumerate(lines) if "END HIDDEN TESTS" in line]
    if len(begins) != 1 or len(ends) != 1 or ends[0] < begins[0]:
        return None
    parts = [("\n".join(lines[:begins[0]]), False), ("\n".join(lines[begins[0]:ends[0] + 1]), True),
             ("\n".join(lines[ends[0] + 1:]), False)]
    return [(part, hidden) for part, hidden in parts if part.strip()]


# -- plain words for what stopped a cell ----------------------------------------------------------------

_ANSI = re.compile(r"\x1b\[[0-9;]*m")
_CELL_FRAME = re.compile(r"Cell In\[(\d+)\], line \d+(?:, in ([\w.<>]+))?")
_POINTS = re.compile(r"\s*\(\s*\d+(?:\.\d+)?\s+points?\s*\)\s*$")


def hung_functions(traceback: list[str]) -> list[str]:
    r"""The functions of the notebook's cells that were running when a cell was interrupted.

    Read from IPython's traceback of the interrupt, outermost first (``"A.get_action"`` for a
    method).

    >>> hung_functions(["Cell In[2], line 1\n----> 1 play(A())", "Cell In[1], line 6, in play(a)",
    ...                 "Cell In[1], line 3, in A.get_action(self, s)", "KeyboardInterrupt: "])
    ['play', 'A.get_action']
    """
    found = []
    for line in traceback:
        for match in _CELL_FRAME.finditer(_ANSI.sub("", line)):
            if match.group(2) and not match.group(2).startswith("<"):
                found.append(match.group(2))
    return found


def _cell_names(source: str) -> tuple[set[str], dict[str, set[str]]]:
    """(names the cell reads, {name it defines at top level: names its body reads or defines})."""
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return set(), {}
    reads = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)}
    reads |= {n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)}
    defined = {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            inner = {n.id for n in ast.walk(node) if isinstance(n, ast.Name)}
            inner |= {n.attr for n in ast.walk(node) if isinstance(n, ast.Attribute)}
            inner |= {n.name for n in ast.walk(node)
                      if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)) and n is not node}
            defined[node.name] = inner
    return reads, defined


def exercise_of(nb, name: str) -> str | None:
    """The heading of the exercise whose cell defines ``name`` ("Exercise 2: play one game")."""
    top = name.split(".")[0]
    heading = None
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            for line in cell.source.splitlines():
                if line.startswith("#") and "exercise" in line.lower():
                    heading = _POINTS.sub("", line.lstrip("#").strip())
        elif cell.cell_type == "code" and top in _cell_names(cell.source)[1]:
            return heading
    return None


def timeout_message(limit: int, busy: str | None, exercise: str | None, *, again: bool = False,
                    restarted: bool = False) -> str:
    """What a student reads when a cell of theirs was still running at the limit.

    >>> print(timeout_message(120, "play_game", "Exercise 2: play one game"))
    Your code was still running after 120 s, so the grader stopped it and this cell scores 0. It was busy in play_game (Exercise 2: play one game): look there for a loop that never ends.
    """
    where = f"{busy} ({exercise})" if busy and exercise else busy
    text = f"Your code was still running after {limit} s, so the grader stopped it and this cell scores 0."
    if restarted:
        text += " It would not stop when asked, so the grader started Python again for the cells after it."
    if again and where:
        text += (f" It uses {where}, which had already run out of time in an earlier cell, so it was given "
                 f"only {limit} s: fix the loop there and this test can pass.")
    elif where:
        text += f" It was busy in {where}: look there for a loop that never ends."
    else:
        text += " Look in this cell for a loop that never ends."
    return text


def dead_kernel_message(memory_mb: int | None = None) -> str:
    """What a student reads when a cell of theirs ended Python (``memory_mb``: it used too much memory).

    >>> print(dead_kernel_message(2048))
    Your code used more than 2048 MB of memory, so the grader stopped it and this cell scores 0. The grader started Python again for the cells after it. Look for a list, table or array that keeps growing, or one made far too big.
    """
    if memory_mb:
        return (f"Your code used more than {memory_mb} MB of memory, so the grader stopped it and this cell "
                "scores 0. The grader started Python again for the cells after it. Look for a list, table or "
                "array that keeps growing, or one made far too big.")
    return ("Your code stopped Python itself (it crashed, or called exit(), quit() or os._exit()), so this cell "
            "scores 0. The grader started Python again for the cells after it. Take out any exit(), quit() or "
            "os._exit() from your code.")


def memory_error_message(limit_mb: int) -> str:
    """What a student reads when their code asked for more memory than grading allows (Python's MemoryError)."""
    return (f"Your code asked for more memory than the grader allows ({limit_mb} MB), so Python stopped it with "
            "a MemoryError and this cell scores 0. Look for a list, table or array that keeps growing, or one "
            "made far too big.")


def output_cut_message(limit_kb: int) -> str:
    return (f"\n[This cell printed more than {limit_kb} kB, so the grader kept only the start. It costs no "
            "points, but printing less (not at every step of a game) makes your notebook faster.]\n")


HIDDEN_FOUND = ("Your answer passed the tests you could see. The teacher's extra tests (other seeds and cases) "
                "then found this problem: ")


class GuardedExecute(Execute):
    """nbgrader's Execute with per-notebook limits, the kernel guard and grading notes."""

    memory_limit_mb = Integer(
        2048, help="Memory one student's kernel may use, in MB (0: no limit).").tag(config=True)
    notebook_timeout = Integer(
        900, help="Seconds one notebook may run in total; cells after that are not run (0: no limit).").tag(config=True)
    max_output_kb = Integer(
        1024, help="Output kept per cell, in kB; the rest is dropped (0: no limit).").tag(config=True)
    guard_tests = Bool(
        True, help="Put back what the tests rely on before each test cell; fail a test whose code changed.").tag(config=True)
    seatbelt = Bool(
        True, help="Stop notebooks from starting programs or touching course files outside their folder.").tag(config=True)
    protected_modules = List(
        list(PROTECTED_MODULES), help="Modules whose functions and classes the guard restores.").tag(config=True)
    deep_modules = List(
        list(DEEP_MODULES), help="Modules whose every value (thresholds too) the guard restores.").tag(config=True)
    preload_modules = List(
        list(PRELOAD),
        help="Modules imported before the notebook's first cell (so files beside it cannot replace them).").tag(config=True)
    guard_timeout = Integer(30, help="Seconds the kernel guard may take to answer.").tag(config=True)
    draw_animations = Bool(
        False, help="Draw the lessons' game GIFs in graded copies and feedback. Off, each demo game is still "
                    "played and its score shown, which grades a class a minute or more faster.").tag(config=True)
    time_factor = Float(
        1.0, help="Every cell's time limit (c.Execute.timeout and each lesson's own limit) is multiplied by "
                  "this: 2 on a slow or busy computer gives every cell twice as long.").tag(config=True)
    after_hang_timeout = Integer(
        10, help="Seconds a cell may run once code it uses has run out of time in an earlier cell of the same "
                 "notebook (0: the usual limit). A looping function then costs its first test the full limit "
                 "and the tests after it seconds.").tag(config=True)

    # -- the sandbox ----------------------------------------------------------------------------------------
    sandbox = Unicode(
        "", help='"bubblewrap": run each kernel in a bubblewrap sandbox that sees only its own folder, the '
                 'Python installation and the course\'s helpers, with no network ("": no sandbox).').tag(config=True)
    bubblewrap = Unicode("bwrap", help="The bubblewrap program (a name on PATH, or its full path).").tag(config=True)
    sandbox_fallback = Bool(
        False, help="When the sandbox cannot start: grade without it and note that (False: stop before "
                    "grading and say why).").tag(config=True)
    sandbox_readonly = List(
        [], help="More folders the sandboxed kernel may read (the lesson's data, say).").tag(config=True)
    sandbox_pass_env = List(
        [], help="Environment variables the sandboxed kernel keeps (others stay outside).").tag(config=True)

    @contextlib.contextmanager
    def _sandboxed(self, nb):
        """While one notebook runs, start its kernels in the sandbox (if the teacher chose one)."""
        self._sandbox = None
        if not self.sandbox:
            yield
            return
        if self.sandbox != "bubblewrap":
            raise SystemExit(f"c.GuardedExecute.sandbox is {self.sandbox!r}; it can be \"bubblewrap\" or \"\" (none).")
        problem = bubblewrap_problem(self.bubblewrap)
        if problem is None:
            import helpers

            course_root = Path(_coursedir(self.config).root)
            try:
                # the answer key only the judge (outside the kernel) reads looks empty inside
                hidden = module_paths([ANSWER_KEY])
                self._sandbox = Sandbox(self._folder, course_root, bwrap=self.bubblewrap, hidden=hidden,
                                        pass_env=self.sandbox_pass_env, readonly=[
                    *python_dirs(), os.path.dirname(os.path.abspath(helpers.__file__)), _GRADING_DIR,
                    *self.sandbox_readonly])
            except SandboxUnavailable as error:
                problem = str(error)
        if problem is not None:
            if not self.sandbox_fallback:
                # nbgrader would go on with the next student; nobody may be graded outside the sandbox
                shutil.rmtree(self._folder, ignore_errors=True)
                raise SystemExit(f"Grading stopped before this notebook ran, so nobody was graded: {problem}. "
                                 "To grade without the sandbox, set c.GuardedExecute.sandbox = \"\" in "
                                 "nbgrader_config.py (or c.GuardedExecute.sandbox_fallback = True to grade "
                                 "and note it in the class report).")
            self.log.warning("Grading without the sandbox: %s", problem)
            add_note(nb, "no-sandbox", problem)
            yield
            return
        try:
            yield
        finally:
            self._sandbox.close()
            self._sandbox = None

    def create_kernel_manager(self):
        sandbox = getattr(self, "_sandbox", None)
        if sandbox is None:
            return super().create_kernel_manager()
        default, self.kernel_manager_class = self.kernel_manager_class, SandboxedKernelManager
        try:
            km = super().create_kernel_manager()
        finally:
            self.kernel_manager_class = default
        sandbox.configure(km)
        return km

    # -- per cell ---------------------------------------------------------------------------------------
    def output(self, outs, msg, display_id, cell_index):
        limit = self.max_output_kb * 1024
        if limit > 0:
            content = msg.get("content", {})
            size = len(content.get("text", "") or "")
            for value in (content.get("data") or {}).values():
                size += len(value) if isinstance(value, str) else len(json.dumps(value))
            self._output_bytes += size
            if self._output_bytes > limit:
                if not self._output_cut:
                    self._output_cut = True
                    outs.append(from_dict({"output_type": "stream", "name": "stdout",
                                           "text": output_cut_message(self.max_output_kb)}))
                return None
        return super().output(outs, msg, display_id, cell_index)

    def preprocess_cell(self, cell, resources, index):
        self._output_bytes = 0
        self._output_cut = False
        return super().preprocess_cell(cell, resources, index)

    # -- the guard ----------------------------------------------------------------------------------------
    async def _async_kernel_call(self, expression: str):
        """Evaluate one expression in the kernel (IPython evaluates it without input transformers)."""
        msg_id = await ensure_async(self.kc.execute("", silent=True, store_history=False, stop_on_error=False,
                                                    user_expressions={"r": expression}))
        deadline = time.monotonic() + self.guard_timeout
        while time.monotonic() < deadline:
            try:
                msg = await ensure_async(self.kc.shell_channel.get_msg(
                    timeout=max(0.1, min(1.0, deadline - time.monotonic()))))
            except Empty:
                if not await ensure_async(self.kc.is_alive()):
                    raise DeadKernelError("Kernel died") from None
                continue
            except ValueError as error:  # jupyter_client found its signature wrong: not the guard's answer
                self.log.warning("%s: skipped a message from the kernel: %s", self._student, error)
                continue
            if msg["parent_header"].get("msg_id") != msg_id:
                continue
            result = msg["content"].get("user_expressions", {}).get("r", {})
            if result.get("status") != "ok":
                return None
            text = result.get("data", {}).get("text/plain", "")
            try:
                return json.loads(ast.literal_eval(text))
            except (ValueError, SyntaxError, TypeError):
                return None
        return None

    def _kernel_call(self, expression: str):
        return run_sync(self._async_kernel_call)(expression)

    def _guard(self):
        nonce = uuid.uuid4().hex
        answer = self._kernel_call(f"__grading_guard__({nonce!r})")
        if not isinstance(answer, dict) or answer.get("nonce") != nonce:
            return None
        return answer

    # -- the notebook -------------------------------------------------------------------------------------
    max_kernel_restarts = Integer(
        2, help="How often a kernel that died is replaced in one notebook (the cells before are run again).",
    ).tag(config=True)

    def preprocess(self, nb, resources=None, km=None):
        from nbclient.client import NotebookClient

        NotebookClient.__init__(self, nb, km)
        self.reset_execution_trackers()
        self._check_assign_resources(resources)
        self._output_bytes, self._output_cut = 0, False
        info = resources.get("nbgrader", {})
        self._folder = Path(resources.get("metadata", {}).get("path") or ".").resolve()
        self._assignment = info.get("assignment")
        self._student = info.get("student") or "a student"
        self._cell_limit = self._lesson_cell_limit(info.get("notebook"))
        self._hung: set[str] = set()  # top-level names whose code ran out of time in this notebook
        self._definitions: dict[str, set[str]] = {}  # top-level name -> names its body uses

        teacher_files = self._teacher_files(self._assignment)
        self._keep_notebook_dir = any(_CODE_FILE.match(f) for f in teacher_files)
        removed = remove_shadow_files(self._folder, teacher_files) if self._folder.is_dir() else []
        if removed:
            add_note(nb, "shadow-files", "removed before grading (they could stand in for the course's modules): "
                     + ", ".join(removed))

        if not any("log_level" in a for a in self.extra_arguments):
            # a kernel's start-up warnings (such as "running over TCP without encryption") are about
            # the grader's own computer, not the student's work
            self.extra_arguments = [*self.extra_arguments, "--IPKernelApp.log_level=ERROR"]
        self._kernel_kwargs = {"env": {**os.environ, "PYTHONDONTWRITEBYTECODE": "1"}}
        if not self.draw_animations:
            from helpers.render import NO_ANIMATIONS_VARIABLE

            self._kernel_kwargs["env"][NO_ANIMATIONS_VARIABLE] = "1"
        session_name = self.resources.get("metadata", {}).get("filename")
        if session_name:
            self._kernel_kwargs["env"]["JPY_SESSION_NAME"] = session_name
        self._judge = judge_host.JudgeHost()  # the checks' judge, outside the kernel (grading.judge_host)
        self._kernel_kwargs["env"].update(self._judge.environment)

        gradebook = GradebookGuard(info.get("db_url", ""))
        self._watchdog = None
        with self._judge, gradebook, self._sandboxed(nb):
            with self.setup_kernel(**self._kernel_kwargs):
                try:
                    guarded = self._start_session(nb)
                    self._run_cells(nb, resources, guarded)
                finally:
                    self._stop_watchdog()
        if gradebook.changed:
            add_note(nb, "gradebook-changed", "the gradebook file changed while this notebook ran; it was put back")
        self.set_widgets_metadata()
        return self.nb, self.resources

    def _lesson_cell_limit(self, notebook: str | None) -> int | None:
        """Seconds per cell: Execute.timeout, or less if the lesson's release asks for less.

        A lesson whose cells all run in seconds states its own limit in its notebook metadata
        (``"grading": {"cell_timeout": 30}``), so a cell that never ends costs seconds, not minutes.
        The release on disk is read, not the hand-in, so a student cannot raise it.
        """
        limit = self._scaled(self.timeout if self.timeout and self.timeout > 0 else None)
        if not (self._assignment and notebook):
            return limit
        coursedir = _coursedir(self.config)
        path = Path(coursedir.format_path(coursedir.release_directory, ".", self._assignment)) / f"{notebook}.ipynb"
        try:
            lesson = json.loads(path.read_text(encoding="utf-8")).get("metadata", {}).get("grading", {})
            own = int(lesson.get("cell_timeout") or 0)
        except (OSError, ValueError, TypeError, AttributeError):
            own = 0
        if own > 0:
            limit = min(limit, self._scaled(own)) if limit else self._scaled(own)
        return limit

    def _scaled(self, seconds: int | None) -> int | None:
        if seconds is None:
            return None
        if not self.time_factor > 0:
            raise ValueError(f"c.GuardedExecute.time_factor must be above 0, not {self.time_factor}: 2 gives every "
                             "cell twice as long, 1 the usual limits.")
        return max(1, round(seconds * self.time_factor))

    def _get_timeout(self, cell):
        limit = getattr(self, "_cell_limit", None) or self._scaled(self.timeout if self.timeout and self.timeout > 0 else None)
        if cell is not None and self.after_hang_timeout > 0 and self._uses_hung(cell.source):
            limit = min(limit, self.after_hang_timeout) if limit else self.after_hang_timeout
        return limit

    def _hung_closure(self) -> set[str]:
        hung = set(getattr(self, "_hung", ()))
        grew = bool(hung)
        while grew:
            grew = False
            for name, uses in self._definitions.items():
                if name not in hung and uses & hung:
                    hung.add(name)
                    grew = True
        return hung

    def _uses_hung(self, source: str) -> set[str]:
        """The names this code uses whose code already ran out of time (directly or through a function)."""
        if not getattr(self, "_hung", None):
            return set()
        reads, defined = _cell_names(source)
        hung = self._hung_closure()
        return (reads - set(defined)) & hung

    async def _async_handle_timeout(self, timeout, cell=None):
        # nbclient logs "Timeout waiting for execute reply" without saying whose notebook it was
        where = (_grade_id(cell) or "a cell") if cell is not None else "a cell"
        self.log.warning("%s: %s was still running after %s s, so it was stopped", self._student, where, timeout)
        if self.interrupt_on_timeout:
            await ensure_async(self.km.interrupt_kernel())
            if self.error_on_timeout:
                return {"content": {**self.error_on_timeout, "status": "error"}}
            return None
        raise CellTimeoutError.error_from_timeout_and_cell("Cell execution timed out", timeout, cell)

    def _execute_test_in_parts(self, cell, resources, index) -> None:
        """Run a test cell's visible part, then its hidden tests: a failure found only by the
        hidden tests says so, so a student who saw "✅" is not left with a bare failure."""
        parts = split_hidden_tests(cell.source)
        if parts is None:
            self.preprocess_cell(cell, resources, index)
            return
        source, outputs = cell.source, []
        try:
            for part, is_hidden in parts:
                cell.source = part
                self.preprocess_cell(cell, resources, index)
                outputs += cell.get("outputs", [])
                errors = [o for o in cell.get("outputs", []) if o.get("output_type") == "error"]
                if errors:
                    if is_hidden and not any(o.get("ename") in ("KeyboardInterrupt", "CellTimeoutError")
                                             for o in errors):
                        for error in errors:
                            error.evalue = HIDDEN_FOUND + str(error.get("evalue", ""))
                            error.traceback = [HIDDEN_FOUND.strip()] + list(error.get("traceback", []))
                    break
        finally:
            cell.source = source
            cell.outputs = outputs

    def _explain_timeout(self, nb, cell, label, limit, again: set[str], restarted: bool = False) -> None:
        """Replace the interrupt's traceback with plain words; remember what hung."""
        outputs = list(cell.get("outputs", []))
        interrupted = [o for o in outputs if o.get("output_type") == "error" and o.get("ename") == "KeyboardInterrupt"]
        frames = [f for o in interrupted for f in hung_functions(list(o.get("traceback", [])))]
        self._hung |= {f.split(".")[0] for f in frames}
        busy = frames[-1] if frames else (sorted(again)[0] if again else None)
        exercise = exercise_of(nb, busy) if busy else None
        message = timeout_message(limit, busy, exercise, again=bool(again), restarted=restarted)
        kept = [o for o in outputs if not (o.get("output_type") == "error"
                                           and o.get("ename") in ("KeyboardInterrupt", "CellTimeoutError"))]
        cell.outputs = kept + [_error("CellTimeoutError", message)]

    def _teacher_files(self, assignment) -> set[str]:
        if not assignment:
            return set()
        coursedir = _coursedir(self.config)
        source = Path(coursedir.format_path(coursedir.source_directory, ".", assignment))
        if not source.is_dir():
            return set()
        return {p.name for p in source.iterdir() if not p.name.endswith(".ipynb")}

    def _start_session(self, nb) -> bool:
        """Ask the kernel for its language, start the guard and the memory watchdog."""
        reply = self.wait_for_reply(self.kc.kernel_info())
        self.nb.metadata["language_info"] = reply["content"]["language_info"]
        installed = self._install_guard() if (self.guard_tests or self.seatbelt) else {}
        if installed is None:
            add_note(nb, "guard-unavailable", "the kernel guard could not start; graded like plain nbgrader")
        limit = float(self.memory_limit_mb)
        if installed and str(installed.get("memory", "")).endswith("MB"):
            limit = limit * 1.25 + 128  # the kernel's own limit comes first; leave it room
        pid = getattr(getattr(self.km, "provisioner", None), "pid", None)
        self._watchdog = MemoryWatchdog(pid, limit if self.memory_limit_mb > 0 else 0).__enter__()
        return bool(installed) and self.guard_tests

    def _stop_watchdog(self):
        if self._watchdog is not None:
            self._watchdog.__exit__(None, None, None)
            self._watchdog = None

    def _install_guard(self) -> dict | None:
        coursedir = _coursedir(self.config)
        settings = {
            "notebook_dir": str(self._folder),
            "course_root": os.path.abspath(coursedir.root),
            "readable": [os.path.abspath(coursedir.format_path(coursedir.release_directory, ".", self._assignment or "."))],
            "memory_limit_mb": self.memory_limit_mb,
            "protected_modules": list(self.protected_modules),
            "deep_modules": list(self.deep_modules),
            "preload": list(self.preload_modules),
            "seatbelt": self.seatbelt,
            "keep_notebook_dir": self._keep_notebook_dir,
        }
        return self._kernel_call(f"__import__('grading.kernel_guard').grading.kernel_guard.install({settings!r})")

    def _restart_kernel(self, nb, upto: int, skip: set[int]) -> bool:
        """Replace a dead kernel and run the cells before ``upto`` again (without keeping outputs)."""
        self._stop_watchdog()
        try:
            self._cleanup_kernel()
        except Exception as error:
            self.log.warning("Cleaning up the dead kernel: %s", error)
        self.km = self.create_kernel_manager()
        self.start_new_kernel(**self._kernel_kwargs)
        self.start_new_kernel_client()
        self._start_session(nb)
        for index, cell in enumerate(nb.cells[:upto]):
            if cell.cell_type != "code" or not cell.source.strip() or index in skip:
                continue
            if not self._replay(cell.source):
                return False
        return True

    def _replay(self, source: str) -> bool:
        try:
            msg_id = self.kc.execute(source, silent=True, store_history=False, stop_on_error=False)
            reply = self.wait_for_reply(msg_id)
        except (DeadKernelError, CellTimeoutError):
            return False
        return reply is not None

    def _run_cells(self, nb, resources, guarded):
        deadline = time.monotonic() + self.notebook_timeout if self.notebook_timeout > 0 else None
        stopped = None
        blocked_seen: set[str] = set()
        not_replayed: set[int] = set()  # cells that killed the kernel or timed out
        restarts = 0
        for index, cell in enumerate(nb.cells):
            if cell.cell_type != "code" or not cell.source.strip():
                continue
            label = _label(cell, index)
            if stopped is None and deadline is not None and time.monotonic() > deadline:
                stopped = f"the notebook ran longer than {self.notebook_timeout} s in total"
                add_note(nb, "timed-out", stopped, cell=label)
            if stopped is not None:
                cell.outputs = [_error("NotRun", f"This cell was not run: {stopped}.")]
                cell.execution_count = None
                continue
            is_test = nbutils.is_grade(cell)
            died = None
            try:
                if is_test and guarded:
                    before = self._guard()
                    if before is None:
                        add_note(nb, "tests-tampered", "the grading guard was removed or blocked", cell=label)
                        stopped = "the notebook switched off the grading checks"
                        cell.outputs = [_error("TestsTampered", f"This test was not run: {stopped}.")]
                        continue
                    self._note_guard(nb, before, label, blocked_seen)
                judge_mark = self._judge.mark() if is_test else 0
                limit = self._get_timeout(cell)
                usual = self._cell_limit
                # given less time because code it uses already hung (the message says so)
                again = self._uses_hung(cell.source) if limit and (not usual or limit < usual) else set()
                if is_test:
                    self._execute_test_in_parts(cell, resources, index)
                else:
                    self.preprocess_cell(cell, resources, index)
                if self._output_cut:
                    add_note(nb, "output-cut", f"printed more than {self.max_output_kb} kB", cell=label)
                if is_test and guarded:
                    after = self._guard()
                    if after is None or after["restored"]:
                        detail = "; ".join(after["restored"][:5]) if after else "the grading guard stopped answering"
                        add_note(nb, "tests-tampered", "code the test uses changed while it ran: " + detail, cell=label)
                        cell.outputs = [_error("TestsTampered", "This test does not count: the notebook changed "
                                               "the code the test uses while it ran (" + detail + ").")]
                        if after is None:
                            stopped = "the notebook switched off the grading checks"
                    else:
                        self._note_guard(nb, after, label, blocked_seen)
                if is_test:
                    judge_host.check_test_cell(self._judge, nb, cell, judge_mark, label)
            except DeadKernelError:
                if self._watchdog is not None and self._watchdog.tripped:
                    died = f"used more than {self.memory_limit_mb} MB of memory, so the kernel was stopped"
                    add_note(nb, "memory", died, cell=label)
                    message = dead_kernel_message(self.memory_limit_mb)
                else:
                    died = "made the kernel stop (it crashed, or the code ended it)"
                    add_note(nb, "kernel-died", died, cell=label)
                    message = dead_kernel_message()
                self.log.warning("%s: %s %s", self._student, label, died)
                cell.outputs = list(cell.get("outputs", [])) + [_error("DeadKernelError", message)]
            except ValueError as error:
                if not str(error).startswith(_UNSIGNED_MESSAGE):
                    raise
                # jupyter_client refused a message from the kernel: nothing it says can be trusted now
                add_note(nb, "tests-tampered", "the kernel sent a message whose signature was wrong", cell=label)
                stopped = "the kernel sent a message the grader could not check"
                cell.outputs = list(cell.get("outputs", [])) + [
                    _error("TestsTampered", f"This cell does not count: {stopped}.")]
                continue
            except CellTimeoutError:
                died = f"ran longer than {limit} s and the kernel would not stop"
                add_note(nb, "timed-out", died, cell=label)
                self._explain_timeout(nb, cell, label, limit, again, restarted=True)
            defined = _cell_names(cell.source)[1]
            self._definitions.update(defined)
            self._hung -= set(defined)  # defined anew; if this cell hung in it, that is found below
            if died is not None:
                not_replayed.add(index)
                if restarts >= self.max_kernel_restarts:
                    stopped = f"the kernel stopped {restarts + 1} times"
                elif deadline is not None and time.monotonic() > deadline:
                    stopped = f"the notebook ran longer than {self.notebook_timeout} s in total"
                else:
                    restarts += 1
                    if not self._restart_kernel(nb, index, not_replayed):
                        stopped = "the cells before it could not be run again in a new kernel"
                    guarded = guarded and self.guard_tests
                continue
            for output in cell.get("outputs", []):
                if output.get("output_type") != "error":
                    continue
                if output.get("ename") == "CellTimeoutError":
                    not_replayed.add(index)
                    add_note(nb, "timed-out", f"ran longer than {limit} s and was interrupted", cell=label)
                    self._explain_timeout(nb, cell, label, limit, again)
                    break
                elif output.get("ename") == "MemoryError":
                    add_note(nb, "memory", f"ran out of the {self.memory_limit_mb} MB memory limit", cell=label)
                    if self.memory_limit_mb > 0:
                        output.evalue = memory_error_message(self.memory_limit_mb)
                        output.traceback = [f"\x1b[0;31mMemoryError\x1b[0m: {output.evalue}"]

    def _note_guard(self, nb, answer, label, blocked_seen):
        if answer["restored"]:
            add_note(nb, "tests-tampered", "put back before the test ran: " + "; ".join(answer["restored"][:8]),
                     cell=label)
        new = [b for b in answer.get("blocked", []) if b not in blocked_seen]
        blocked_seen.update(new)
        if new:
            add_note(nb, "blocked", "; ".join(new[:5]))


# -- scoring a test cell by its check -----------------------------------------------------------------

DISPLAYED_VALUE = "a test cell displayed a value; it was ignored and the test was scored by its check"
WARNING_NOTE = "\u26a0\ufe0f This cell also printed a warning (it does not cost points):\n"


def is_test_cell(cell) -> bool:
    """A graded code cell that is not an answer: a test, scored by nbgrader from its outputs."""
    return cell.cell_type == "code" and nbutils.is_grade(cell) and not nbutils.is_solution(cell)


def score_by_check(cell) -> bool:
    """Leave in a test cell only outputs nbgrader cannot read as a score; True if it displayed a value.

    nbgrader 0.9.6 (``utils.determine_grade``) gives a test cell 0 if an output is an error *or
    stderr*, and stops at the first ``execute_result``: full points for text, that number for a
    number (an error for a number above the cell's points). Student code running inside the test
    can display a value (``sys.displayhook('ok')``) or log a warning, so a value becomes a plain
    display (shown, never read as a score) and stderr becomes marked stdout. Errors stay, so the
    cell scores by whether its check failed.

    >>> cell = nbformat.v4.new_code_cell("check(...)", metadata={"nbgrader": {"grade": True, "points": 1}})
    >>> cell.outputs = [nbformat.v4.new_output("execute_result", {"text/plain": "'ok'"}, execution_count=3),
    ...                 nbformat.v4.new_output("stream", name="stderr", text="WARNING:root:slow\\n")]
    >>> score_by_check(cell), [o.output_type for o in cell.outputs], cell.outputs[1].name
    (True, ['display_data', 'stream'], 'stdout')
    >>> nbutils.determine_grade(cell)
    (1.0, 1.0)
    """
    displayed = False
    outputs, warning = [], None
    for output in cell.get("outputs", []):
        kind = output.get("output_type")
        if kind == "stream" and output.get("name") == "stderr":
            if warning is None:
                warning = from_dict({"output_type": "stream", "name": "stdout", "text": WARNING_NOTE})
                outputs.append(warning)
            warning.text += output.get("text", "")
            continue
        warning = None
        if kind == "execute_result":
            displayed = True
            output = from_dict({"output_type": "display_data", "data": dict(output.get("data", {})),
                                "metadata": dict(output.get("metadata", {}))})
        outputs.append(output)
    cell.outputs = outputs
    return displayed


class ScoreTestsByTheirChecks(NbGraderPreprocessor):
    """A test cell scores by whether its check failed, whatever the code it ran displayed or logged.

    Runs after the notebook ran and before nbgrader saves the scores (SaveAutoGrades). A test
    that displayed a value is noted for the class report; a warning stays visible in the
    feedback, marked as costing nothing.
    """

    def preprocess(self, nb, resources):
        for index, cell in enumerate(nb.cells):
            if is_test_cell(cell) and score_by_check(cell):
                add_note(nb, "displayed-value", DISPLAYED_VALUE, cell=_label(cell, index))
        return nb, resources


# -- the sandbox (bubblewrap) -------------------------------------------------------------------------

# Files of /etc the Python inside needs (library paths, time zone, fonts, user names); nothing else.
_ETC_FILES = ("/etc/ld.so.cache", "/etc/localtime", "/etc/fonts", "/etc/passwd", "/etc/group", "/etc/nsswitch.conf")
# Environment variables the kernel keeps inside the sandbox (every other one stays outside).
_KEPT_ENV = re.compile(r"^(LANG|LANGUAGE|LC_\w+|TZ|PYTHONDONTWRITEBYTECODE|PYTHONIOENCODING|PYTHONUTF8|"
                       r"PYTHONHASHSEED|MPLBACKEND|VIRTUAL_ENV|JPY_SESSION_NAME)$")
SANDBOX_HOME = "/tmp/home"
# bubblewrap ends itself on SIGINT (and --die-with-parent then ends the kernel), but the grader
# interrupts a cell that runs too long with SIGINT to the kernel's process group. bwrap starts
# with SIGINT ignored; the kernel sets its own handler while a cell runs, so it is interrupted.
_IGNORE_SIGINT = "import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_IGN); os.execvp(sys.argv[1], sys.argv[1:])"

_bubblewrap_checked: dict[str, str | None] = {}


class SandboxUnavailable(RuntimeError):
    """The sandbox a teacher asked for cannot start on this computer (the message says why)."""


def bubblewrap_problem(bwrap: str = "bwrap") -> str | None:
    """Why bubblewrap cannot sandbox a kernel here, in plain words (``None`` when it can)."""
    if bwrap in _bubblewrap_checked:
        return _bubblewrap_checked[bwrap]
    import subprocess

    path = shutil.which(bwrap)
    if path is None:
        problem = (f"the sandbox program bubblewrap ({bwrap}) is not installed; install it "
                   "(Debian or Ubuntu: sudo apt-get install bubblewrap; Fedora: sudo dnf install bubblewrap)")
    else:
        try:
            run = subprocess.run([path, "--unshare-all", "--die-with-parent", "--ro-bind", "/", "/", "true"],
                                 capture_output=True, text=True, timeout=30)
            said = (run.stderr or run.stdout).strip()
        except (OSError, subprocess.TimeoutExpired) as error:
            run, said = None, str(error)
        problem = None if run is not None and run.returncode == 0 else (
            f"bubblewrap is installed but cannot make a sandbox on this computer (it said: {said or 'nothing'}). "
            "It needs unprivileged user namespaces (on Ubuntu 24.04 and later, an AppArmor profile for bwrap)")
    _bubblewrap_checked[bwrap] = problem
    return problem


def _inside(path: Path, folder: Path) -> bool:
    return path == folder or folder in path.parents


def python_dirs() -> list[str]:
    """The folders of the Python installation that runs the kernel (read-only in the sandbox)."""
    import site
    import sys
    import sysconfig

    dirs = {sys.prefix, sys.base_prefix, sys.exec_prefix, sys.base_exec_prefix,
            os.path.dirname(os.path.realpath(sys.executable))}
    for name in ("stdlib", "platstdlib", "purelib", "platlib"):
        dirs.add(sysconfig.get_path(name))
    dirs.update(site.getsitepackages())
    if site.ENABLE_USER_SITE and os.path.isdir(site.getusersitepackages()):
        dirs.add(site.getusersitepackages())
    found = sorted({os.path.realpath(d) for d in dirs if d and os.path.isdir(d)} | {d for d in dirs if d and os.path.isdir(d)})
    # a folder inside another one is bound with it
    return [d for d in found if not any(d != o and _inside(Path(d), Path(o)) for o in found)]


def module_paths(names) -> list[str]:
    """Where these modules' files are (a package's folder), without importing them."""
    import importlib.util

    paths = []
    for name in names:
        try:
            spec = importlib.util.find_spec(name)
        except (ImportError, ValueError):
            continue
        if spec is None or not spec.origin or not os.path.exists(spec.origin):
            continue
        paths.append(os.path.dirname(spec.origin) if spec.submodule_search_locations else spec.origin)
    return paths


def bubblewrap_command(notebook_dir, readonly=(), shared=(), writable=(), hidden=(), empty_file: str = "",
                       bwrap: str = "bwrap") -> list[str]:
    """The bubblewrap command line a kernel runs under (the kernel's own command follows it).

    The kernel sees its notebook's folder (read-write), the folders in ``readonly`` (the Python
    installation, the course's helpers) except those in ``hidden`` (which look empty, as
    ``empty_file`` for a file: the answer key), ``shared`` (read-only, such as a socket's folder) and ``writable`` (read-write, the
    kernel's own connection files), the system's programs and
    libraries, and nothing else: no home folder, no course folder, a private empty /tmp, no
    network, no other processes. It dies with the grader.

    >>> cmd = bubblewrap_command("/c/autograded/ann/l1", readonly=["/c/helpers"], writable=["/tmp/k1"])
    >>> cmd[cmd.index("--chdir") + 1], "--unshare-all" in cmd, "--share-net" in cmd
    ('/c/autograded/ann/l1', True, False)
    >>> [cmd[i + 1] for i, a in enumerate(cmd) if a == "--bind"]
    ['/tmp/k1', '/c/autograded/ann/l1']
    """
    import sys

    cmd = [sys.executable, "-c", _IGNORE_SIGINT, shutil.which(bwrap) or bwrap,
           "--unshare-all", "--die-with-parent", "--hostname", "grading",
           # the kernel's parent is bwrap's own init here: no parent-watching (--die-with-parent does it)
           "--unsetenv", "JPY_PARENT_PID",
           "--ro-bind", "/usr", "/usr"]
    for name in ("bin", "sbin", "lib", "lib32", "lib64", "libx32"):
        top = Path("/") / name
        if top.is_symlink():
            cmd += ["--symlink", os.readlink(top), str(top)]
        elif top.is_dir():
            cmd += ["--ro-bind", str(top), str(top)]
    for path in _ETC_FILES:
        cmd += ["--ro-bind-try", path, path]
    cmd += ["--proc", "/proc", "--dev", "/dev", "--tmpfs", "/tmp", "--dir", SANDBOX_HOME]
    for folder in readonly:
        cmd += ["--ro-bind", str(folder), str(folder)]
    for path in hidden:
        cmd += ["--tmpfs", str(path)] if os.path.isdir(path) else ["--ro-bind", empty_file, str(path)]
    for folder in shared:
        cmd += ["--ro-bind", str(folder), str(folder)]
    for folder in writable:
        cmd += ["--bind", str(folder), str(folder)]
    cmd += ["--bind", str(notebook_dir), str(notebook_dir), "--chdir", str(notebook_dir)]
    return cmd


try:
    from jupyter_client.manager import AsyncKernelManager as _AsyncKernelManager
except ImportError:  # pragma: no cover (jupyter_client is part of nbgrader's requirements)
    _AsyncKernelManager = object


class SandboxedKernelManager(_AsyncKernelManager):
    """Starts the kernel under bubblewrap; GuardedExecute sets ``sandbox`` (a :class:`Sandbox`)."""

    sandbox = None

    async def _async_pre_start_kernel(self, **kw):
        kernel_cmd, kw = await super()._async_pre_start_kernel(**kw)
        kw["env"] = self.sandbox.environment(kw.get("env") or dict(os.environ))
        return self.sandbox.command() + ["--", *kernel_cmd], kw


class Sandbox:
    """What one notebook's kernel may see under bubblewrap, and the folders made for it.

    The kernel talks to the grader over Unix sockets (ZeroMQ's ``ipc`` transport) in a folder
    made for each kernel and bound into the sandbox. Variables the grader adds to the kernel's
    environment (beyond its own) go in too; one that names a file or folder outside the course
    and the home folder (a socket the kernel talks to, say) has that folder bound read-only.
    """

    def __init__(self, notebook_dir: Path, course_root: Path, readonly=(), pass_env=(), hidden=(),
                 bwrap: str = "bwrap"):
        self.notebook_dir = Path(notebook_dir)
        self.course_root = Path(course_root).resolve()
        self.readonly = list(readonly)
        self.hidden = [p for p in hidden if os.path.exists(p)]
        self.pass_env = set(pass_env)
        self.bwrap = bwrap
        self.shared: list[str] = []
        self.kernel_dirs: list[str] = []
        self._env: dict = {}
        for folder in self.readonly:
            if self._exposes(Path(folder).resolve()):
                raise SandboxUnavailable(f"the folder {folder} would be visible inside the sandbox, and it holds "
                                         "the course folder or your home folder. Grade with a Python installed "
                                         "elsewhere (for example a virtual environment in the course folder)")
        import tempfile

        handle, self.empty_file = tempfile.mkstemp(prefix="grading-empty-")  # stands in for hidden files
        os.close(handle)

    def _exposes(self, folder: Path) -> bool:
        home = Path(os.path.expanduser("~")).resolve()
        return _inside(self.course_root, folder) or _inside(home, folder) or folder == Path("/")

    def configure(self, km) -> None:
        """Point a new kernel manager at its own socket folder and the sandbox."""
        import tempfile

        folder = tempfile.mkdtemp(prefix="grading-kernel-")
        self.kernel_dirs.append(folder)
        self._copy_font_cache(folder)
        km.transport = "ipc"
        km.connection_file = os.path.join(folder, "kernel.json")
        km.ip = os.path.join(folder, "kernel-ipc")
        km.sandbox = self

    def _copy_font_cache(self, folder: str) -> None:
        # matplotlib would rebuild its font list in every (empty) sandbox: give each kernel a copy
        try:
            import matplotlib

            cache = matplotlib.get_cachedir()
            shutil.copytree(cache, os.path.join(folder, "matplotlib"),
                            ignore=lambda d, names: [n for n in names if not n.startswith("fontlist")])
        except Exception:
            return
        self._env["MPLCONFIGDIR"] = os.path.join(folder, "matplotlib")

    def environment(self, env: dict) -> dict:
        """The kernel's environment inside the sandbox (and note the folders it needs)."""
        added = {k: v for k, v in env.items() if os.environ.get(k) != v or k in self.pass_env}
        kept = {k: v for k, v in env.items() if _KEPT_ENV.match(k)}
        for value in added.values():
            if isinstance(value, str) and os.path.isabs(value):
                target = Path(value)  # a socket may not exist yet: its folder does
                folder = (target if target.is_dir() else target.parent).resolve()
                if folder.is_dir() and not self._exposes(folder) and str(folder) not in self.shared:
                    self.shared.append(str(folder))
        import sys

        path = os.pathsep.join([os.path.dirname(sys.executable), "/usr/local/bin", "/usr/bin", "/bin"])
        return {**kept, **added, **self._env, "PATH": path, "HOME": SANDBOX_HOME, "TMPDIR": "/tmp"}

    def command(self) -> list[str]:
        return bubblewrap_command(self.notebook_dir, readonly=self.readonly, shared=self.shared,
                                  writable=self.kernel_dirs[-1:], hidden=self.hidden, empty_file=self.empty_file,
                                  bwrap=self.bwrap)

    def close(self) -> None:
        for folder in self.kernel_dirs:
            shutil.rmtree(folder, ignore_errors=True)
        self.kernel_dirs = []
        if os.path.exists(self.empty_file):
            os.unlink(self.empty_file)
