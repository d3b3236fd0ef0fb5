"""The course's three packages, and the one way their imports run.

``helpers`` is what a student's kernel imports; ``judge`` is the answer key, imported only by the
judge process; ``grading`` is the teacher's. Imports run ``grading`` -> ``judge`` -> ``helpers``, and
the kernel guard (which runs inside the student's kernel) imports nothing of the judge.
"""

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
PACKAGES = ("helpers", "judge", "grading")
# What each package may import of the others.
ALLOWED = {"helpers": set(), "judge": {"helpers"}, "grading": {"helpers", "judge"}}
# Modules of grading that run inside the student's kernel: they may import helpers only.
IN_THE_KERNEL = ("grading/kernel_guard.py",)


def imported_packages(path: Path) -> dict[str, int]:
    """The course packages a module imports (at any depth of the file), with the line of the first import."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    found = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
        else:
            continue
        for name in names:
            top = name.split(".")[0]
            if top in PACKAGES:
                found.setdefault(top, node.lineno)
    return found


def modules(package: str) -> list[Path]:
    return sorted((REPO / package).rglob("*.py"))


@pytest.mark.parametrize("package", PACKAGES)
def test_imports_run_one_way(package):
    wrong = []
    for path in modules(package):
        for other, line in imported_packages(path).items():
            if other != package and other not in ALLOWED[package]:
                wrong.append(f"{path.relative_to(REPO)}:{line} imports {other}")
    assert not wrong, f"{package} may import only {sorted(ALLOWED[package]) or 'none of the others'}: {wrong}"


@pytest.mark.parametrize("module", IN_THE_KERNEL)
def test_what_runs_in_the_kernel_imports_no_answer_key(module):
    assert set(imported_packages(REPO / module)) <= {"helpers", "grading"}, module


def test_the_check_finds_an_import_against_the_direction(tmp_path):
    module = tmp_path / "sneaky.py"
    module.write_text("def f():\n    from judge.lessons import quiz\n    import grading.notes as n\n")
    assert imported_packages(module) == {"judge": 2, "grading": 3}


def test_the_kernel_starts_its_judge_as_a_program():
    """``helpers`` starts its judge by name, as a program, never by importing it."""
    client = (REPO / "helpers" / "checks" / "client.py").read_text(encoding="utf-8")
    assert "from judge.session import main" in client  # inside the judge process's command line
    assert "judge" not in imported_packages(REPO / "helpers" / "checks" / "client.py")
