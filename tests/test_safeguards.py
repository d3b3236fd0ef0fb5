"""What protects the grader's side: shadow files removed, a kernel's memory watched, the gradebook put back."""

import subprocess
import sys
import time

import pytest

from grading.safeguards import GradebookGuard, MemoryWatchdog, remove_shadow_files


def test_code_files_beside_the_notebook_are_removed(tmp_path):
    (tmp_path / "lesson.ipynb").write_text("{}")
    (tmp_path / "helpers.py").write_text("")
    (tmp_path / "numpy").mkdir()
    (tmp_path / "numpy" / "__init__.py").write_text("")
    (tmp_path / "data.csv").write_text("1,2")
    (tmp_path / "images").mkdir()
    (tmp_path / "images" / "cartpole.png").write_bytes(b"png")
    (tmp_path / "lesson_tools.py").write_text("")  # given out with the lesson
    assert remove_shadow_files(tmp_path, {"lesson_tools.py"}) == ["helpers.py", "numpy/"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["data.csv", "images", "lesson.ipynb", "lesson_tools.py"]


@pytest.mark.skipif(sys.platform == "win32", reason="uses a POSIX shell-free Python child")
def test_the_memory_watchdog_stops_a_growing_process():
    child = subprocess.Popen([sys.executable, "-c", (
        "import time\nblocks = []\nfor _ in range(100):\n"
        "    blocks.append(bytearray(20 * 1024**2))\n    time.sleep(0.05)\ntime.sleep(30)")])
    try:
        started = time.monotonic()
        with MemoryWatchdog(child.pid, 150, interval=0.05) as watchdog:
            child.wait(timeout=60)
        assert watchdog.tripped and watchdog.peak > 150 * 1024**2
        assert time.monotonic() - started < 30  # stopped long before the child would end
    finally:
        if child.poll() is None:
            child.kill()


def test_a_changed_gradebook_is_put_back(tmp_path):
    db = tmp_path / "gradebook.db"
    db.write_bytes(b"the real grades")
    with GradebookGuard(f"sqlite:///{db}") as guard:
        db.write_bytes(b"everyone gets 100")
        (tmp_path / "gradebook.db-journal").write_bytes(b"half a change")
    assert guard.changed and db.read_bytes() == b"the real grades"
    assert not (tmp_path / "gradebook.db-journal").exists()
    with GradebookGuard(f"sqlite:///{db}") as guard:
        pass
    assert not guard.changed
