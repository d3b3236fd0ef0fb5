"""The course benchmark (benchmarks/course.py) runs: its smoke mode gives every part, with numbers."""

import importlib
import inspect
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
PARTS = ("overhead", "learning", "notebooks", "grading", "downloads")
GAMES = ("CartPole-v1", "MountainCar-v0", "FrozenLake-v1", "TicTacToe-v0", "LunarLander-v3",
         "MountainCarContinuous-v0")  # a push of numbers (lessons 06, 08, 12), not a choice among a few


def numbers(value):
    """Every int or float inside a JSON value (True/False are not figures)."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return []
    if isinstance(value, (int, float)):
        return [value]
    items = value.values() if isinstance(value, dict) else value
    return [n for item in items for n in numbers(item)]


@pytest.fixture(scope="module")
def smoke():
    proc = subprocess.run([sys.executable, "benchmarks/course.py", "--smoke", "--json"], cwd=REPO,
                          capture_output=True, text=True, timeout=180)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return json.loads(proc.stdout)


@pytest.mark.slow
def test_every_part_has_figures(smoke):
    assert smoke["meta"]["smoke"] is True
    for part in PARTS:
        figures = numbers(smoke[part])
        assert figures, f"part {part!r} has no numbers: {smoke[part]}"
        assert all(math.isfinite(n) for n in figures), part


@pytest.mark.slow
def test_every_game_and_lesson_is_measured(smoke, all_lessons):
    overhead = {row["game"]: row for row in smoke["overhead"]["games"]}
    assert set(overhead) == set(GAMES)
    for row in overhead.values():
        assert row["steps_per_s"]["gymnasium.make"] > 0 and row["make_ratio"] > 0
    assert smoke["meta"]["lessons"] == all_lessons  # lessons come from solutions/, not a list
    assert set(smoke["downloads"]["release_notebooks_mb"]) == set(all_lessons)
    agents = {(row["lesson"], row.get("agent")) for row in smoke["learning"]["agents"]}
    assert ("03-cartpole-logic", "BetterAgent") in agents and ("07-q-learning", "QLearningAgent") in agents
    continuous = [r for r in smoke["learning"]["agents"] if r.get("agent") == "ContinuousRandomAgent"]
    assert [r.get("game") for r in continuous] == ["MountainCarContinuous-v0"]  # its own game, not skipped
    assert smoke["learning"]["tictactoe"]["perfect vs random"]["loss"] == 0  # perfect play never loses
    assert smoke["notebooks"]["lessons"][0]["errors"] == 0
    assert smoke["grading"]["lessons"][0]["graded"] == 1
    assert smoke["targets"] and all(isinstance(t["met"], bool) for t in smoke["targets"])


def _training_cell(lesson: str) -> str:
    notebook = json.loads((REPO / "solutions" / lesson / f"{lesson}.ipynb").read_text(encoding="utf-8"))
    cells = ["".join(c["source"]) for c in notebook["cells"] if c["cell_type"] == "code"]
    [cell] = [c for c in cells if "helpers.train(" in c and "for seed in" in c]
    return cell


@pytest.fixture
def benchmark_module(monkeypatch):
    """Imports a script from benchmarks/, which imports its neighbours as top-level modules."""
    monkeypatch.syspath_prepend(str(REPO / "benchmarks"))
    return importlib.import_module


def test_lesson_08s_threshold_script_trains_as_the_lesson_does(benchmark_module):
    script, cell = benchmark_module("thresholds_08"), _training_cell("08-mountain-car-q-learning")
    seeds = ", ".join(str(1000 * attempt) for attempt in range(script.ATTEMPTS))
    assert f"for seed in ({seeds}):" in cell
    assert f"range(1, {script.ROUNDS + 1})" in cell and f"games={script.ROUND}," in cell
    assert f"seeds=range({script.PRACTICE.start}, {script.PRACTICE.stop})" in cell


def test_lesson_12s_threshold_script_trains_as_the_lesson_does(benchmark_module):
    script, cell = benchmark_module("thresholds_12"), _training_cell("12-lunar-lander")
    seeds = ", ".join(str(1000 * attempt) for attempt in range(script.AGENTS))
    assert f"for seed in ({seeds}):" in cell
    assert f"games={script.GAMES}, seed=0" in cell
    assert f"seeds=range({script.PRACTICE.start}, {script.PRACTICE.stop})" in cell
    assert f"if practice >= {script.PRACTICE_BAR}:" in cell


def test_the_benchmark_trains_lessons_08_and_12_as_their_training_cells_do(benchmark_module):
    course = benchmark_module("course")
    for lesson, script in course.TRAINED_BY_THRESHOLD_SCRIPT.items():
        assert course.lesson_trainer(lesson, games=1) is benchmark_module(script).train_like_the_lesson
        assert list(inspect.signature(course.lesson_trainer(lesson, 1)).parameters) == ["agent_class", "env", "seed"]
    assert course.default_games("10-tic-tac-toe-training") == 8000  # games=GAMES, and GAMES = 8000
