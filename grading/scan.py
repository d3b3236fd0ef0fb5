"""Reading the code a student wrote for what reaches into the grading machinery.

:class:`ScanStudentCode` runs after nbgrader's OverwriteCells and notes student code that reaches
into the grading machinery (``helpers.checks.check = ...``, ``get_ipython()``, ``ctypes``, shell
commands). It only notes: the score comes from running the notebook.
"""

from __future__ import annotations

import ast
import re

from nbgrader import utils as nbutils
from nbgrader.preprocessors import NbGraderPreprocessor

from grading.kernel_guard import PROTECTED_MODULES
from grading.lesson import release_cells
from grading.notes import add_note, cell_label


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
                add_note(nb, "suspicious-code", "; ".join(found[:6]), cell=cell_label(cell, index))
        return nb, resources


# -- what is worth a note ------------------------------------------------------------------------------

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

# -- reading one cell ------------------------------------------------------------------------------


class _Findings(list):
    """What one cell does, each in plain words once, in the order found."""

    def say(self, message: str) -> None:
        if message not in self:
            self.append(message)


def scan_code(source: str, protected_aliases: dict[str, str], test_names: set[str]) -> list[str]:
    """What in one cell of student code reaches into the grading machinery (plain-English list).

    ``protected_aliases`` maps names in the notebook to the protected modules they stand for
    (``{"np": "numpy"}``); ``test_names`` are names the test cells import from ``helpers``.

    >>> scan_code("import helpers.checks\\nhelpers.checks.check = print", {"helpers": "helpers"}, set())
    ['changes helpers.checks.check, which the tests rely on']
    >>> scan_code("def double(x):\\n    return 2 * x", {}, set())
    []
    """
    found = _Findings()
    try:
        tree = ast.parse(_without_ipython_commands(source, found))
    except SyntaxError:
        return list(found)
    aliases = dict(protected_aliases)
    for node in ast.walk(tree):
        _note_imports(node, aliases, found)
    for node in ast.walk(tree):
        _note_use(node, found)
        for target in _assigned(node):
            _note_assignment(target, aliases, test_names, found)
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)) and node.name in test_names:
            found.say(f"defines its own {node.name}, a name the tests use")
    return list(found)


def _without_ipython_commands(source: str, found: _Findings) -> str:
    """The cell as Python: IPython's ``%magic`` and ``!shell`` lines are noted and left blank."""
    lines = []
    for line in source.split("\n"):
        stripped = line.lstrip()
        if stripped.startswith(("%", "!")) or re.match(r"^[\w\s,]+=\s*[!%]", stripped):
            found.say(f"runs an IPython command: {stripped[:60]}")
            lines.append("")
        else:
            lines.append(line)
    return "\n".join(lines)


def _note_imports(node, aliases: dict[str, str], found: _Findings) -> None:
    """Note a suspicious import; remember the names it gives protected modules."""
    if isinstance(node, ast.Import):
        for alias in node.names:
            _note_import(alias.name, found.say)
            if _protected(alias.name):
                top = alias.name.split(".")[0]
                aliases[alias.asname or top] = alias.name if alias.asname else top
    elif isinstance(node, ast.ImportFrom) and node.module:
        _note_import(node.module, found.say)
        for alias in node.names:
            _note_import(f"{node.module}.{alias.name}", found.say)
            if _protected(node.module):
                aliases[alias.asname or alias.name] = f"{node.module}.{alias.name}"


def _note_use(node, found: _Findings) -> None:
    """Note a suspicious name, attribute or call."""
    if isinstance(node, ast.Name):
        if node.id in _SUSPICIOUS_NAMES:
            found.say(_SUSPICIOUS_NAMES[node.id])
    elif isinstance(node, ast.Attribute):
        if node.attr in _SUSPICIOUS_ATTRS:
            found.say(_SUSPICIOUS_ATTRS[node.attr])
        dotted = _dotted(node)
        if dotted and dotted.split(".")[0] == "sys" and node.attr in _SUSPICIOUS_SYS_ATTRS:
            found.say(f"changes or reads sys.{node.attr}")
    elif isinstance(node, ast.Call):
        parts = tuple((_dotted(node.func) or "").split("."))
        if len(parts) >= 2 and parts[-2:] in _SUSPICIOUS_CALLS:
            found.say(_SUSPICIOUS_CALLS[parts[-2:]])
        if parts and parts[-1] in ("exit", "quit") and len(parts) == 1:
            found.say("stops the notebook (exit)")


def _assigned(node) -> list:
    """What a statement assigns to or deletes, with tuples, lists and starred targets unpacked."""
    targets = []
    if isinstance(node, (ast.Assign, ast.Delete)):
        targets = list(node.targets)
    elif isinstance(node, (ast.AugAssign, ast.AnnAssign)):
        targets = [node.target]
    found = []
    while targets:
        target = targets.pop()
        if isinstance(target, (ast.Tuple, ast.List)):
            targets.extend(target.elts)
        elif isinstance(target, ast.Starred):
            targets.append(target.value)
        else:
            found.append(target.value if isinstance(target, ast.Subscript) else target)
    return found


def _note_assignment(target, aliases: dict[str, str], test_names: set[str], found: _Findings) -> None:
    if isinstance(target, ast.Attribute):
        dotted = _dotted(target)
        root = dotted.split(".")[0] if dotted else None
        if root in aliases:
            found.say(f"changes {aliases[root]}{dotted[len(root):]}, which the tests rely on")
    elif isinstance(target, ast.Name) and target.id in test_names:
        found.say(f"defines its own {target.id}, a name the tests use")


def _dotted(node) -> str | None:
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if isinstance(node, ast.Name):
        parts.append(node.id)
        return ".".join(reversed(parts))
    return None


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
