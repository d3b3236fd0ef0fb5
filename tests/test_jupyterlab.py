"""A lesson in a real JupyterLab, used the way a student uses it.

JupyterLab is started on 127.0.0.1 (a free port, a token, no browser, no network) on a temporary
copy of notebooks/, with its own empty settings. Headless Chromium opens each lesson and runs it
with Run > Run All Cells, untouched, as a student who has just opened it: Run All reaches the end
(every code cell gets an execution count, because exercise and test cells carry the
``raises-exception`` tag), an exercise cell that raises at top level shows its NotImplementedError,
every test cell reports a failure, and a failed check shows its message alone, with no traceback
frames. Demos, plots and sliders after an unfinished exercise still show.

Then, in the fewest lessons that together have an episode GIF (``show_episode``), a widget and a
test (later lessons first), the exercises are typed in (the answers from solutions/) and the
lesson runs again, to the end: every test passes, the episode GIF shows (decoded and animated),
and sliders show as real widgets, not as text such as "IntSlider(value=3)". A widget with a Train
button gets it pressed and must draw what it trained: the sliders are wired to real training.
Screenshots go to test-artifacts/jupyterlab/.
"""

from __future__ import annotations

import base64
import io
import json
import os
import re
import shutil
import subprocess
import sys
import time
import uuid
from pathlib import Path

import nbformat
import pytest
from PIL import Image

from browser_support import (ARTIFACTS, REPO, UNDECODED_IMAGES_JS, PageWatch, chromium, free_port,
                             require_browser, wait_for_jupyter)

NOTEBOOKS = REPO / "notebooks"
SOLUTIONS = REPO / "solutions"
SHOTS = ARTIFACTS / "jupyterlab"
RUN_SECONDS = 300  # the longest a lesson may take to run in JupyterLab
WIDGET_REPR = re.compile(r"\b(\w*Box|interactive|Tab|Accordion)\(children=|\b\w+Slider\(|\bOutput\(\)")
WIDGET_CODE = re.compile(r"ipywidgets|helpers\.widgets|helpers\.network|from helpers import widgets|\binteract\(")


def _code(notebook: Path) -> str:
    return "\n".join(c.source for c in nbformat.read(notebook, as_version=4).cells if c.cell_type == "code")


def _features(notebook: Path) -> set[str]:
    code = _code(notebook)
    found = set()
    if "show_episode(" in code:
        found.add("gif")
    if WIDGET_CODE.search(code):
        found.add("widget")
    if "Board(" in code:
        found.add("board")
    nb = nbformat.read(notebook, as_version=4)
    if any(c.metadata.get("nbgrader", {}).get("grade") and c.cell_type == "code" for c in nb.cells):
        found.add("test")
    return found


# Lessons whose widgets train the student's own agent and redraw what it learned: answered in full.
ANSWERED = ("05-cartpole-neural-network", "08-mountain-car-q-learning")


def choose_lessons() -> list[str]:
    """ANSWERED, then the fewest lessons that add a GIF, a widget or a test still missing (later first)."""
    lessons = sorted((p for p in NOTEBOOKS.glob("*/*.ipynb") if p.stem == p.parent.name), reverse=True)
    features = {p.stem: _features(p) for p in lessons if (SOLUTIONS / p.stem / p.name).is_file()}
    chosen = [name for name in ANSWERED if name in features]
    wanted = {"gif", "widget", "test"}.difference(*(features.pop(name) for name in chosen))
    while wanted:
        best = max(features, key=lambda name: len(features[name] & wanted), default=None)
        if best is None or not features[best] & wanted:
            break
        chosen.append(best)
        wanted -= features.pop(best)
    return sorted(chosen)


LESSONS = choose_lessons()
ALL_LESSONS = sorted(p.stem for p in NOTEBOOKS.glob("*/*.ipynb")
                     if p.stem == p.parent.name and (SOLUTIONS / p.stem / p.name).is_file())


# --- JupyterLab ---------------------------------------------------------------------------


class Lab:
    def __init__(self, url: str, token: str, root: Path):
        self.url, self.token, self.root = url, token, root

    def notebook_url(self, lesson: str) -> str:
        # A workspace of its own per lesson: no other lesson's tab (and its cells) in the page.
        return f"{self.url}lab/workspaces/{lesson}/tree/{lesson}/{lesson}.ipynb?token={self.token}"


def _write_settings(settings: Path) -> None:
    """JupyterLab's settings for the test: no news or update pop-ups (they would ask the web)."""
    notification = settings / "@jupyterlab" / "apputils-extension" / "notification.jupyterlab-settings"
    notification.parent.mkdir(parents=True, exist_ok=True)
    notification.write_text(json.dumps({"fetchNews": "false", "checkForUpdates": False}))


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    require_browser()
    base = tmp_path_factory.mktemp("jupyterlab")
    root = base / "course"
    shutil.copytree(NOTEBOOKS, root, ignore=shutil.ignore_patterns(".ipynb_checkpoints"))
    env = dict(os.environ)
    for name in ("JUPYTER_CONFIG_DIR", "JUPYTER_DATA_DIR", "JUPYTER_RUNTIME_DIR", "JUPYTERLAB_SETTINGS_DIR",
                 "JUPYTERLAB_WORKSPACES_DIR", "IPYTHONDIR"):  # fmt: skip
        env[name] = str(base / name.lower())
    _write_settings(Path(env["JUPYTERLAB_SETTINGS_DIR"]))
    token, port = uuid.uuid4().hex, free_port()
    command = [
        sys.executable, "-m", "jupyterlab", "--no-browser", "--ServerApp.ip=127.0.0.1", f"--ServerApp.port={port}",
        "--ServerApp.port_retries=0", f"--IdentityProvider.token={token}", f"--ServerApp.root_dir={root}",
        "--LabApp.news_url=None", "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
        "--LabApp.extension_manager=readonly",  # the default one searches PyPI
    ]  # fmt: skip
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        command.append("--allow-root")
    log = open(base / "jupyterlab.log", "w")
    server = subprocess.Popen(command, cwd=root, env=env, stdout=log, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}/"
    try:
        wait_for_jupyter(server, url, token, base / "jupyterlab.log")
        yield Lab(url, token, root)
    finally:
        server.terminate()
        try:
            server.wait(timeout=15)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()
        log.close()


@pytest.fixture(scope="module")
def browser():
    with chromium() as browser:
        yield browser


# --- driving a notebook -------------------------------------------------------------------

RUN_FINISHED_JS = """
() => {
  const indicator = document.querySelector('.jp-Notebook-ExecutionIndicator');
  const prompts = Array.from(document.querySelectorAll('.jp-Notebook .jp-CodeCell .jp-InputPrompt'));
  return indicator && indicator.dataset.status === 'idle'
    && !prompts.some(p => p.textContent.includes('*'));
}
"""
# pictures a widget shows that did not load (a picture hidden until there is something to draw is not one)
EMPTY_WIDGET_IMAGES_JS = """
() => Array.from(document.querySelectorAll('.jp-OutputArea-output .jupyter-widgets img'))
  .filter(img => getComputedStyle(img).display !== 'none' && img.offsetParent !== null)
  .filter(img => !(img.complete && img.naturalWidth > 0)).length
"""
# widget pictures that stick out past the right edge of their output area (cut off on the screen)
CUT_WIDGET_IMAGES_JS = """
() => Array.from(document.querySelectorAll('.jp-OutputArea-output .jupyter-widgets img'))
  .filter(img => img.offsetWidth > 0)
  .filter(img => img.getBoundingClientRect().right
                 > img.closest('.jp-OutputArea-output').getBoundingClientRect().right + 1)
  .map(img => Math.round(img.getBoundingClientRect().width) + ' px wide').join(', ')
"""
# widget boxes that scroll: a box smaller than what it holds shows scrollbars (the Board's squares did)
SCROLLING_WIDGET_BOXES_JS = """
() => Array.from(document.querySelectorAll('.jp-OutputArea-output .jupyter-widgets'))
  .filter(e => e.offsetWidth > 0 && getComputedStyle(e).overflow !== 'visible')
  .filter(e => e.scrollWidth > e.clientWidth + 1 || e.scrollHeight > e.clientHeight + 1)
  .map(e => e.scrollWidth + 'x' + e.scrollHeight + ' in ' + e.clientWidth + 'x' + e.clientHeight).join(', ')
"""
PROMPTS_JS = ("() => Array.from(document.querySelectorAll('.jp-Notebook .jp-CodeCell .jp-InputPrompt'))"
              ".map(p => p.textContent.trim())")
OUTPUTS_JS = """
() => Array.from(document.querySelectorAll('.jp-Notebook .jp-OutputArea-output')).map(o => ({
  mime: o.dataset.mimeType || '', text: o.textContent || ''}))
"""


CELLS_JS = """
() => Array.from(document.querySelectorAll('.jp-Notebook .jp-Cell')).map(c => ({
  code: c.classList.contains('jp-CodeCell'),
  prompt: c.classList.contains('jp-CodeCell') ? (c.querySelector('.jp-InputPrompt') || {}).textContent.trim() : '',
  outputs: Array.from(c.querySelectorAll('.jp-OutputArea-output')).map(o => ({
    mime: o.dataset.mimeType || '', text: o.textContent || ''}))
}))
"""
# What a traceback shows and a check's message alone must not: frames, source lines, arrows.
TRACEBACK_FRAME = re.compile(r"Traceback \(most recent call last\)|Cell In\[\d*\]|File \"|-{3,}>|\.py:\d+|"
                             r"^\s{2,}\d+ +\S", re.MULTILINE)  # (the last: a numbered source line)
TOP_LEVEL_RAISE = re.compile(r"^raise NotImplementedError", re.MULTILINE)


KERNEL_IDLE_JS = """
() => Array.from(document.querySelectorAll('.jp-StatusBar-TextItem')).some(e => /\\|\\s*Idle\\s*$/.test(e.textContent))
"""


def no_dialog(tab) -> None:
    dialog = tab.locator(".jp-Dialog")
    if dialog.count():
        pytest.fail("JupyterLab shows a dialog: " + dialog.first.text_content()[:500])


def open_notebook(tab, lab: Lab, lesson: str) -> None:
    tab.goto(lab.notebook_url(lesson))
    tab.wait_for_selector(".jp-Notebook .jp-Cell", timeout=90_000)
    # JupyterLab puts a notebook's cells on the page a few at a time, when the browser is idle (its
    # default windowing mode): on a busy machine the last ones come seconds later. The test finds
    # cells by their place on the page, so it waits for all of them.
    cells = len(nbformat.read(lab.root / lesson / f"{lesson}.ipynb", as_version=4).cells)
    tab.wait_for_function(f"() => document.querySelectorAll('.jp-Notebook .jp-Cell').length >= {cells}",
                          timeout=90_000)
    tab.wait_for_function(KERNEL_IDLE_JS, timeout=90_000)  # the kernel has started and connected
    no_dialog(tab)


def run_all(tab) -> list[str]:
    """Run > Run All Cells, as a student would; waits until the kernel is done. Returns the prompts."""
    no_dialog(tab)
    before = tab.evaluate(PROMPTS_JS)
    tab.locator(".lm-MenuBar-itemLabel", has_text=re.compile(r"^Run$")).click()
    tab.locator(".lm-Menu-itemLabel", has_text=re.compile(r"^Run All Cells$")).click()
    # Wait for the run to start (a prompt changes), then to finish and stay finished.
    tab.wait_for_function(f"() => JSON.stringify(({PROMPTS_JS})()) !== {json.dumps(json.dumps(before))}",
                          timeout=60_000)
    deadline = time.monotonic() + RUN_SECONDS
    while time.monotonic() < deadline:
        tab.wait_for_function(RUN_FINISHED_JS, timeout=RUN_SECONDS * 1000)
        tab.wait_for_timeout(1000)
        if tab.evaluate(RUN_FINISHED_JS):
            no_dialog(tab)
            return tab.evaluate(PROMPTS_JS)
    pytest.fail(f"the lesson was still running after {RUN_SECONDS} s")


def answer(tab, cell_index: int, code: str) -> None:
    """Replace a cell's code, as typing it would (without the editor's auto-indent)."""
    no_dialog(tab)
    editor = tab.locator(".jp-Notebook .jp-Cell").nth(cell_index).locator(".cm-content")
    editor.scroll_into_view_if_needed()
    editor.click()
    tab.keyboard.press("Control+A")
    tab.keyboard.insert_text(code)
    tab.keyboard.press("Escape")


def student_answers(lesson: str) -> dict[int, str]:
    """Cell index in the student notebook -> the answer code from the teacher's notebook."""
    release = nbformat.read(NOTEBOOKS / lesson / f"{lesson}.ipynb", as_version=4)
    source = nbformat.read(SOLUTIONS / lesson / f"{lesson}.ipynb", as_version=4)
    by_id = {c.metadata.get("nbgrader", {}).get("grade_id"): c for c in source.cells}
    answers = {}
    for index, cell in enumerate(release.cells):
        meta = cell.metadata.get("nbgrader", {})
        if cell.cell_type == "code" and meta.get("solution") and meta.get("grade_id") in by_id:
            lines = by_id[meta["grade_id"]].source.splitlines()
            answers[index] = "\n".join(line for line in lines
                                       if "BEGIN SOLUTION" not in line and "END SOLUTION" not in line)
    return answers


def run_cell(tab, index: int) -> None:
    """Click a cell and press Shift+Enter; waits until the kernel is done."""
    cell = tab.locator(".jp-Notebook .jp-Cell").nth(index)
    cell.scroll_into_view_if_needed()
    cell.locator(".cm-content").click()
    tab.keyboard.press("Shift+Enter")
    tab.wait_for_function(
        f"() => !document.querySelectorAll('.jp-Notebook .jp-Cell')[{index}]"
        ".querySelector('.jp-InputPrompt').textContent.includes('*')"
        f" && ({RUN_FINISHED_JS})()",
        timeout=RUN_SECONDS * 1000,
    )


def first_test_cell(lesson: str) -> int | None:
    """The index of the lesson's first visible test cell (graded, not an answer)."""
    release = nbformat.read(NOTEBOOKS / lesson / f"{lesson}.ipynb", as_version=4)
    for index, cell in enumerate(release.cells):
        meta = cell.metadata.get("nbgrader", {})
        if cell.cell_type == "code" and meta.get("grade") and not meta.get("solution"):
            return index
    return None


def screenshot(tab, locator, name: str) -> None:
    SHOTS.mkdir(parents=True, exist_ok=True)
    for _ in range(2):  # cells drawn as they come into view can move it: centre it again
        locator.evaluate("element => element.scrollIntoView({block: 'center'})")
        tab.wait_for_timeout(300)
    tab.screenshot(path=str(SHOTS / f"{name}.png"))


def _gif_frames(src: str) -> int:
    return Image.open(io.BytesIO(base64.b64decode(src.split(",", 1)[1]))).n_frames


# --- the tests ----------------------------------------------------------------------------


def test_lessons_to_answer_cover_a_gif_a_widget_and_a_test():
    assert LESSONS, "no lesson in notebooks/ has a solutions/ notebook to open"
    covered = set().union(*(_features(NOTEBOOKS / name / f"{name}.ipynb") for name in LESSONS))
    assert {"gif", "test"} <= covered, f"no lesson shows an episode GIF and has a test (opened: {LESSONS})"
    if "widget" not in covered:
        pytest.skip("no lesson uses ipywidgets yet, so no slider can be checked")


ERROR_MIME = "application/vnd.jupyter.stderr"  # how JupyterLab marks error outputs


GAME_OVER = ("You win", "wins.", "It's a draw")


def play_on_the_board(tab, name: str) -> None:
    """Play the lesson's first clickable board to the end by clicking, as a student would."""
    cells = nbformat.read(NOTEBOOKS / name / f"{name}.ipynb", as_version=4).cells
    against_random = [i for i, c in enumerate(cells) if c.cell_type == "code" and 'Board(opponent="random"' in c.source]
    if not against_random:
        return  # this lesson's boards play the student's own agent, which an untouched lesson lacks
    cell = tab.locator(".jp-Notebook .jp-Cell").nth(against_random[0])
    cell.scroll_into_view_if_needed()  # JupyterLab draws only the cells near the screen
    area = cell.locator(".jp-OutputArea-output", has=tab.locator("button[title^='square 0']")).first
    area.wait_for(timeout=15000)

    def said(before: str, timeout: float = 15) -> str:
        # The squares and the status line are separate widgets, redrawn one message at a time:
        # wait until the board has changed and then stayed the same for a moment.
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            text = area.inner_text()
            if text != before:
                time.sleep(0.4)
                settled = area.inner_text()
                if settled == text:
                    return text
                continue
            time.sleep(0.1)
        raise AssertionError(f"{name}: the board did not answer a click:\n{before[-400:]}")

    def square(i):  # a prefix match: a taken square's title goes on ("square 4 (taken)")
        return area.locator(f"button[title^='square {i}']")

    text = said("", 5) if not area.inner_text() else area.inner_text()
    square(4).click()
    text = said(text)
    assert "You played 4" in text or any(end in text for end in GAME_OVER), text
    if not any(end in text for end in GAME_OVER):
        square(4).click()  # taken now: refused, with what to do instead
        text = said(text)
        assert "Square 4 is taken already" in text, text
    for index in range(9):
        if any(end in text for end in GAME_OVER):
            break
        if "taken" in (square(index).get_attribute("title") or ""):
            continue  # a mark is on it already
        square(index).click()
        text = said(text)
    assert any(end in text for end in GAME_OVER) and "New game" in text, f"{name}: the game did not end:\n{text}"
    scrolling = tab.evaluate(SCROLLING_WIDGET_BOXES_JS)
    assert not scrolling, f"{name}: board squares show scrollbars ({scrolling})"
    screenshot(tab, area, f"{name}-1-untouched-board-game-played")
    area.locator("button", has_text="New game").click()
    text = said(text)
    marks = [square(i).inner_text().strip() for i in range(9)]
    taken = [i for i in range(9) if "taken" in (square(i).get_attribute("title") or "")]
    assert [m for i, m in enumerate(marks) if i not in taken] == [""] * (9 - len(taken)) and len(taken) <= 1, (
        f"{name}: after New game the squares still show the last game's marks: {marks}")
    screenshot(tab, area, f"{name}-2-untouched-board-new-game")


def untouched_run_problems(name: str, cells: list[dict]) -> list[str]:
    """What is wrong with an untouched lesson after Run All, cell by cell (see the module docstring)."""
    release = nbformat.read(NOTEBOOKS / name / f"{name}.ipynb", as_version=4).cells
    if len(cells) != len(release):
        return [f"JupyterLab shows {len(cells)} cells, the notebook has {len(release)}"]
    problems = []
    for index, (shown, cell) in enumerate(zip(cells, release)):
        if cell.cell_type != "code":
            continue
        meta = cell.metadata.get("nbgrader", {})
        where = f"cell {index} ({meta.get('grade_id') or cell.source.strip().splitlines()[0][:50]!r})"
        errors = [o["text"] for o in shown["outputs"] if o["mime"] == ERROR_MIME]
        if not re.fullmatch(r"\[\d+\]:", shown["prompt"]):
            problems.append(f"{where} did not run (prompt {shown['prompt']!r}): Run All stopped before it")
            continue
        if meta.get("solution"):
            if TOP_LEVEL_RAISE.search(cell.source) and not any("NotImplementedError" in e for e in errors):
                problems.append(f"{where}: the unfinished exercise is not reported in its cell")
        elif meta.get("grade"):
            if not errors:
                problems.append(f"{where}: the test passed or said nothing on an untouched lesson")
            for text in errors:
                if TRACEBACK_FRAME.search(text):
                    problems.append(f"{where}: the failed check shows traceback frames, not only its message:\n"
                                    f"{text[:700]}")
        elif errors:
            problems.append(f"{where}: a demo cell fails on an untouched lesson:\n{errors[0][:500]}")
    return problems


@pytest.mark.parametrize("name", ALL_LESSONS)
def test_lesson_in_jupyterlab(name, lab, browser):
    tab = browser.new_page(viewport={"width": 1400, "height": 1000})
    watch = PageWatch(tab)
    features = _features(NOTEBOOKS / name / f"{name}.ipynb")
    (SHOTS / f"{name}-failed.png").unlink(missing_ok=True)
    try:
        open_notebook(tab, lab, name)
        check_untouched_run(tab, name, features)
        if "board" in features:
            play_on_the_board(tab, name)
        if name in LESSONS:
            check_answered_run(tab, name, features)
        assert not watch.problems, f"{name}: " + "\n".join(watch.problems)
    except BaseException:
        SHOTS.mkdir(parents=True, exist_ok=True)
        tab.screenshot(path=str(SHOTS / f"{name}-failed.png"))  # what the page showed when it went wrong
        raise
    finally:
        tab.close()


def check_untouched_run(tab, name, features):
    """Untouched, Run All runs every cell: unfinished exercises and failed checks are reported
    in their cells, and the demos, plots and sliders after them still show."""
    run_all(tab)
    cells = tab.evaluate(CELLS_JS)
    first_test = first_test_cell(name)
    if first_test is not None:
        error = tab.locator(".jp-Notebook .jp-Cell").nth(first_test).locator(
            f".jp-OutputArea-output[data-mime-type='{ERROR_MIME}']")
        if error.count():
            screenshot(tab, error.first, f"{name}-1-untouched-first-test-fails")
    stub = next((i for i, c in enumerate(nbformat.read(NOTEBOOKS / name / f"{name}.ipynb", as_version=4).cells)
                 if c.cell_type == "code" and TOP_LEVEL_RAISE.search(c.source)), None)
    if stub is not None:
        screenshot(tab, tab.locator(".jp-Notebook .jp-Cell").nth(stub), f"{name}-1-untouched-exercise-reported")
    if "widget" in features:
        untouched_sliders = tab.locator(".jp-OutputArea-output .widget-slider")
        assert untouched_sliders.count() >= 1, f"{name}: untouched, Run All shows no slider"
        screenshot(tab, untouched_sliders.first, f"{name}-1-untouched-slider")
    problems = untouched_run_problems(name, cells)
    assert not problems, f"{name}, untouched, after Run All:\n" + "\n".join(problems)


def check_answered_run(tab, name, features):
    """The student writes the answers; now the whole lesson runs, top to bottom."""
    for index, code in student_answers(name).items():
        answer(tab, index, code)
    prompts = run_all(tab)
    assert all(re.fullmatch(r"\[\d+\]:", p) for p in prompts), f"{name}: not every cell ran: {prompts}"
    outputs = tab.evaluate(OUTPUTS_JS)
    problems = [o["text"][:600] for o in outputs if o["mime"] == "application/vnd.jupyter.stderr"]
    assert not problems, f"{name}: with the answers written, cells still fail or warn:\n" + "\n".join(problems)
    texts = " ".join(o["text"] for o in outputs)
    assert "✅" in texts, f"{name}: no test printed a ✅ line"
    repr_match = WIDGET_REPR.search(texts)
    assert not repr_match, f"{name}: a widget shows as text ({repr_match.group(0)}...), not as a widget"
    if "widget" in features:
        check_answered_widgets(tab, name)
    check_answered_pictures(tab, name, features)


def check_answered_widgets(tab, name):
    widgets = tab.locator(".jp-OutputArea-output .jupyter-widgets")  # drawn by ipywidgets in the page
    sliders = tab.locator(".jp-OutputArea-output .widget-slider")
    assert widgets.count() >= 1, f"{name}: no widget showed"
    assert sliders.count() >= 1, f"{name}: no slider showed among the widgets"
    screenshot(tab, sliders.last, f"{name}-3-sliders")
    assert tab.evaluate(EMPTY_WIDGET_IMAGES_JS) == 0, f"{name}: a widget shows an empty (broken) picture"
    train = tab.locator(".jp-OutputArea-output .jupyter-widgets button", has_text="Train")
    if train.count():
        press_train(tab, name, train)


def press_train(tab, name, train):
    """A widget with a Train button trains when it is pressed, and draws what it trained."""
    pictures = tab.locator(".jp-OutputArea-output .jupyter-widgets img")
    before = pictures.count() and tab.eval_on_selector_all(
        ".jp-OutputArea-output .jupyter-widgets img", "els => els.map(e => e.src).join()")
    train.last.scroll_into_view_if_needed()
    train.last.click()
    status = tab.locator(".jp-OutputArea-output .jupyter-widgets .widget-html", has_text="Trained")
    status.first.wait_for(timeout=RUN_SECONDS * 1000)
    tab.wait_for_function(RUN_FINISHED_JS, timeout=RUN_SECONDS * 1000)
    after = tab.eval_on_selector_all(".jp-OutputArea-output .jupyter-widgets img",
                                     "els => els.filter(e => e.offsetWidth > 0).map(e => e.src).join()")
    assert after != before, f"{name}: pressing Train changed no picture"
    assert tab.evaluate(EMPTY_WIDGET_IMAGES_JS) == 0, f"{name}: a picture did not load after training"
    cut = tab.evaluate(CUT_WIDGET_IMAGES_JS)
    assert not cut, f"{name}: a widget picture is cut off at the right edge ({cut})"
    screenshot(tab, status.first, f"{name}-4-widget-after-pressing-train")


def check_answered_pictures(tab, name, features):
    undecoded = tab.evaluate(UNDECODED_IMAGES_JS)
    assert not undecoded, f"{name}: pictures that did not load: {undecoded}"
    gifs = tab.locator(".jp-OutputArea-output img[src^='data:image/gif']")
    if "gif" in features:
        assert gifs.count() >= 1, f"{name}: no episode GIF showed"
        sources = tab.eval_on_selector_all(".jp-OutputArea-output img[src^='data:image/gif']",
                                           "els => els.map(e => e.src)")
        for src in sources:
            assert _gif_frames(src) > 1, f"{name}: an episode GIF is not animated"
        screenshot(tab, gifs.first, f"{name}-2-episode-gif")
