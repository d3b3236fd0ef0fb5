"""The bubblewrap sandbox: a graded kernel that sees only its own folder, Python and the course's helpers.

With ``c.GuardedExecute.sandbox = "bubblewrap"`` each kernel starts under bubblewrap (Linux) with
no network, no home folder, no course folder and a private /tmp; the answer key looks empty.
"""

from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

# Files of /etc the Python inside needs (library paths, time zone, fonts, user names); nothing else.
_ETC_FILES = ("/etc/ld.so.cache", "/etc/localtime", "/etc/fonts", "/etc/passwd", "/etc/group", "/etc/nsswitch.conf")
# Environment variables the kernel keeps inside the sandbox (every other one stays outside).
_KEPT_ENV = re.compile(r"^(LANG|LANGUAGE|LC_\w+|TZ|PYTHONDONTWRITEBYTECODE|PYTHONIOENCODING|PYTHONUTF8|"
                       r"PYTHONHASHSEED|MPLBACKEND|VIRTUAL_ENV|JPY_SESSION_NAME)$")
SANDBOX_HOME = "/tmp/home"
# bubblewrap ends itself on SIGINT (and --die-with-parent then ends the kernel), but the grader
# interrupts a cell that runs too long with SIGINT to the kernel's process group. bwrap starts
# with SIGINT ignored; the kernel sets its own handler while a cell runs, so it is interrupted.
_IGNORE_SIGINT = ("import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_IGN); "
                  "os.execvp(sys.argv[1], sys.argv[1:])")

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
    existing = {d for d in dirs if d and os.path.isdir(d)}
    found = sorted({os.path.realpath(d) for d in existing} | existing)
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
    ``empty_file`` for a file: the answer key), ``shared`` (read-only, such as a socket's folder)
    and ``writable`` (read-write, the kernel's own connection files), the system's programs and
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
