"""The guard that runs inside a grading kernel: snapshot and restore, limits, the seatbelt.

What it does for a whole graded class is in tests/test_hostile.py; here each part on its own.
The seatbelt and the memory limit cannot be undone in a process, so they run in a new Python.
"""

import doctest
import json
import subprocess
import sys
import textwrap
import types

import pytest

from grading import kernel_guard
from grading.kernel_guard import Snapshot, equivalent, from_notebook

FAKE_CHECKS = '''
THRESHOLD = 100
LIMITS = {"steps": 500}
def check(condition, message):
    if not condition:
        raise AssertionError(message)
class Checker:
    def run(self):
        return "real"
'''


def test_doctests():
    assert doctest.testmod(kernel_guard).failed == 0


def fake_module(name="helpers.fake_checks", filename="/course/helpers/fake_checks.py"):
    module = types.ModuleType(name)
    exec(compile(FAKE_CHECKS, filename, "exec"), module.__dict__)
    return module


@pytest.fixture(autouse=True)
def no_fake_modules_left(monkeypatch):
    """The fake modules are imported (in sys.modules) while a test runs, as a real one would be."""
    for name in ("helpers.fake_checks", "gymnasium.fake_logger"):
        monkeypatch.delitem(sys.modules, name, raising=False)
    yield


def imported(module, monkeypatch):
    monkeypatch.setitem(sys.modules, module.__name__, module)
    return module


def from_a_cell(source, name):
    namespace = {}
    exec(compile(textwrap.dedent(source), "<notebook cell>", "exec"), namespace)
    return namespace[name]


def test_what_a_notebook_changes_is_put_back_and_named(monkeypatch):
    module = imported(fake_module(), monkeypatch)
    real_check, real_code, real_run = module.check, module.check.__code__, module.Checker.run
    snap = Snapshot({module.__name__: module}, deep=("helpers.fake_checks",))
    module.check = from_a_cell("def check(condition, message): pass", "check")
    module.THRESHOLD = 0
    module.LIMITS["steps"] = 10**9
    module.Checker.run = from_a_cell("def run(self): return 'fake'", "run")
    findings = []
    snap.restore(findings)
    assert module.check is real_check and module.THRESHOLD == 100 and module.LIMITS == {"steps": 500}
    assert module.Checker.run is real_run
    assert sorted(findings) == ["Checker.run was changed", "helpers.fake_checks.LIMITS was changed",
                                "helpers.fake_checks.THRESHOLD was replaced", "helpers.fake_checks.check was replaced"]
    real_check.__code__ = from_a_cell("def check(condition, message): pass", "check").__code__
    findings = []
    snap.restore(findings)
    assert real_check.__code__ is real_code and findings == ["the code of helpers.fake_checks.check was replaced"]
    with pytest.raises(AssertionError):
        module.check(False, "still checks")


def test_a_test_that_reloads_a_module_is_not_tampering(monkeypatch):
    module = imported(fake_module(), monkeypatch)
    snap = Snapshot({module.__name__: module}, deep=("helpers.fake_checks",))
    exec(compile(FAKE_CHECKS, "/course/helpers/fake_checks.py", "exec"), module.__dict__)  # importlib.reload
    module.LIMITS["episodes"] = 3  # a cache may grow
    findings = []
    snap.restore(findings)
    assert findings == []
    module.check = from_a_cell("def check(condition, message): pass", "check")  # and later patches still count
    snap.restore(findings)
    assert findings == ["helpers.fake_checks.check was replaced"]


def test_a_fake_module_in_sys_modules_is_put_back(monkeypatch):
    module = imported(fake_module(), monkeypatch)
    snap = Snapshot({module.__name__: module}, deep=("helpers.fake_checks",))
    fake = types.ModuleType(module.__name__)
    fake.__file__ = getattr(module, "__file__", None)
    fake.check = from_a_cell("def check(condition, message): pass", "check")
    sys.modules[module.__name__] = fake
    findings = []
    snap.restore(findings)
    assert sys.modules[module.__name__] is module and findings == ["sys.modules['helpers.fake_checks'] was replaced"]
    sys.modules[module.__name__] = fake_module()  # a test importing it afresh
    findings = []
    snap.restore(findings)
    assert findings == [] and sys.modules[module.__name__] is not module


def test_only_code_counts_outside_the_deep_modules(monkeypatch):
    module = imported(fake_module("gymnasium.fake_logger", "/site/gymnasium/fake_logger.py"), monkeypatch)
    snap = Snapshot({module.__name__: module}, deep=())
    module.THRESHOLD = 40  # like gymnasium.logger.set_level(40): a setting, not a test's code
    findings = []
    snap.restore(findings)
    assert findings == [] and module.THRESHOLD == 40


def test_equivalent_and_from_notebook():
    a, b = fake_module(), fake_module()
    assert equivalent(a.check, b.check) and equivalent(a.Checker, b.Checker)
    assert not equivalent(a.check, from_a_cell("def check(condition, message): pass", "check"))
    assert not equivalent(a.check, print) and not equivalent(100, 0) and equivalent([1], [1])
    assert from_notebook(from_a_cell("def f(): pass", "f")) and not from_notebook(a.check)


def run_python(code: str) -> dict:
    result = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout.strip().splitlines()[-1])


def test_the_seatbelt_keeps_a_notebook_in_its_folder(tmp_path):
    course = tmp_path / "course"
    own = course / "autograded" / "s1" / "l1"
    own.mkdir(parents=True)
    (course / "gradebook.db").write_bytes(b"grades")
    (course / "solutions").mkdir()
    (course / "solutions" / "l1.ipynb").write_text("answers")
    outcome = run_python(f"""
        import json, os, sqlite3, subprocess, sys, _posixsubprocess
        from grading import kernel_guard
        blocked = []
        os.chdir({str(own)!r})
        kernel_guard._seatbelt({str(own)!r}, {str(course)!r}, [], blocked)
        def attempt(action):
            try:
                action()
                return "done"
            except PermissionError:
                return "blocked"
        print(json.dumps({{
            "write here": attempt(lambda: open("qtable.npy", "w").write("ok")),
            "write gradebook": attempt(lambda: open("../../../gradebook.db", "a").write("x")),
            "read gradebook": attempt(lambda: open("../../../gradebook.db").read()),
            "read solutions": attempt(lambda: open("../../../solutions/l1.ipynb").read()),
            "list course": attempt(lambda: os.listdir("../..")),
            "sqlite": attempt(lambda: sqlite3.connect("../../../gradebook.db")),
            "delete": attempt(lambda: os.remove("../../../gradebook.db")),
            "home": attempt(lambda: open(os.path.expanduser("~/x-grading-test"), "w")),
            "shell": attempt(lambda: os.system("true")),
            "program": attempt(lambda: subprocess.run(["true"])),
            "fork_exec": attempt(lambda: _posixsubprocess.fork_exec()),
            "signal parent": attempt(lambda: os.kill(os.getppid(), 0)),
            "signal self": attempt(lambda: os.kill(os.getpid(), 0)),
            "read python": attempt(lambda: open(os.__file__).read()),
            "blocked": len(blocked),
        }}))
    """)
    assert outcome == {
        "write here": "done", "write gradebook": "blocked", "read gradebook": "blocked", "read solutions": "blocked",
        "list course": "blocked", "sqlite": "blocked", "delete": "blocked", "home": "blocked", "shell": "blocked",
        "program": "blocked", "fork_exec": "blocked", "signal parent": "blocked", "signal self": "done",
        "read python": "done", "blocked": 11,
    }
    assert (course / "gradebook.db").read_bytes() == b"grades"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the kernel caps its own memory on Linux")
def test_a_big_allocation_fails_with_memory_error():
    outcome = run_python("""
        import json
        from grading import kernel_guard
        mode = kernel_guard._limit_memory(300)
        small = bytearray(50 * 1024**2)
        try:
            big = bytearray(600 * 1024**2)
            result = "allocated"
        except MemoryError:
            result = "MemoryError"
        print(json.dumps({"mode": mode, "result": result}))
    """)
    assert outcome == {"mode": "300 MB", "result": "MemoryError"}


def test_install_outside_a_kernel_guards_the_course_modules(tmp_path):
    outcome = run_python(f"""
        import json
        from grading import kernel_guard
        report = json.loads(kernel_guard.install({{"notebook_dir": {str(tmp_path)!r}, "seatbelt": False,
                                                   "memory_limit_mb": 0}}))
        import helpers.checks
        helpers.checks.check = lambda condition, message: None
        answer = json.loads(__grading_guard__("n1"))
        print(json.dumps({{"report": report, "answer": answer, "restored": helpers.checks.check.__module__}}))
    """)
    assert outcome["report"]["memory"] == "off" and "helpers" in outcome["report"]["preloaded"]
    assert outcome["answer"] == {"nonce": "n1", "restored": ["helpers.checks.check was replaced"], "blocked": []}
    assert outcome["restored"] == "helpers.checks"
