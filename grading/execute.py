"""nbgrader's Execute with limits a teacher sets, the kernel guard and grading notes.

:class:`GuardedExecute` runs the notebook like nbgrader's Execute, with limits: time per cell
(``Execute.timeout``, or less if the lesson asks for less) and per notebook, memory per kernel,
output per cell. It starts :mod:`grading.kernel_guard` in the kernel, restores what the tests rely
on before every test cell and fails a test whose code was changed while it ran; the checks' judge
(:mod:`grading.judge_host`) runs outside the kernel. A cell that kills the kernel, or will not
stop, counts as failed: a new kernel runs the cells before it again and grading goes on
(``max_kernel_restarts`` times per notebook). Nothing a notebook does stops the class. With
``sandbox = "bubblewrap"`` each kernel runs in a bubblewrap sandbox (:mod:`grading.sandbox`).
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

from jupyter_core.utils import ensure_async
from nbclient.exceptions import CellTimeoutError, DeadKernelError
from nbformat.notebooknode import from_dict
from nbgrader import utils as nbutils
from nbgrader.preprocessors import Execute
from traitlets import Bool, Float, Integer, List, Unicode

from grading import judge_host
from grading.guarded_kernel import GuardedKernel
from grading.hidden_tests import split_hidden_tests
from grading.kernel_guard import DEEP_MODULES, PRELOAD, PROTECTED_MODULES
from grading.lesson import lesson_cell_timeout, teacher_files
from grading.messages import (HIDDEN_FOUND, cell_names, dead_kernel_message, error_output, exercise_of,
                              hung_functions, memory_error_message, output_cut_message, timeout_message)
from grading.notes import add_note, cell_label, grade_id
from grading.safeguards import CODE_FILE, GradebookGuard, remove_shadow_files


class GuardedExecute(GuardedKernel, Execute):
    """nbgrader's Execute with per-notebook limits, the kernel guard and grading notes."""

    memory_limit_mb = Integer(
        2048, help="Memory one student's kernel may use, in MB (0: no limit).").tag(config=True)
    notebook_timeout = Integer(
        900, help="Seconds one notebook may run in total; cells after that are not run (0: no limit).").tag(config=True)
    max_output_kb = Integer(
        1024, help="Output kept per cell, in kB; the rest is dropped (0: no limit).").tag(config=True)
    max_kernel_restarts = Integer(
        2, help="How often a kernel that died is replaced in one notebook (the cells before are run again).",
    ).tag(config=True)
    guard_tests = Bool(
        True, help="Put back what the tests rely on before each test cell; fail a test whose code changed.",
    ).tag(config=True)
    seatbelt = Bool(
        True, help="Stop notebooks from starting programs or touching course files outside their folder.",
    ).tag(config=True)
    protected_modules = List(
        list(PROTECTED_MODULES), help="Modules whose functions and classes the guard restores.").tag(config=True)
    deep_modules = List(
        list(DEEP_MODULES), help="Modules whose every value (thresholds too) the guard restores.").tag(config=True)
    preload_modules = List(
        list(PRELOAD),
        help="Modules imported before the notebook's first cell (so files beside it cannot replace them).",
    ).tag(config=True)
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

    # -- the notebook -------------------------------------------------------------------------------------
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
        self._remove_shadow_files(nb)
        self._kernel_kwargs = {"env": self._kernel_environment()}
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

    def _remove_shadow_files(self, nb) -> None:
        given = teacher_files(self.config, self._assignment)
        self._keep_notebook_dir = any(CODE_FILE.match(f) for f in given)
        removed = remove_shadow_files(self._folder, given) if self._folder.is_dir() else []
        if removed:
            add_note(nb, "shadow-files", "removed before grading (they could stand in for the course's modules): "
                     + ", ".join(removed))

    def _kernel_environment(self) -> dict:
        if not any("log_level" in a for a in self.extra_arguments):
            # a kernel's start-up warnings (such as "running over TCP without encryption") are about
            # the grader's own computer, not the student's work
            self.extra_arguments = [*self.extra_arguments, "--IPKernelApp.log_level=ERROR"]
        env = {**os.environ, "PYTHONDONTWRITEBYTECODE": "1"}
        if not self.draw_animations:
            from helpers.render import NO_ANIMATIONS_VARIABLE

            env[NO_ANIMATIONS_VARIABLE] = "1"
        session_name = self.resources.get("metadata", {}).get("filename")
        if session_name:
            env["JPY_SESSION_NAME"] = session_name
        return env

    def _run_cells(self, nb, resources, guarded):
        run = _NotebookRun(guarded=guarded, deadline=time.monotonic() + self.notebook_timeout
                           if self.notebook_timeout > 0 else None)
        for index, cell in enumerate(nb.cells):
            if cell.cell_type != "code" or not cell.source.strip():
                continue
            label = cell_label(cell, index)
            if run.stopped is None and run.past_deadline():
                run.stopped = f"the notebook ran longer than {self.notebook_timeout} s in total"
                add_note(nb, "timed-out", run.stopped, cell=label)
            if run.stopped is not None:
                cell.outputs = [error_output("NotRun", f"This cell was not run: {run.stopped}.")]
                cell.execution_count = None
                continue
            self._grade_cell(nb, cell, resources, _CellRun(index, label), run)

    # -- one cell -------------------------------------------------------------------------------------------
    def _grade_cell(self, nb, cell, resources, this: _CellRun, run: _NotebookRun) -> None:
        """Run one cell (a test with the guard and the judge) and explain in plain words what stopped it."""
        died = None
        try:
            if not self._run_cell(nb, cell, resources, this, run):
                return
        except DeadKernelError:
            died = self._explain_dead_kernel(nb, cell, this.label)
        except ValueError as error:
            if not str(error).startswith(_UNSIGNED_MESSAGE):
                raise
            # jupyter_client refused a message from the kernel: nothing it says can be trusted now
            add_note(nb, "tests-tampered", "the kernel sent a message whose signature was wrong", cell=this.label)
            run.stopped = "the kernel sent a message the grader could not check"
            cell.outputs = list(cell.get("outputs", [])) + [
                error_output("TestsTampered", f"This cell does not count: {run.stopped}.")]
            return
        except CellTimeoutError:
            died = f"ran longer than {this.limit} s and the kernel would not stop"
            add_note(nb, "timed-out", died, cell=this.label)
            self._explain_timeout(nb, cell, this.label, this.limit, this.again, restarted=True)
        defined = cell_names(cell.source)[1]
        self._definitions.update(defined)
        self._hung -= set(defined)  # defined anew; if this cell hung in it, that is found below
        if died is not None:
            run.not_replayed.add(this.index)
            self._carry_on_after_dead_kernel(nb, this.index, run)
            return
        self._explain_errors(nb, cell, this, run)

    def _run_cell(self, nb, cell, resources, this: _CellRun, run: _NotebookRun) -> bool:
        """Run the cell; False if it was not run (the guard was gone before a test)."""
        is_test = nbutils.is_grade(cell)
        if is_test and run.guarded and not self._guard_before_test(nb, cell, this.label, run):
            return False
        judge_mark = self._judge.mark() if is_test else 0
        this.limit = self._get_timeout(cell)
        usual = self._cell_limit
        # given less time because code it uses already hung (the message says so)
        this.again = self._uses_hung(cell.source) if this.limit and (not usual or this.limit < usual) else set()
        if is_test:
            self._execute_test_in_parts(cell, resources, this.index)
        else:
            self.preprocess_cell(cell, resources, this.index)
        if self._output_cut:
            add_note(nb, "output-cut", f"printed more than {self.max_output_kb} kB", cell=this.label)
        if is_test and run.guarded:
            self._guard_after_test(nb, cell, this.label, run)
        if is_test:
            judge_host.check_test_cell(self._judge, nb, cell, judge_mark, this.label)
        return True

    def _guard_before_test(self, nb, cell, label, run: _NotebookRun) -> bool:
        before = self._guard()
        if before is None:
            add_note(nb, "tests-tampered", "the grading guard was removed or blocked", cell=label)
            run.stopped = "the notebook switched off the grading checks"
            cell.outputs = [error_output("TestsTampered", f"This test was not run: {run.stopped}.")]
            return False
        self._note_guard(nb, before, label, run.blocked_seen)
        return True

    def _guard_after_test(self, nb, cell, label, run: _NotebookRun) -> None:
        after = self._guard()
        if after is not None and not after["restored"]:
            self._note_guard(nb, after, label, run.blocked_seen)
            return
        detail = "; ".join(after["restored"][:5]) if after else "the grading guard stopped answering"
        add_note(nb, "tests-tampered", "code the test uses changed while it ran: " + detail, cell=label)
        cell.outputs = [error_output("TestsTampered", "This test does not count: the notebook changed "
                                     "the code the test uses while it ran (" + detail + ").")]
        if after is None:
            run.stopped = "the notebook switched off the grading checks"

    def _note_guard(self, nb, answer, label, blocked_seen):
        if answer["restored"]:
            add_note(nb, "tests-tampered", "put back before the test ran: " + "; ".join(answer["restored"][:8]),
                     cell=label)
        new = [b for b in answer.get("blocked", []) if b not in blocked_seen]
        blocked_seen.update(new)
        if new:
            add_note(nb, "blocked", "; ".join(new[:5]))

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
                    if is_hidden and not any(o.get("ename") in _STOPPED for o in errors):
                        for error in errors:
                            error.evalue = HIDDEN_FOUND + str(error.get("evalue", ""))
                            error.traceback = [HIDDEN_FOUND.strip()] + list(error.get("traceback", []))
                    break
        finally:
            cell.source = source
            cell.outputs = outputs

    # -- what stopped a cell -----------------------------------------------------------------------------
    def _explain_dead_kernel(self, nb, cell, label) -> str:
        if self._watchdog is not None and self._watchdog.tripped:
            died = f"used more than {self.memory_limit_mb} MB of memory, so the kernel was stopped"
            add_note(nb, "memory", died, cell=label)
            message = dead_kernel_message(self.memory_limit_mb)
        else:
            died = "made the kernel stop (it crashed, or the code ended it)"
            add_note(nb, "kernel-died", died, cell=label)
            message = dead_kernel_message()
        self.log.warning("%s: %s %s", self._student, label, died)
        cell.outputs = list(cell.get("outputs", [])) + [error_output("DeadKernelError", message)]
        return died

    def _carry_on_after_dead_kernel(self, nb, index: int, run: _NotebookRun) -> None:
        """A new kernel for the cells after this one, unless the notebook has had its share."""
        if run.restarts >= self.max_kernel_restarts:
            run.stopped = f"the kernel stopped {run.restarts + 1} times"
        elif run.past_deadline():
            run.stopped = f"the notebook ran longer than {self.notebook_timeout} s in total"
        else:
            run.restarts += 1
            if not self._restart_kernel(nb, index, run.not_replayed):
                run.stopped = "the cells before it could not be run again in a new kernel"
            run.guarded = run.guarded and self.guard_tests

    def _explain_errors(self, nb, cell, this: _CellRun, run: _NotebookRun) -> None:
        """Plain words for a cell that ran out of time or memory."""
        for output in cell.get("outputs", []):
            if output.get("output_type") != "error":
                continue
            if output.get("ename") == "CellTimeoutError":
                run.not_replayed.add(this.index)
                add_note(nb, "timed-out", f"ran longer than {this.limit} s and was interrupted", cell=this.label)
                self._explain_timeout(nb, cell, this.label, this.limit, this.again)
                break
            elif output.get("ename") == "MemoryError":
                add_note(nb, "memory", f"ran out of the {self.memory_limit_mb} MB memory limit", cell=this.label)
                if self.memory_limit_mb > 0:
                    output.evalue = memory_error_message(self.memory_limit_mb)
                    output.traceback = [f"\x1b[0;31mMemoryError\x1b[0m: {output.evalue}"]

    def _explain_timeout(self, nb, cell, label, limit, again: set[str], restarted: bool = False) -> None:
        """Replace the interrupt's traceback with plain words; remember what hung."""
        outputs = list(cell.get("outputs", []))
        interrupted = [o for o in outputs if o.get("output_type") == "error" and o.get("ename") == "KeyboardInterrupt"]
        frames = [f for o in interrupted for f in hung_functions(list(o.get("traceback", [])))]
        self._hung |= {f.split(".")[0] for f in frames}
        busy = frames[-1] if frames else (sorted(again)[0] if again else None)
        exercise = exercise_of(nb, busy) if busy else None
        message = timeout_message(limit, busy, exercise, again=bool(again), restarted=restarted)
        kept = [o for o in outputs if not (o.get("output_type") == "error" and o.get("ename") in _STOPPED)]
        cell.outputs = kept + [error_output("CellTimeoutError", message)]

    # -- time limits ----------------------------------------------------------------------------------------
    def _lesson_cell_limit(self, notebook: str | None) -> int | None:
        """Seconds per cell: Execute.timeout, or less if the lesson's release asks for less.

        A lesson whose cells all run in seconds states its own limit in its notebook metadata
        (``"grading": {"cell_timeout": 30}``), so a cell that never ends costs seconds, not minutes.
        The release on disk is read, not the hand-in, so a student cannot raise it.
        """
        limit = self._scaled(self.timeout if self.timeout and self.timeout > 0 else None)
        if not (self._assignment and notebook):
            return limit
        own = lesson_cell_timeout(self.config, self._assignment, notebook)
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
        limit = getattr(self, "_cell_limit", None) or self._scaled(
            self.timeout if self.timeout and self.timeout > 0 else None)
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
        reads, defined = cell_names(source)
        hung = self._hung_closure()
        return (reads - set(defined)) & hung

    async def _async_handle_timeout(self, timeout, cell=None):
        # nbclient logs "Timeout waiting for execute reply" without saying whose notebook it was
        where = (grade_id(cell) or "a cell") if cell is not None else "a cell"
        self.log.warning("%s: %s was still running after %s s, so it was stopped", self._student, where, timeout)
        if self.interrupt_on_timeout:
            await ensure_async(self.km.interrupt_kernel())
            if self.error_on_timeout:
                return {"content": {**self.error_on_timeout, "status": "error"}}
            return None
        raise CellTimeoutError.error_from_timeout_and_cell("Cell execution timed out", timeout, cell)

    # -- output per cell --------------------------------------------------------------------------------------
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


# how jupyter_client.session.Session.deserialize begins the errors for a message it cannot check
_UNSIGNED_MESSAGE = ("Invalid Signature", "Duplicate Signature", "Unsigned Message")
# the errors of a cell the grader stopped (its own words replace them)
_STOPPED = ("KeyboardInterrupt", "CellTimeoutError")


@dataclass
class _NotebookRun:
    """How grading one notebook is going: why it stopped (None: it goes on), kernels replaced."""

    guarded: bool
    deadline: float | None
    stopped: str | None = None
    restarts: int = 0
    blocked_seen: set = field(default_factory=set)
    not_replayed: set = field(default_factory=set)  # cells that killed the kernel or timed out

    def past_deadline(self) -> bool:
        return self.deadline is not None and time.monotonic() > self.deadline


@dataclass
class _CellRun:
    """One cell as it runs: where it is, its time limit, the hung code it uses (it gets less time)."""

    index: int
    label: str
    limit: int | None = None
    again: set = field(default_factory=set)
