"""The course's benchmark: how fast it runs, trains and grades, and how well its agents learn.

Run from the repository root:

    python benchmarks/course.py            # everything (about 11 minutes on 2 cores)
    python benchmarks/course.py --json     # the same figures as JSON
    python benchmarks/course.py --smoke    # a few steps of each part (seconds: proves it runs)
    python benchmarks/course.py --overhead-only   # part 1 alone: the speed promises of helpers

Parts: 1 overhead (steps per second through the course's wrappers and loops against plain
Gymnasium), 2 learning (each lesson's reference agents over 100 fresh seeds beside random play and
the references), 3 notebooks (run time of each solution notebook), 4 grading (``nbgrader
autograde`` per hand-in, and a class of 30 with one looping and one crashing hand-in; skip with
``--skip-grading``), 5 downloads (release notebooks, GIFs, site pages, the install).

Machines are noisy: every timing is a median of interleaved repeats or a ratio to a reference
measured in the same run. Lessons are found in ``solutions/``, so a new lesson joins by itself.
"""

from __future__ import annotations

import argparse
import ast
import base64
import contextlib
import datetime
import importlib
import inspect
import io
import itertools
import json
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import gymnasium as gym
import nbformat
import numpy as np

import helpers
from helpers.envs.tictactoe import perfect_policy

sys.path.insert(0, str(Path(__file__).resolve().parent))
from solutions import REPO, reference_answers

GAMES = ["CartPole-v1", "MountainCar-v0", "MountainCarContinuous-v0", "FrozenLake-v1", "TicTacToe-v0", "LunarLander-v3"]
# Steps per timed repeat: about a tenth of a second of play each (LunarLander is 15x slower).
STEPS = {"CartPole-v1": 4000, "MountainCar-v0": 4000, "MountainCarContinuous-v0": 4000, "FrozenLake-v1": 4000,
         "TicTacToe-v0": 2000, "LunarLander-v3": 600}
EVAL_SEEDS = range(7000, 7100)  # no test, check or threshold uses these seeds
TARGETS = {"helpers.make": 0.9, "loop": 0.85, "reference agent loop": 0.6, "course seconds": 300,
           "hand-in seconds": 30, "class seconds": 300, "gif MB": 1.0, "page MB": 3.0}
MB = 1e6


def lessons() -> list[str]:
    """Lesson folders of solutions/ that hold a notebook of the same name (as the tests find them)."""
    root = REPO / "solutions"
    return sorted(d.name for d in root.iterdir() if (d / f"{d.name}.ipynb").is_file())


def median(values) -> float:
    return float(statistics.median(values))


def spread(scores) -> dict:
    scores = np.asarray(scores, dtype=float)
    return {"mean": float(scores.mean()), "std": float(scores.std()), "min": float(scores.min()),
            "max": float(scores.max()), "games": int(scores.size)}


# ---- lessons' reference agents -----------------------------------------------------------------


def source(lesson: str):
    """The lesson's solution notebook."""
    return nbformat.read(REPO / "solutions" / lesson / f"{lesson}.ipynb", as_version=4)


def code_cells(lesson: str) -> list[str]:
    return [cell.source for cell in source(lesson).cells if cell.cell_type == "code"]


def lesson_env(lesson: str, namespace: dict) -> gym.Env | None:
    """The lesson's env: the ``env`` its first cell makes, else its first ``env = helpers.make(...)``."""
    if isinstance(namespace.get("env"), gym.Env):
        return namespace["env"]
    for code in code_cells(lesson):
        found = re.search(r"^env = (helpers\.make\(.*\))$", code, re.M)
        if found:
            return eval(found.group(1), {"helpers": helpers})  # the lesson's own code, from this repo
    return None


def other_envs(lesson: str) -> list[gym.Env]:
    """The lesson's other games: each ``helpers.make(...)`` of its cells whose arguments are plain values."""
    calls = dict.fromkeys(m for code in code_cells(lesson) for m in re.findall(r"helpers\.make\([^()]*\)", code))
    envs = []
    for call in calls:
        with contextlib.suppress(Exception):  # a name from the lesson (opponent=agent): not a plain game
            envs.append(eval(call, {"__builtins__": {}, "helpers": helpers}))  # the lesson's own code, from this repo
    return envs


def default_games(lesson: str) -> int | None:
    """How many games the lesson trains its agent for: the ``games=`` of its first ``helpers.train``
    call, a number or a name the lesson sets to a number (``GAMES = 8000``)."""
    trees = []
    for code in code_cells(lesson):
        with contextlib.suppress(SyntaxError):
            trees.append(ast.parse(code))
    numbers = {target.id: node.value.value for tree in trees for node in ast.walk(tree)
               if isinstance(node, ast.Assign) and isinstance(node.value, ast.Constant)
               and isinstance(node.value.value, int) for target in node.targets if isinstance(target, ast.Name)}
    for tree in trees:
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and ast.unparse(node.func) == "helpers.train":
                for keyword in node.keywords:
                    if keyword.arg == "games" and isinstance(keyword.value, ast.Constant):
                        return int(keyword.value.value)
                    if keyword.arg == "games" and isinstance(keyword.value, ast.Name):
                        return numbers.get(keyword.value.id)
    return None


def reference_agents() -> list[dict]:
    """Every agent class a lesson's solution cells define (an object with get_action), with its env."""
    found = []
    for lesson in lessons():
        try:
            with contextlib.redirect_stdout(io.StringIO()):
                namespace = reference_answers(lesson)
        except Exception as error:  # a lesson whose cells need a notebook around them
            found.append({"lesson": lesson, "skipped": f"solution cells do not run alone: {error!r}"[:200]})
            continue
        classes = {name: obj for name, obj in namespace.items()
                   if isinstance(obj, type) and callable(getattr(obj, "get_action", None))
                   and not obj.__module__.startswith(("helpers", "gymnasium"))}
        if not classes:
            continue
        env = lesson_env(lesson, namespace)
        if env is None:
            found.append({"lesson": lesson, "skipped": "no env = helpers.make(...) in the lesson"})
            continue
        candidates = None
        for name, cls in classes.items():
            agent_env, error = None, None
            if candidates is None:
                candidates = [env] + [e for e in other_envs(lesson) if e.spec.id != env.spec.id]
            for candidate in candidates:
                try:  # an agent for another game of the lesson (06's continuous one) is made for that game
                    with contextlib.redirect_stdout(io.StringIO()):
                        build_agent(cls, candidate, 0)
                    agent_env = candidate
                    break
                except Exception as failure:
                    error = error or failure
            if agent_env is None:
                found.append({"lesson": lesson, "agent": name,
                              "skipped": f"cannot be made for {env.spec.id}: {error!r}"[:200]})
                continue
            learns = callable(getattr(cls, "train", None)) and callable(getattr(cls, "reduce_greediness", None))
            found.append({"lesson": lesson, "agent": name, "cls": cls, "env": agent_env, "learns": learns,
                          "games": default_games(lesson) if learns else None})
    return found


def build_agent(cls, env, seed: int):
    params = inspect.signature(cls).parameters
    kwargs = {"seed": seed} if "seed" in params else {}
    return cls(env, **kwargs) if "env" in params else cls(**kwargs)


def game_label(env: gym.Env) -> str:
    spec = env.spec
    registered = gym.spec(spec.id).kwargs  # only what the lesson changed from the game's defaults
    extra = {k: v for k, v in spec.kwargs.items() if k != "render_mode" and registered.get(k, object()) != v}
    return spec.id + "".join(f" {k}={v}" for k, v in extra.items())


def bare_copy(env: gym.Env) -> gym.Env:
    """Plain Gymnasium's version of a course env: the same game and settings, no course wrapper."""
    return gym.make(env.spec.id, **{**env.spec.kwargs, "render_mode": "rgb_array"})


# ---- part 1: overhead --------------------------------------------------------------------------


def replaying(actions: list):
    """A player that plays ``actions`` in order, over and over, whatever the state."""
    cycle = itertools.cycle(actions)
    return lambda state: next(cycle)


def bare_loop(env, agent, steps: int) -> float:
    """Steps per second of a plain env.step loop (reset when a game ends)."""
    state, _ = env.reset(seed=0)
    started = time.perf_counter()
    for _ in range(steps):
        state, _, terminated, truncated, _ = env.step(agent(state))
        if terminated or truncated:
            state, _ = env.reset()
    return steps / (time.perf_counter() - started)


def episode_loop(env, agent, steps: int) -> float:
    played, started = 0, time.perf_counter()
    while played < steps:  # seeded as bare_loop is, so both play the same games
        played += helpers.run_episode(env, agent, seed=None if played else 0, max_steps=steps - played).steps
    return played / (time.perf_counter() - started)


class Idle:
    """A learner that learns nothing: what helpers.train costs on its own."""

    def __init__(self, agent):
        self.get_action, self.steps = agent, 0

    def train(self, experience):
        self.steps += 1

    def reduce_greediness(self):
        pass


def train_loop(env, agent, steps: int) -> float:
    learner, started = Idle(agent), time.perf_counter()
    while learner.steps < steps:  # a lesson trains hundreds of games per call
        helpers.train(env, learner, games=50, seed=None if learner.steps else 0, progress=False)
    return learner.steps / (time.perf_counter() - started)


class Counted:
    """Passes everything to a learning agent, counting its training steps."""

    def __init__(self, agent):
        self.agent, self.get_action, self.steps = agent, agent.get_action, 0

    def train(self, experience):
        self.steps += 1
        self.agent.train(experience)

    def reduce_greediness(self):
        self.agent.reduce_greediness()


def agent_loop(entry, steps: int, actions: list | None = None) -> float:
    """Steps per second of a lesson's reference agent playing (and learning) through helpers.
    With ``actions``, a list, the actions it chose are added to it (for the bare loop to replay)."""
    env = entry["env"]
    agent = build_agent(entry["cls"], env, seed=0)
    choose = agent.get_action
    if actions is not None:
        def choose(state):
            actions.append(agent.get_action(state))
            return actions[-1]
    played, started = 0, time.perf_counter()
    if entry["learns"]:
        learner = Counted(agent)
        learner.get_action = choose
        while learner.steps < steps:
            helpers.train(env, learner, games=50, seed=None if learner.steps else 0, progress=False)
        played = learner.steps
    else:
        while played < steps:
            played += helpers.run_episode(env, choose, seed=None if played else 0, max_steps=steps - played).steps
    return played / (time.perf_counter() - started)


def overhead(repeats: int, scale: float, agents: list[dict]) -> dict:
    rows = []
    for game in GAMES:
        steps = max(20, int(STEPS[game] * scale))
        plain, course = gym.make(game, render_mode="rgb_array"), helpers.make(game)
        space = course.action_space
        if isinstance(space, gym.spaces.Discrete):
            actions = np.random.default_rng(0).integers(space.n, size=steps).tolist()  # Python ints, as agents give
        else:  # a push: float32 arrays, as the space makes them
            space.seed(0)
            actions = [space.sample() for _ in range(steps)]
        # the same actions, in the same order, for every variant
        variants = {"gymnasium.make": lambda: bare_loop(plain, replaying(actions), steps),
                    "helpers.make": lambda: bare_loop(course, replaying(actions), steps),
                    "run_episode": lambda: episode_loop(course, replaying(actions), steps),
                    "train": lambda: train_loop(course, replaying(actions), steps)}
        rows.append({"game": game, "steps": steps, **interleaved(variants, repeats)})
        for row_key, ref in (("make_ratio", "gymnasium.make"), ("run_episode_ratio", "helpers.make"),
                             ("train_ratio", "helpers.make")):
            name = {"make_ratio": "helpers.make", "run_episode_ratio": "run_episode", "train_ratio": "train"}[row_key]
            rows[-1][row_key] = median(a / b for a, b in zip(rows[-1]["runs"][name], rows[-1]["runs"][ref]))
    agent_rows = []
    for entry in agents:
        if "cls" not in entry:
            continue
        steps = max(20, int(STEPS.get(entry["env"].spec.id, 2000) * scale))
        plain = bare_copy(entry["env"])
        chosen = []  # the agent's own actions, so the bare loop plays the same games (their resets too)
        agent_loop(entry, steps, chosen)
        variants = {"gymnasium loop": lambda: bare_loop(plain, replaying(chosen), steps),
                    "reference agent": lambda e=entry: agent_loop(e, steps)}
        result = interleaved(variants, repeats)
        runs = result["runs"]
        result["ratio"] = median(a / b for a, b in zip(runs["reference agent"], runs["gymnasium loop"]))
        agent_rows.append({"lesson": entry["lesson"], "agent": entry["agent"], "game": game_label(entry["env"]),
                           "steps": steps, **result})
    return {"repeats": repeats, "games": rows, "reference_agents": agent_rows}


def interleaved(variants: dict, repeats: int) -> dict:
    """Run each variant once per repeat, in a rotating order; steps/s of every run and the medians."""
    runs = {name: [] for name in variants}
    names = list(variants)
    for repeat in range(repeats):
        for name in names[repeat % len(names):] + names[:repeat % len(names)]:
            runs[name].append(variants[name]())
    return {"runs": runs, "steps_per_s": {name: median(values) for name, values in runs.items()}}


# ---- part 2: learning quality ------------------------------------------------------------------


def random_play(env, seeds) -> list[float]:
    return [helpers.run_episode(env, lambda state: env.action_space.sample(), seed=s).total_reward for s in seeds]


def tictactoe_rates(agent, seeds) -> dict:
    env = helpers.make("TicTacToe-v0")  # the random opponent; the agent moves first
    outcomes = [helpers.run_episode(env, agent, seed=s).info["outcome"] for s in seeds]
    return {kind: outcomes.count(kind) / len(outcomes) for kind in ("win", "draw", "loss", "illegal")} | {
        "games": len(outcomes)}


AGENT_SEEDS = 3  # learning agents trained per lesson agent; the fresh seeds are shared out among them
# Lessons whose training cell is more than one helpers.train call (a practice exam, a new agent when
# one fails it): the same loop is in their threshold script, and the benchmark trains with it.
TRAINED_BY_THRESHOLD_SCRIPT = {"08-mountain-car-q-learning": "thresholds_08", "12-lunar-lander": "thresholds_12"}


def lesson_trainer(lesson: str, games: int, own_loop: bool = True):
    """``train(agent_class, env, seed) -> (agent, games played)``, as the lesson's training cell trains
    (``own_loop``), or ``games`` games of ``helpers.train`` (a smoke run's few games)."""
    if own_loop and lesson in TRAINED_BY_THRESHOLD_SCRIPT:
        return importlib.import_module(TRAINED_BY_THRESHOLD_SCRIPT[lesson]).train_like_the_lesson

    def train(agent_class, env, seed):
        agent = build_agent(agent_class, env, seed)
        helpers.train(env, agent, games, seed=seed, progress=False)
        return agent, games
    return train


def learning(agents: list[dict], seeds, games_override: int | None, agent_seeds: int = AGENT_SEEDS) -> dict:
    rows = []
    for entry in agents:
        if "cls" not in entry:
            rows.append(entry)
            continue
        env, row = entry["env"], {"lesson": entry["lesson"], "agent": entry["agent"], "game": game_label(entry["env"])}
        if entry["learns"]:
            games = games_override or entry["games"] or 500
            train = lesson_trainer(entry["lesson"], games, own_loop=not games_override)
            scores, seconds, played = [], [], []
            trained = max(1, min(agent_seeds, len(seeds)))
            # a few agents, trained at the lesson's defaults (training is the slow part: 100 agents of
            # lessons 10-12 would take most of an hour); each plays its share of the fresh seeds greedily
            for number, share in enumerate(np.array_split(np.asarray(seeds), trained)):
                started = time.perf_counter()
                agent, games_played = train(entry["cls"], env, number)
                seconds.append(time.perf_counter() - started)
                played.append(games_played)
                with helpers.greedy(agent) if hasattr(agent, "epsilon") else contextlib.nullcontext():
                    scores += [helpers.run_episode(env, agent, seed=int(seed)).total_reward for seed in share]
            row |= {"training_games": round(median(played)), "train_seconds_median": median(seconds),
                    "agent_seeds": trained}
        else:
            scores = helpers.evaluate(env, build_agent(entry["cls"], env, 0), seeds)
        row |= spread(scores)
        row["random"] = spread(random_play(env, seeds))
        row["reward_threshold"] = env.spec.reward_threshold
        rows.append(row)
    baselines = []
    for game in GAMES:
        env = helpers.make(game)
        baselines.append({"game": game, "player": "random", **spread(random_play(env, seeds)),
                          "reward_threshold": gym.spec(game).reward_threshold})
    lander = gym.make("LunarLander-v3")
    from gymnasium.envs.box2d.lunar_lander import heuristic
    heuristic_scores = helpers.evaluate(lander, lambda state: heuristic(lander.unwrapped, state), seeds)
    baselines.append({"game": "LunarLander-v3", "player": "built-in heuristic", **spread(heuristic_scores),
                      "reward_threshold": gym.spec("LunarLander-v3").reward_threshold})
    many = range(EVAL_SEEDS.start, EVAL_SEEDS.start + 10 * len(seeds))  # tic-tac-toe games are short
    rng = np.random.default_rng(0)

    def random_legal(state):
        return int(rng.choice(np.flatnonzero(np.asarray(state) == 0)))

    ttt = {"perfect vs random": tictactoe_rates(perfect_policy, many),
           "random (legal moves) vs random": tictactoe_rates(random_legal, many)}
    return {"seeds": f"{seeds.start}-{seeds.stop - 1}", "agents": rows, "baselines": baselines, "tictactoe": ttt}


# ---- part 3: the solution notebooks ------------------------------------------------------------


def run_notebook(lesson: str, workdir: Path) -> tuple[float, nbformat.NotebookNode]:
    """Run a copy of the solution notebook top to bottom, as the tests do; seconds and the result."""
    from nbclient import NotebookClient

    folder = workdir / lesson
    shutil.copytree(REPO / "solutions" / lesson, folder,
                    ignore=shutil.ignore_patterns(".ipynb_checkpoints", "__pycache__"))
    nb = nbformat.read(folder / f"{lesson}.ipynb", as_version=4)
    client = NotebookClient(nb, timeout=600, allow_errors=True, resources={"metadata": {"path": str(folder)}})
    started = time.perf_counter()
    client.execute()
    return time.perf_counter() - started, nb


def embedded_gifs(nb) -> list[int]:
    """Sizes in bytes of the GIFs in a run notebook's outputs (as image/gif or inside HTML)."""
    sizes = []
    for cell in nb.cells:
        for output in cell.get("outputs", []):
            data = output.get("data", {})
            if "image/gif" in data:
                sizes.append(len(base64.b64decode(data["image/gif"])))
            elif "text/html" in data:
                html = "".join(data["text/html"]) if isinstance(data["text/html"], list) else data["text/html"]
                sizes += [len(base64.b64decode(b))
                          for b in re.findall(r"data:image/gif;base64,([A-Za-z0-9+/=]+)", html)]
    return sizes


def notebooks(chosen: list[str], workdir: Path) -> tuple[dict, dict]:
    rows, gifs = [], {}
    for lesson in chosen:
        seconds, nb = run_notebook(lesson, workdir)
        errors = sum(o.get("output_type") == "error" for c in nb.cells for o in c.get("outputs", []))
        rows.append({"lesson": lesson, "seconds": seconds, "errors": errors})
        gifs[lesson] = embedded_gifs(nb)
    return {"lessons": rows, "total_seconds": sum(r["seconds"] for r in rows)}, gifs


# ---- part 4: grading ---------------------------------------------------------------------------

RAISES = 'raise RuntimeError("broken on purpose")'
LOOPS = "while True:\n    pass"
CRASHES = "import os\nos._exit(1)  # Python itself stops, as a crash in native code would"


class Grader:
    """A throw-away course (nbgrader_config.py and solutions/, as tests/conftest.py copies it)."""

    def __init__(self, root: Path):
        self.root = root
        root.mkdir(parents=True, exist_ok=True)
        shutil.copy2(REPO / "nbgrader_config.py", root / "nbgrader_config.py")
        shutil.copytree(REPO / "solutions", root / "solutions",
                        ignore=shutil.ignore_patterns(".ipynb_checkpoints", "__pycache__"))
        self.env = {**os.environ, "JUPYTER_CONFIG_DIR": str(root / ".jupyter-config"), "PYTHONDONTWRITEBYTECODE": "1",
                    "PATH": os.pathsep.join([str(Path(sys.executable).parent), os.environ.get("PATH", "")])}

    def nbgrader(self, *args: str) -> float:
        started = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "nbgrader", *args], cwd=self.root, env=self.env,
                              capture_output=True, text=True, timeout=3600)
        if proc.returncode not in (0, 1):  # 1: some hand-in did not grade; the others are still graded
            raise RuntimeError(f"nbgrader {' '.join(args)} exited with {proc.returncode}:\n{proc.stderr[-3000:]}")
        return time.perf_counter() - started

    def submit(self, student: str, lesson: str, nb) -> None:
        folder = self.root / "submitted" / student / lesson
        folder.mkdir(parents=True, exist_ok=True)
        nbformat.write(nb, folder / f"{lesson}.ipynb")

    def graded(self, lesson: str) -> dict[str, float]:
        from nbgrader.api import Gradebook

        with Gradebook(f"sqlite:///{self.root / 'gradebook.db'}") as gb:
            return {s.student.id: float(s.score) for s in gb.find_assignment(lesson).submissions}


def with_cells(nb, new: dict[str, str]):
    nb = nbformat.from_dict(json.loads(json.dumps(nb)))
    for cell in nb.cells:
        if cell.metadata.get("nbgrader", {}).get("grade_id") in new:
            cell.source = new[cell.metadata["nbgrader"]["grade_id"]]
    return nb


def grading(chosen: list[str], hand_ins: int, class_lesson: str | None, class_size: int, workdir: Path) -> dict:
    grader = Grader(workdir / "course")
    rows = []
    if set(chosen) == set(lessons()):  # one call makes every lesson's release (each call starts nbgrader: 2-3 s)
        grader.nbgrader("generate_assignment", "--force", "--CourseDirectory.assignment_id=*")
    else:
        for lesson in chosen:
            grader.nbgrader("generate_assignment", lesson, "--force")
    for lesson in chosen:
        for k in range(hand_ins):
            grader.submit(f"{lesson}-solved-{k}", lesson, source(lesson))
        seconds = grader.nbgrader("autograde", lesson)
        scores = grader.graded(lesson)
        rows.append({"lesson": lesson, "hand_ins": hand_ins, "seconds": seconds,
                     "seconds_per_hand_in": seconds / hand_ins, "graded": len(scores)})
    result = {"lessons": rows}
    if class_lesson:
        cls = Grader(workdir / "class")
        cls.nbgrader("generate_assignment", class_lesson, "--force")
        nb = source(class_lesson)
        exercises = [c.metadata["nbgrader"]["grade_id"] for c in nb.cells if c.cell_type == "code"
                     and c.metadata.get("nbgrader", {}).get("solution") and not c.metadata["nbgrader"].get("grade")]
        broken = {"loops": with_cells(nb, {exercises[-1]: LOOPS}), "crashes": with_cells(nb, {exercises[0]: CRASHES})}
        for k in range(class_size - len(broken)):
            cls.submit(f"student-{k:02d}", class_lesson, nb)
        for name, hand_in in broken.items():
            cls.submit(name, class_lesson, hand_in)
        seconds = cls.nbgrader("autograde", class_lesson)
        scores = cls.graded(class_lesson)
        full = max(scores.values())
        result["class"] = {"lesson": class_lesson, "hand_ins": class_size, "seconds": seconds,
                           "seconds_per_hand_in": seconds / class_size, "graded": len(scores),
                           "full_marks": sum(s == full for s in scores.values()),
                           "looping_score": scores.get("loops"), "crashing_score": scores.get("crashes"),
                           "max_score": full}
    return result


# ---- part 5: what students download and open -------------------------------------------------


def page_sizes(html: Path) -> dict[str, int]:
    """Bytes of each page with the local pictures and media it loads (not the shared CSS/JS)."""
    sizes = {}
    for page in sorted(html.rglob("*.html")):
        if "_static" in page.parts or "_sources" in page.parts or page.name in ("genindex.html", "search.html"):
            continue
        text = page.read_text(encoding="utf-8", errors="replace")
        total = page.stat().st_size
        for src in set(re.findall(r'<(?:img|video|source)[^>]+src="([^"#?]+)"', text)):
            target = (page.parent / src).resolve()
            if not src.startswith(("data:", "http")) and target.is_file():
                total += target.stat().st_size
        sizes[str(page.relative_to(html))] = total
    return sizes


def site_html(build: bool, workdir: Path) -> tuple[Path | None, str]:
    built = REPO / "jupyter_book" / "_build" / "html"
    if (built / "index.html").is_file():
        return built, "jupyter_book/_build/html"
    if not build:
        return None, "not built (jupyter-book build jupyter_book/)"
    # Build a copy, so a build in the working tree at the same time is not disturbed.
    root = workdir / "site"
    for name in ("jupyter_book", "notebooks"):
        shutil.copytree(REPO / name, root / name,
                        ignore=shutil.ignore_patterns("_build", "lessons", ".ipynb_checkpoints"))
    for name in ("README.md", "requirements.txt"):
        shutil.copy2(REPO / name, root / name)
    for package in ("helpers", "judge"):  # the lessons' checks start the judge from beside helpers/
        shutil.copytree(REPO / package, root / package, ignore=shutil.ignore_patterns("__pycache__"))
    subprocess.run([sys.executable, "-c", "from jupyter_book.cli.main import main; main()", "build",
                    str(root / "jupyter_book")], cwd=root, capture_output=True, text=True, timeout=900)
    html = root / "jupyter_book" / "_build" / "html"
    return (html, "built for this run") if (html / "index.html").is_file() else (None, "the build failed")


def install_sizes(venv: str | None) -> dict:
    text = (REPO / "README.md").read_text(encoding="utf-8")
    rows = re.findall(r"^\| (Students and teachers|Authors and CI) \|[^|]*\| (\d+) MB", text, re.M)
    found = {who: float(mb) for who, mb in rows}
    sizes = {"students (README, du -sh .venv)": found.get("Students and teachers"),
             "authors and CI (README, du -sh .venv)": found.get("Authors and CI")}
    if venv:
        total = sum(p.stat().st_size for p in Path(venv).rglob("*") if p.is_file() and not p.is_symlink())
        sizes[f"measured: {venv}"] = total / MB
    return sizes


def downloads(chosen: list[str], gifs: dict, build_site: bool, venv: str | None, workdir: Path) -> dict:
    release = {lesson: (REPO / "notebooks" / lesson / f"{lesson}.ipynb").stat().st_size / MB for lesson in chosen
               if (REPO / "notebooks" / lesson / f"{lesson}.ipynb").is_file()}
    html, where = site_html(build_site, workdir)
    pages = {name: size / MB for name, size in page_sizes(html).items()} if html else {}
    site_total = sum(p.stat().st_size for p in html.rglob("*") if p.is_file()) / MB if html else None
    gif_mb = {lesson: [s / MB for s in sizes] for lesson, sizes in gifs.items()}
    return {"release_notebooks_mb": release, "gifs_mb": gif_mb, "site": where, "pages_mb": pages,
            "site_mb": site_total, "install_mb": install_sizes(venv)}


# ---- the targets and the table -----------------------------------------------------------------


def targets(report: dict) -> list[dict]:
    out = []

    def check(name, value, target, higher_is_better):
        if value is None:
            return
        met = value >= target if higher_is_better else value <= target
        out.append({"target": name, "value": value, "limit": target, "at_least": higher_is_better, "met": bool(met)})

    for row in report["overhead"]["games"]:
        check(f"helpers.make / gymnasium.make, {row['game']}", row["make_ratio"], TARGETS["helpers.make"], True)
        check(f"run_episode / env.step loop, {row['game']}", row["run_episode_ratio"], TARGETS["loop"], True)
        check(f"train / env.step loop, {row['game']}", row["train_ratio"], TARGETS["loop"], True)
    for row in report["overhead"]["reference_agents"]:
        check(f"{row['lesson']} {row['agent']} / gymnasium loop", row["ratio"], TARGETS["reference agent loop"], True)
    check("all solution notebooks, seconds", report["notebooks"]["total_seconds"], TARGETS["course seconds"], False)
    grading_part = report.get("grading", {})
    for row in grading_part.get("lessons", []):
        check(f"autograde per hand-in, {row['lesson']}, s", row["seconds_per_hand_in"], TARGETS["hand-in seconds"],
              False)
    if "class" in grading_part:
        graded_class = grading_part["class"]
        check(f"class of {graded_class['hand_ins']}, s", graded_class["seconds"], TARGETS["class seconds"], False)
    gifs = [s for sizes in report["downloads"]["gifs_mb"].values() for s in sizes]
    check("largest GIF, MB", max(gifs) if gifs else None, TARGETS["gif MB"], False)
    pages = report["downloads"]["pages_mb"]
    check("largest site page, MB", max(pages.values()) if pages else None, TARGETS["page MB"], False)
    return out


def heading(report: dict) -> str:
    return (f"Course benchmark, {report['meta']['date']}, {report['meta']['machine']}"
            + (" (SMOKE: a few steps only)" if report["meta"]["smoke"] else ""))


def overhead_lines(o: dict) -> list[str]:
    """Part 1 of the table: the course's wrappers and loops against plain Gymnasium."""
    game_width = max([len(r["game"]) for r in o["games"]] + [4]) + 2
    lines = ["", f"1. Overhead: steps/s, medians of {o['repeats']} interleaved repeats; "
                 "ratios are medians of paired runs",
             f"{'game':{game_width}s}{'gymnasium':>11s}{'helpers':>10s}{'ratio':>7s}{'run_episode':>13s}{'ratio':>7s}"
             f"{'train':>9s}{'ratio':>7s}"]
    for r in o["games"]:
        s = r["steps_per_s"]
        lines.append(f"{r['game']:{game_width}s}{s['gymnasium.make']:11.0f}{s['helpers.make']:10.0f}"
                     f"{r['make_ratio']:7.2f}{s['run_episode']:13.0f}{r['run_episode_ratio']:7.2f}{s['train']:9.0f}"
                     f"{r['train_ratio']:7.2f}")
    lines.append("  (run_episode and train against an env.step loop on helpers.make; same actions in every column)")
    lines.append("  Reference agents through helpers against a bare gymnasium.make loop replaying the actions "
                 "they chose:")
    for r in o["reference_agents"]:
        s = r["steps_per_s"]
        lines.append(f"  {r['lesson']} {r['agent']} on {r['game']}: {s['reference agent']:.0f} steps/s, "
                     f"{r['ratio']:.2f} of a bare loop ({s['gymnasium loop']:.0f})")
    return lines


def table(report: dict) -> str:
    lines = [heading(report), *overhead_lines(report["overhead"])]
    le = report["learning"]
    named = [r for r in le["agents"] if "skipped" not in r]
    who = max([len(r["lesson"] + " " + r["agent"]) for r in named] + [len(b["player"]) for b in le["baselines"]]
              + [14]) + 2
    where = max([len(r["game"]) for r in named] + [len(b["game"]) for b in le["baselines"]] + [4]) + 2
    wide = max([len(lesson) for lesson in report["meta"]["lessons"]] + [3]) + 2  # a lesson's name in parts 3-5
    lines += ["", f"2. Learning: seeds {le['seeds']} (never used for tuning or grading); a learning agent: "
              f"{max([r.get('agent_seeds', 0) for r in le['agents']] + [0]) or AGENT_SEEDS} agents trained, "
              "each playing its share of the seeds; train s: median per agent",
              f"{'lesson / agent':{who}s}{'game':{where}s}{'mean':>8s}{'std':>7s}{'min':>7s}{'max':>7s}{'random':>8s}"
              f"{'threshold':>10s}{'games':>6s}{'train s':>8s}"]
    for r in le["agents"]:
        if "skipped" in r:
            lines.append(f"{r['lesson'] + ' ' + r.get('agent', ''):{who}s}skipped: {r['skipped']}")
            continue
        trained = (f"{round(r['training_games']):6d}{r['train_seconds_median']:8.2f}" if "training_games" in r
                   else f"{'-':>6s}{'-':>8s}")
        threshold = str(r["reward_threshold"] if r["reward_threshold"] is not None else "-")
        lines.append(f"{r['lesson'] + ' ' + r['agent']:{who}s}{r['game']:{where}s}{r['mean']:8.2f}{r['std']:7.2f}"
                     f"{r['min']:7.1f}{r['max']:7.1f}{r['random']['mean']:8.2f}{threshold:>10s}{trained}")
    for b in le["baselines"]:
        lines.append(f"{b['player']:{who}s}{b['game']:{where}s}{b['mean']:8.2f}{b['std']:7.2f}{b['min']:7.1f}{b['max']:7.1f}"
                     f"{'':8s}{str(b['reward_threshold'] if b['reward_threshold'] is not None else '-'):>10s}")
    for name, r in le["tictactoe"].items():
        lines.append(f"  tic-tac-toe, {name} (first player, {r['games']} games): "
                     f"wins {r['win']:.1%}, draws {r['draw']:.1%}, losses {r['loss']:.1%}, illegal {r['illegal']:.1%}")
    nb = report["notebooks"]
    lines += ["", "3. Solution notebooks, run top to bottom with nbclient"]
    lines += [f"  {r['lesson']:{wide}s}{r['seconds']:7.1f} s"
              + (f"  ({r['errors']} error outputs)" if r["errors"] else "")
              for r in nb["lessons"]]
    lines.append(f"  {'all':{wide}s}{nb['total_seconds']:7.1f} s")
    g = report.get("grading", {})
    lines += ["", "4. Grading, nbgrader autograde (wall time of one call / hand-ins in it)"]
    if "skipped" in g:
        lines.append(f"  skipped: {g['skipped']}")
    run = {r["lesson"]: r["seconds"] for r in nb["lessons"]}
    for r in g.get("lessons", []):
        against = f", {r['seconds_per_hand_in'] / run[r['lesson']]:.1f}x its nbclient run" if r["lesson"] in run else ""
        lines.append(f"  {r['lesson']:{wide}s}{r['seconds_per_hand_in']:7.1f} s per hand-in "
                     f"({r['hand_ins']} hand-in{'s' if r['hand_ins'] != 1 else ''}, {r['graded']} graded{against})")
    if "class" in g:
        c = g["class"]
        lines.append(f"  class of {c['hand_ins']} on {c['lesson']} (one looping, one crashing): {c['seconds']:.0f} s, "
                     f"{c['seconds_per_hand_in']:.1f} s per hand-in; {c['graded']} graded, "
                     f"{c['full_marks']} full marks "
                     f"({c['max_score']:g}), looping {c['looping_score']}, crashing {c['crashing_score']}")
    d = report["downloads"]
    lines += ["", "5. Downloads (MB)"]
    lines += [f"  release {lesson:{wide}s}{mb:7.3f}" for lesson, mb in d["release_notebooks_mb"].items()]
    for lesson, sizes in d["gifs_mb"].items():
        if sizes:
            lines.append(f"  GIFs in {lesson:{wide}s}{len(sizes):2d} GIFs, largest {max(sizes):.3f}, "
                         f"all {sum(sizes):.3f}")
    if d["pages_mb"]:
        big = max(d["pages_mb"], key=d["pages_mb"].get)
        lines.append(f"  site ({d['site']}): {len(d['pages_mb'])} pages, largest {big} {d['pages_mb'][big]:.3f}, "
                     f"whole site {d['site_mb']:.1f}")
    else:
        lines.append(f"  site: {d['site']}")
    lines += [f"  install, {who}: {mb:.0f}" for who, mb in d["install_mb"].items() if mb is not None]
    part_seconds = ", ".join(f"{k} {v:.0f}" for k, v in report["meta"]["part_seconds"].items())
    lines += ["", f"Wall time of each part (s): {part_seconds}; all {report['meta']['seconds']:.0f}"]
    lines += ["", "Targets"]
    lines += [f"  {'met ' if t['met'] else 'MISS'} {t['target']}: {t['value']:.3g} "
              f"(target {'>=' if t['at_least'] else '<='} {t['limit']:g})"
              for t in report["targets"]]
    return "\n".join(lines)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the figures as JSON instead of a table")
    parser.add_argument("--smoke", action="store_true", help="a few steps of each part, to prove it runs")
    parser.add_argument("--overhead-only", action="store_true",
                        help="part 1 alone: how fast helpers.make, run_episode and train play (a minute or two)")
    parser.add_argument("--skip-grading", action="store_true", help="leave out part 4 (nbgrader; the slow part)")
    parser.add_argument("--skip-site-build", action="store_true", help="measure the site only if already built")
    parser.add_argument("--repeats", type=int, default=7, help="interleaved repeats of each timing (default 7)")
    parser.add_argument("--hand-ins", type=int, default=1,
                        help="hand-ins graded per lesson, in one nbgrader call (default 1; its start-up is counted)")
    parser.add_argument("--class-lesson", default="03-cartpole-logic", help="the lesson the class of 30 hands in")
    parser.add_argument("--class-size", type=int, default=30)
    parser.add_argument("--venv", help="a fresh student venv to measure (default: the README's figures)")
    parser.add_argument("--workdir", help="where the temporary courses go (default: a new temp folder)")
    parser.add_argument("--table-from", metavar="JSON", help="print the table of figures saved with --json earlier")
    options = parser.parse_args(argv)
    if options.table_from:
        report = json.loads(Path(options.table_from).read_text(encoding="utf-8"))
        print(table(report))
        return report
    smoke = options.smoke
    all_lessons = lessons()
    workdir = Path(options.workdir or tempfile.mkdtemp(prefix="course-benchmark-"))
    workdir.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()

    # The smoke run grades while the rest runs (its timings mean nothing); the full run times each part alone.
    pool = ThreadPoolExecutor(max_workers=1)

    def grade():
        return grading(all_lessons[:1] if smoke else all_lessons, 1 if smoke else options.hand_ins,
                       None if smoke else options.class_lesson, options.class_size, workdir / "grading")

    grading_job = pool.submit(grade) if smoke and not (options.skip_grading or options.overhead_only) else None
    agents = reference_agents()
    report = {"meta": {"date": datetime.date.today().isoformat(),
                       "machine": f"{os.cpu_count()} cores, {platform.system()}, Python {platform.python_version()}",
                       "smoke": smoke, "lessons": all_lessons}}
    part_seconds = report["meta"]["part_seconds"] = {}
    mark = [time.perf_counter()]

    def done(part):  # wall time of each part, so the README can say what takes long
        part_seconds[part] = time.perf_counter() - mark[0]
        mark[0] = time.perf_counter()

    report["overhead"] = overhead(1 if smoke else options.repeats, 0.02 if smoke else 1.0, agents)
    done("overhead")
    if options.overhead_only:
        pool.shutdown()
        print(json.dumps(report, indent=1) if options.json
              else "\n".join([heading(report), *overhead_lines(report["overhead"])]))
        return report
    seeds = EVAL_SEEDS[:2] if smoke else EVAL_SEEDS
    report["learning"] = learning(agents, seeds, games_override=20 if smoke else None)
    done("learning")
    run_lessons = all_lessons[:1] if smoke else all_lessons
    report["notebooks"], gifs = notebooks(run_lessons, workdir / "notebooks")
    done("notebooks")
    if options.skip_grading:
        report["grading"] = {"skipped": "--skip-grading"}
    else:
        report["grading"] = grading_job.result() if grading_job else grade()
    pool.shutdown()
    done("grading")
    if smoke:  # one demo GIF, as the lessons make it, for the smoke run's figures
        env = helpers.make("CartPole-v1")
        gifs["demo: CartPole, leaning"] = [len(helpers.show_episode(env, lambda s: int(s[2] > 0), seed=0).gif)]
    report["downloads"] = downloads(all_lessons, gifs, not (smoke or options.skip_site_build), options.venv, workdir)
    done("downloads")
    report["targets"] = targets(report)
    report["meta"]["seconds"] = time.perf_counter() - started
    if not options.workdir:
        shutil.rmtree(workdir, ignore_errors=True)
    print(json.dumps(report, indent=1) if options.json else table(report))
    return report


if __name__ == "__main__":
    main()
