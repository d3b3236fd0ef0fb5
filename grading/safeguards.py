"""What protects the grader's side from a notebook while it runs.

Code files handed in beside a notebook are removed (they could stand in for course modules), a
kernel whose memory passes the limit is stopped, and a gradebook file changed while a notebook
ran is put back.
"""

from __future__ import annotations

import re
import shutil
import threading
from pathlib import Path

# the files that can hold Python code (or a link to it)
CODE_FILE = re.compile(r".*\.(py|pyc|pyo|pyd|so|pth|dylib|dll)$", re.IGNORECASE)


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
            if any(CODE_FILE.match(p.name) for p in entry.rglob("*")):
                shutil.rmtree(entry)
                removed.append(rel + "/")
        elif CODE_FILE.match(rel) or entry.is_symlink():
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
