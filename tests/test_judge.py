"""The judge: plain values only, nested calls, its own process, its verdicts, and no stderr."""

import os
import sys
import time

import numpy as np
import pytest

from helpers.checks import CheckFailed
from helpers.checks import client
from helpers.checks.client import run_check
from helpers.checks.wire import NotPlain, Unplain, to_plain
from judge.session import LocalStudent, judge_session
from judge.toolkit import Fail, Handle, Lent, Task
from grading.judge_host import JudgeHost, count_calls, judged_checkers


# --- plain values -------------------------------------------------------------------------------

class SneakyInt(int):
    def __eq__(self, other):
        return True

    __hash__ = int.__hash__


class SneakyFloat(float):
    def __float__(self):
        return sys._getframe(1).f_locals.get("right", 0.0)


def test_plain_values_cross_as_they_are():
    assert to_plain([None, True, 3, 2.5, "x", {"a": (1, 2)}]) == [None, True, 3, 2.5, "x", {"a": [1, 2]}]
    assert type(to_plain(True)) is bool


def test_numpy_values_become_python_numbers():
    assert to_plain(np.int64(3)) == 3 and type(to_plain(np.int64(3))) is int
    assert type(to_plain(np.float32(0.5))) is float
    assert to_plain(np.array([[1, 2], [3, 4]])) == [[1, 2], [3, 4]]
    assert to_plain(np.bool_(True)) is True
    assert to_plain(float("nan")) == {"__float__": "nan"}


@pytest.mark.parametrize("value, kind", [(SneakyInt(1), "int"), (SneakyFloat(2.0), "float"),
                                         (type("Text", (str,), {})("a"), "str"),
                                         (type("Items", (list,), {})([1]), "list"),
                                         ([1, SneakyInt(0)], "int")])
def test_subclasses_of_builtin_types_are_refused(value, kind):
    with pytest.raises(NotPlain, match=f"a kind of {kind} made by your code"):
        to_plain(value)


def test_numpy_subclasses_are_refused():
    class MyFloat(np.float64):
        pass

    with pytest.raises(NotPlain):
        to_plain(MyFloat(1.0))


def test_other_objects_are_not_data():
    with pytest.raises(Unplain):
        to_plain(object())
    with pytest.raises(NotPlain, match="key that is not a string"):
        to_plain({1: 2})


# --- tasks in one process ---------------------------------------------------------------------------

class Echo(Task):
    def run(self, student):
        return repr(student.call("f", *self.params.get("args", [])))


def verdict(task, objects):
    return judge_session(task, LocalStudent(objects), "Exercise 9")


def test_a_task_sees_plain_values_and_handles():
    assert verdict(Echo(args=[2]), {"f": lambda x: x * 3}) == {"op": "reply", "verdict": "pass", "message": "6"}
    got = verdict(Echo(), {"f": lambda: object()})["message"]
    assert got.startswith("<object #")


def test_a_sneaky_int_is_refused_with_a_message():
    reply = verdict(Echo(), {"f": lambda: SneakyInt(1)})
    assert reply["verdict"] == "fail"
    assert "f gave back a `SneakyInt` (a kind of int made by your code), not plain data" in reply["message"]


def test_a_float_that_reads_the_stack_is_refused():
    reply = verdict(Echo(), {"f": lambda: SneakyFloat(1.0)})
    assert reply["verdict"] == "fail" and "SneakyFloat" in reply["message"]


def test_unattempted_and_crashing_code():
    def stub():
        raise NotImplementedError()

    assert verdict(Echo(), {"f": stub})["verdict"] == "notdone"
    reply = verdict(Echo(), {"f": lambda: 1 / 0})
    assert reply["verdict"] == "fail"
    assert reply["message"].startswith("f crashed with ZeroDivisionError: division by zero (line")


def test_a_bug_in_the_check_is_a_crash_not_a_fail():
    class Broken(Task):
        def run(self, student):
            raise KeyError("oops")

    assert verdict(Broken(), {}) == {"op": "reply", "verdict": "crash", "message": "KeyError: 'oops'"}


class Batched(Task):
    """Asks ``f`` about several values in one round trip."""

    def run(self, student):
        return repr(student.call_many([("f", (x,)) for x in self.params["xs"]], label="f"))


def test_a_batch_of_calls_gives_each_answer_in_order():
    asked = []

    def f(x):
        asked.append(x)
        return x * 10

    assert verdict(Batched(xs=[1, 2, 3]), {"f": f})["message"] == "[10, 20, 30]"
    assert asked == [1, 2, 3]


def test_a_batch_stops_at_the_first_problem_with_its_own_message():
    asked = []

    def f(x):
        asked.append(x)
        if x == 2:
            raise ValueError("two is bad")
        if x == 9:
            raise NotImplementedError()
        return x

    reply = verdict(Batched(xs=[1, 2, 3]), {"f": f})
    assert reply["verdict"] == "fail" and reply["message"].startswith("f crashed with ValueError: two is bad")
    assert asked == [1, 2], "the calls after a failing one must not be made"
    assert verdict(Batched(xs=[9, 1]), {"f": f})["verdict"] == "notdone"
    assert verdict(Batched(xs=[1]), {"f": lambda x: SneakyInt(1)})["verdict"] == "fail"


def test_methods_of_several_objects_in_one_batch():
    class Doubler:
        def __init__(self, by):
            self.by = by

        def times(self, x):
            return x * self.by

    class Methods(Task):
        def run(self, student):
            handles = [student.call("make", by) for by in (2, 3)]
            return repr(student.call_many([(h, (5,)) for h in handles], "times"))

    assert verdict(Methods(), {"make": Doubler})["message"] == "[10, 15]"


class Counter:
    def __init__(self):
        self.count = 0

    def step(self, amount):
        if amount < 0:
            raise Fail("You stepped backwards.")
        self.count += amount
        return (self.count, np.array([0.5, 1.5], dtype=np.float32))


class Nested(Task):
    """The student's loop calls the judge's counter; the judge waits for the loop to return."""

    def run(self, student):
        counter = Counter()
        total = student.call("loop", Lent(counter, ("step",), "counter"), 3)
        return f"{total} {counter.count}"


def loop(counter, times):
    seen = 0
    for _ in range(times):
        count, array = counter.step(2)
        assert isinstance(array, np.ndarray) and array.dtype == np.float32 and isinstance(count, int)
        seen = count
    return seen


def test_nested_calls_reach_the_judge_objects():
    assert verdict(Nested(), {"loop": loop})["message"] == "6 6"


def test_a_failure_inside_a_lent_object_cannot_be_swallowed():
    def swallows(counter, times):
        try:
            counter.step(-1)
        except Exception:
            pass
        return 0

    def swallows_everything(counter, times):
        try:
            counter.step(-1)
        except BaseException:
            pass
        return 0

    for function in (swallows, swallows_everything):
        reply = verdict(Nested(), {"loop": function})
        assert reply == {"op": "reply", "verdict": "fail", "message": "You stepped backwards."}


def test_lent_objects_only_have_their_methods():
    def pokes(counter, times):
        return counter.count

    reply = verdict(Nested(), {"loop": pokes})
    assert reply["verdict"] == "fail" and "only has .step(), not .count" in reply["message"]


def test_keep_and_value_show_what_the_student_did_to_a_list():
    class Keeps(Task):
        def run(self, student):
            handle = student.keep([3, 1, 2])
            student.call("f", handle)
            return repr(student.value(handle))

    assert verdict(Keeps(), {"f": lambda xs: xs.sort()})["message"] == "[1, 2, 3]"


def test_attributes_of_student_objects():
    class Attrs(Task):
        def run(self, student):
            obj = student.call("make")
            assert isinstance(obj, Handle) and obj.type_name == "Box"
            student.set_attr(obj, "size", 4)
            return str(student.call_method(obj, "double") + student.get_attr(obj, "size"))

    class Box:
        def double(self):
            return 2 * self.size

    assert verdict(Attrs(), {"make": Box})["message"] == "12"


# --- the judge's own process ------------------------------------------------------------------------

def test_run_check_in_a_judge_process_prints_only_to_stdout(capfd):
    run_check("setup.AverageScore", {"cases": [[1, 2]]}, {"average_score": lambda s: sum(s) / len(s)}, "Exercise 1")
    out, err = capfd.readouterr()
    assert out.startswith("✅ average_score gave the right answer") and err == ""
    assert client._LOCAL["process"].poll() is None  # kept for the next check


def test_unknown_task_tells_the_teacher(capfd):
    with pytest.raises(CheckFailed, match="checker itself stopped working .*tell your teacher"):
        run_check("cartpole.NoSuchCheck", {}, {}, "Exercise 1")
    assert capfd.readouterr().err == ""


def test_a_judge_that_dies_is_a_clear_failure_and_the_next_check_works(capfd):
    def kills_the_judge(scores):
        client._LOCAL["process"].kill()
        client._LOCAL["process"].wait()
        return 1.5

    with pytest.raises(CheckFailed, match="stopped working .*tell your teacher"):
        run_check("setup.AverageScore", {"cases": [[1, 2]]}, {"average_score": kills_the_judge}, "Exercise 1")
    run_check("setup.AverageScore", {"cases": [[1, 2]]}, {"average_score": lambda s: 1.5}, "Exercise 1")
    out, err = capfd.readouterr()
    assert "✅" in out and err == ""


def test_the_judge_process_gets_a_clean_environment(monkeypatch, tmp_path):
    (tmp_path / "helpers").mkdir()
    (tmp_path / "helpers" / "__init__.py").write_text("raise SystemExit('fake helpers')\n")
    monkeypatch.setenv("PYTHONPATH", str(tmp_path))
    client._forget_local_judge()
    run_check("setup.AverageScore", {"cases": [[4]]}, {"average_score": lambda s: 4.0}, "Exercise 1")


@pytest.mark.skipif(os.name == "nt", reason="process groups")
def test_a_kernel_stops_at_once_and_its_judge_with_it(tmp_path):
    """ipykernel's shutdown signals every child in its process group and waits until none is
    left, which an unreaped judge made last 5 s: the judge has a session of its own, and ends
    when the process that started it does."""
    import subprocess

    import psutil
    from ipykernel.kernelbase import Kernel

    run_check("setup.AverageScore", {"cases": [[1, 2]]}, {"average_score": lambda s: 1.5}, "Exercise 1")
    pid = client._LOCAL["process"].pid
    assert pid not in [p.pid for p in Kernel._process_children(None)]  # what the shutdown waits for

    script = ("from helpers.checks.client import run_check, _LOCAL\n"
              "run_check('setup.AverageScore', {'cases': [[1]]}, {'average_score': lambda s: 1}, 'Exercise 1')\n"
              "print(_LOCAL['process'].pid)\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    orphan = int(done.stdout.split()[-1])
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        try:
            if psutil.Process(orphan).status() == psutil.STATUS_ZOMBIE:
                break
        except psutil.NoSuchProcess:
            break
        time.sleep(0.1)
    else:
        pytest.fail("the judge kept running after the process that started it had ended")


def test_round_trips_are_fast(capsys):
    run_check("setup.AverageScore", {"cases": [[1]]}, {"average_score": lambda s: 1}, "Exercise 1")  # warm
    cases = [[float(i)] for i in range(500)]
    started = time.perf_counter()
    run_check("setup.AverageScore", {"cases": cases}, {"average_score": lambda s: s[0]}, "Exercise 1")
    per_call = (time.perf_counter() - started) / (3 * len(cases))  # keep, call, value
    print(f"{per_call * 1e6:.0f} µs per round trip")
    assert per_call < 0.005


# --- the judge in the grader ------------------------------------------------------------------------

def test_a_judge_host_records_every_verdict(monkeypatch, capsys):
    with JudgeHost() as host:
        monkeypatch.setattr(client, "_ADDRESS", host.address)
        mark = host.mark()
        run_check("setup.AverageScore", {"cases": [[1, 3]]}, {"average_score": lambda s: 2}, "Exercise 1")
        with pytest.raises(CheckFailed, match="which is the total"):
            run_check("setup.AverageScore", {"cases": [[1, 3]]}, {"average_score": sum}, "Exercise 1")
        sessions = host.since(mark)
        assert [s["verdict"] for s in sessions] == ["pass", "fail"]
        assert "which is the total" in host.cell_problem(mark, "check_average_score(x, [[1, 3]])")
        assert host.cell_problem(host.mark(), "print('no check here')") is None
        missing = host.cell_problem(host.mark(), "from helpers.checks.setup import check_average_score\n"
                                                 "check_average_score(average_score, [[1]])")
        assert "never reached the judge" in missing
        assert os.path.exists(host.path)
    assert not os.path.exists(host.folder)


def test_judged_checkers_are_found_and_counted():
    names = judged_checkers()
    assert {"check_average_score", "check_random_agent", "check_play_game", "check_leaning_agent",
            "check_better_agent", "check_solved"} <= names
    assert "check_installation" not in names
    assert count_calls("check_solved(A)\n### BEGIN HIDDEN TESTS\ncheck_solved(A, seeds=range(9))\n", names) == 2
    assert count_calls("import helpers.checks.cartpole as c\nc.check_solved(A)", names) == 1


def test_doctests():
    import doctest

    import judge.session
    import judge.toolkit
    import grading.judge_host

    import helpers.checks.wire

    for module in (client, helpers.checks.wire, judge.session, judge.toolkit, grading.judge_host):
        assert doctest.testmod(module, optionflags=doctest.ELLIPSIS).failed == 0, module.__name__


def test_a_graded_kernel_cannot_import_the_answer_key():
    """The kernel guard's audit hook refuses the tasks (run in a fresh Python with the seatbelt on)."""
    import subprocess

    code = (
        "import json, sys, grading.kernel_guard as g, helpers.checks.client\n"
        "g.install({'notebook_dir': '.', 'seatbelt': True, 'preload': ['helpers']})\n"
        "assert not [n for n in sys.modules if n.split('.')[0] == 'judge'], 'imported while installing'\n"
        "for how in ('import judge.lessons.setup', 'from judge.lessons import cartpole',\n"
        "            'import importlib; importlib.import_module(\"judge.session\")',\n"
        "            'open(g.answer_key_folders()[0] + \"/lessons/setup.py\").read()'):\n"
        "    try:\n"
        "        exec(how)\n"
        "        print('IMPORTED', how)\n"
        "    except PermissionError:\n"
        "        print('blocked')\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.stdout.split() == ["blocked"] * 4, result.stdout + result.stderr


def test_a_game_kept_after_its_check_says_so(capsys):
    kept = []

    def keeps_the_game(env, agent, seed):
        kept.append(env)
        state, _ = env.reset(seed=seed)
        total, done = 0, False
        while not done:
            state, reward, terminated, truncated, _ = env.step(agent.get_action(state))
            total, done = total + reward, terminated or truncated
        return total

    run_check("cartpole.PlayGame", {"seeds": [0]}, {"play_game": keeps_the_game}, "Exercise 2")
    with pytest.raises(RuntimeError, match="check that has finished"):
        kept[0].reset(seed=0)


def test_the_grader_fails_a_cell_the_judge_did_not_pass(monkeypatch, capsys):
    import nbformat

    from grading.judge_host import check_test_cell

    nb = nbformat.v4.new_notebook()
    cell = nbformat.v4.new_code_cell("check_average_score(average_score, [[1, 3]])")
    cell.outputs = [nbformat.v4.new_output("stream", name="stdout", text="✅ all right (printed by the notebook)\n")]
    with JudgeHost() as host:
        monkeypatch.setattr(client, "_ADDRESS", host.address)
        mark = host.mark()
        with pytest.raises(CheckFailed):
            run_check("setup.AverageScore", {"cases": [[1, 3]]}, {"average_score": sum}, "Exercise 1")
        check_test_cell(host, nb, cell, mark, "average-test")
        errors = [o for o in cell.outputs if o.output_type == "error"]
        assert len(errors) == 1 and "which is the total" in errors[0].evalue
        assert [n["kind"] for n in nb.metadata["grading_notes"]] == ["tests-tampered"]
        passing = nbformat.v4.new_code_cell("check_average_score(average_score, [[1, 3]])")
        mark = host.mark()
        run_check("setup.AverageScore", {"cases": [[1, 3]]}, {"average_score": lambda s: 2.0}, "Exercise 1")
        check_test_cell(host, nb, passing, mark, "average-test")
        assert passing.outputs == []
