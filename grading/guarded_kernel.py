"""The kernel of one graded notebook: started in the sandbox, with the kernel guard, watched for memory.

:class:`GuardedKernel` is the part of :class:`grading.execute.GuardedExecute` that talks to the
kernel outside its cells: it starts each kernel (in the bubblewrap sandbox when the teacher chose
it), installs :mod:`grading.kernel_guard` in it, asks the guard what it put back before and after
every test, watches the kernel's memory, and replaces a kernel that died. Its settings are
GuardedExecute's traitlets.
"""

from __future__ import annotations

import ast
import contextlib
import json
import os
import shutil
import time
import uuid
from pathlib import Path
from queue import Empty

from jupyter_core.utils import ensure_async, run_sync
from nbclient.exceptions import CellTimeoutError, DeadKernelError

from grading.kernel_guard import ANSWER_KEY
from grading.lesson import coursedir
from grading.notes import add_note
from grading.safeguards import MemoryWatchdog
from grading.sandbox import (Sandbox, SandboxedKernelManager, SandboxUnavailable, bubblewrap_problem, module_paths,
                             python_dirs)

# The teacher's grading package: the kernel guard runs from it inside each graded kernel.
_GRADING_DIR = os.path.dirname(os.path.abspath(__file__))


class GuardedKernel:
    """Kernel start, guard and restart for :class:`grading.execute.GuardedExecute` (a mixin of it)."""

    # -- the sandbox ----------------------------------------------------------------------------------------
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
            problem = self._make_sandbox()
        if problem is not None:
            self._without_sandbox(nb, problem)
            yield
            return
        try:
            yield
        finally:
            self._sandbox.close()
            self._sandbox = None

    def _make_sandbox(self) -> str | None:
        """Make this notebook's sandbox; why it cannot be made, or None."""
        import helpers

        course_root = Path(coursedir(self.config).root)
        try:
            # the answer key only the judge (outside the kernel) reads looks empty inside
            hidden = module_paths([ANSWER_KEY])
            self._sandbox = Sandbox(self._folder, course_root, bwrap=self.bubblewrap, hidden=hidden,
                                    pass_env=self.sandbox_pass_env, readonly=[
                *python_dirs(), os.path.dirname(os.path.abspath(helpers.__file__)), _GRADING_DIR,
                *self.sandbox_readonly])
        except SandboxUnavailable as error:
            return str(error)
        return None

    def _without_sandbox(self, nb, problem: str) -> None:
        if not self.sandbox_fallback:
            # nbgrader would go on with the next student; nobody may be graded outside the sandbox
            shutil.rmtree(self._folder, ignore_errors=True)
            raise SystemExit(f"Grading stopped before this notebook ran, so nobody was graded: {problem}. "
                             "To grade without the sandbox, set c.GuardedExecute.sandbox = \"\" in "
                             "nbgrader_config.py (or c.GuardedExecute.sandbox_fallback = True to grade "
                             "and note it in the class report).")
        self.log.warning("Grading without the sandbox: %s", problem)
        add_note(nb, "no-sandbox", problem)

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
            if msg["parent_header"].get("msg_id") == msg_id:
                return _expression_value(msg)
        return None

    def _kernel_call(self, expression: str):
        return run_sync(self._async_kernel_call)(expression)

    def _guard(self):
        nonce = uuid.uuid4().hex
        answer = self._kernel_call(f"__grading_guard__({nonce!r})")
        if not isinstance(answer, dict) or answer.get("nonce") != nonce:
            return None
        return answer

    def _install_guard(self) -> dict | None:
        course = coursedir(self.config)
        settings = {
            "notebook_dir": str(self._folder),
            "course_root": os.path.abspath(course.root),
            "readable": [os.path.abspath(course.format_path(course.release_directory, ".", self._assignment or "."))],
            "memory_limit_mb": self.memory_limit_mb,
            "protected_modules": list(self.protected_modules),
            "deep_modules": list(self.deep_modules),
            "preload": list(self.preload_modules),
            "seatbelt": self.seatbelt,
            "keep_notebook_dir": self._keep_notebook_dir,
        }
        return self._kernel_call(f"__import__('grading.kernel_guard').kernel_guard.install({settings!r})")

    # -- starting and replacing the kernel --------------------------------------------------------------------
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


def _expression_value(msg):
    """The guard's answer in a kernel's reply: the JSON its expression returned (None if it failed)."""
    result = msg["content"].get("user_expressions", {}).get("r", {})
    if result.get("status") != "ok":
        return None
    text = result.get("data", {}).get("text/plain", "")
    try:
        return json.loads(ast.literal_eval(text))
    except (ValueError, SyntaxError, TypeError):
        return None
