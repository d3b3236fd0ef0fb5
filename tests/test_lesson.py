"""What grading reads of the lesson itself: its release, its own cell limit, the files it gives out."""

import nbformat
from traitlets.config import Config

from grading.lesson import lesson_cell_timeout, release_cells, teacher_files


def _course(tmp_path):
    config = Config()
    config.CourseDirectory.root = str(tmp_path)
    config.CourseDirectory.source_directory = "solutions"
    config.CourseDirectory.release_directory = "notebooks"
    return config


def test_the_release_gives_the_cells_and_the_lessons_own_limit(tmp_path):
    config = _course(tmp_path)
    (tmp_path / "notebooks" / "l1").mkdir(parents=True)
    notebook = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("x = 1")],
                                        metadata={"grading": {"cell_timeout": 30}})
    nbformat.write(notebook, tmp_path / "notebooks" / "l1" / "l1.ipynb")
    assert [c.source for c in release_cells(config, "l1", "l1", "sqlite:///nowhere.db")] == ["x = 1"]
    assert lesson_cell_timeout(config, "l1", "l1") == 30
    assert lesson_cell_timeout(config, "l1", "missing") == 0


def test_the_files_a_lesson_gives_out_are_its_source_folders_files_but_notebooks(tmp_path):
    config = _course(tmp_path)
    (tmp_path / "solutions" / "l1").mkdir(parents=True)
    for name in ("l1.ipynb", "lesson_tools.py", "data.csv"):
        (tmp_path / "solutions" / "l1" / name).write_text("")
    assert teacher_files(config, "l1") == {"lesson_tools.py", "data.csv"}
    assert teacher_files(config, None) == set() and teacher_files(config, "l2") == set()
