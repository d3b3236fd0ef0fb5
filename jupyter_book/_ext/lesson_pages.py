"""Sphinx extension: the book's lesson pages, made from the student release notebooks.

At the start of every build it finds each lesson in ``notebooks/`` (``NN-slug/NN-slug.ipynb``),
runs a copy of it top to bottom as a student who has not started would (exercise stubs raise
NotImplementedError, visible tests fail with CheckFailed), and writes the result into
``lessons/`` for myst-nb to render. On the way it makes the outputs fit a static page:

* error outputs are dropped: a page shows the stub a student gets, never a traceback;
* stderr is dropped, and progress bars keep only their final state (as Jupyter shows them);
* a written answer's empty cell says where the student writes;
* an interactive widget cannot work without a kernel, so it becomes a note that says so and
  points to running the lesson in JupyterLab (or to a launch link when ``_config.yml`` sets a
  repository URL and a Binder or JupyterHub address), followed by what the widget showed.

Only an exercise cell may raise (NotImplementedError) and only a visible test cell may fail
(CheckFailed). Any other error is a bug in the lesson: the build warns, so ``-W`` fails.

Runs are cached in ``_build/.lesson-cache``, keyed by the lesson folder, ``helpers/``, ``judge/``
(the checks' verdicts) and ``requirements.txt``, so a rebuild after editing a page of prose takes
seconds. A lesson page's download button gives the student notebook as it is in ``notebooks/``.

>>> collapse_carriage_returns("Training:  50%\\rTraining: 100%\\ndone\\n")
'Training: 100%\\ndone\\n'
"""

from __future__ import annotations

import asyncio
import hashlib
import html
import os
import re
import shutil
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from urllib.parse import quote, urlencode

import nbformat
from jupyter_client.manager import AsyncKernelManager
from nbclient import NotebookClient
from sphinx.application import Sphinx
from sphinx.errors import ExtensionError
from sphinx.util import logging

logger = logging.getLogger(__name__)

WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
WIDGET_STATE = "application/vnd.jupyter.widget-state+json"
# Markers that only the teacher's source notebooks (solutions/) contain.
SOLUTION_MARKERS = ("BEGIN SOLUTION", "END SOLUTION", "BEGIN HIDDEN TESTS", "END HIDDEN TESTS")
# What a page shows in place of a written answer's empty cell ("YOUR ANSWER HERE").
WRITTEN_ANSWER = (
    ":::{admonition} Your answer\n:class: tip lesson-written-answer\n"
    "In JupyterLab, double-click this cell and write your answer here, in your own words.\n:::"
)
# The errors a release notebook is allowed to show when run untouched, by kind of cell.
EXPECTED_ERRORS = {"exercise": {"NotImplementedError"}, "test": {"CheckFailed"}}


def find_lessons(notebooks: Path) -> list[Path]:
    """Every lesson notebook, in course order: ``<notebooks>/NN-slug/NN-slug.ipynb``."""
    found = [p for p in notebooks.glob("*/*.ipynb") if p.stem == p.parent.name and re.match(r"\d+-", p.stem)]
    return sorted(found, key=lambda p: (int(p.stem.split("-")[0]), p.stem))


def run_lesson(notebook: Path, timeout: int) -> nbformat.NotebookNode:
    """Run a copy of the lesson's folder in a temporary directory (files it writes are thrown away)."""
    nb = nbformat.read(notebook, as_version=4)
    with tempfile.TemporaryDirectory(prefix="lesson-") as tmp:
        work = Path(tmp) / notebook.parent.name
        shutil.copytree(notebook.parent, work, ignore=shutil.ignore_patterns(".ipynb_checkpoints"))
        # Local sockets (ipc) rather than TCP ports: nothing listens on the network, and the kernel
        # does not warn about unencrypted TCP.
        manager = AsyncKernelManager(
            kernel_name=nb.metadata.get("kernelspec", {}).get("name", "python3"),
            transport="ipc",
            ip=str(Path(tmp) / "kernel"),
        )
        client = NotebookClient(
            nb, km=manager, timeout=timeout, allow_errors=True, resources={"metadata": {"path": str(work)}}
        )
        asyncio.run(_execute(client, manager))  # one event loop per thread: lessons run side by side
    return nb


async def _execute(client: NotebookClient, manager: AsyncKernelManager) -> None:
    try:
        await client.async_execute()
    finally:  # nbclient leaves a kernel it was given running
        if manager.has_kernel:
            await manager.shutdown_kernel(now=True)


def cell_role(cell) -> str:
    """'exercise' (a stub students fill in), 'test' (a graded check), or 'demo'."""
    meta = cell.get("metadata", {}).get("nbgrader", {})
    if meta.get("solution"):
        return "exercise"
    if meta.get("grade"):
        return "test"
    return "demo"


def collapse_carriage_returns(text: str) -> str:
    """Keep what a notebook shows of text that redraws a line with ``\\r`` (progress bars)."""
    lines = []
    for line in text.split("\n"):
        parts = [p for p in line.split("\r") if p]
        lines.append(parts[-1] if parts else "")
    return "\n".join(lines)


def _merge_streams(outputs: list) -> list:
    merged: list = []
    for out in outputs:
        previous = merged[-1] if merged else None
        if (
            out.get("output_type") == "stream"
            and previous is not None
            and previous.get("output_type") == "stream"
            and previous.get("name") == out.get("name")
        ):
            previous["text"] += out["text"]
        else:
            merged.append(out)
    return merged


def _widget_models(state: dict, model_id: str, seen: set | None = None):
    """The widget and everything inside it, depth first, as (its state, its binary buffers by name)."""
    seen = set() if seen is None else seen
    if model_id in seen or model_id not in state:
        return
    seen.add(model_id)
    entry = state[model_id]
    inner = entry.get("state", entry)
    buffers = {".".join(map(str, b.get("path", []))): b.get("data", "") for b in entry.get("buffers", [])}
    yield inner, buffers
    for value in inner.values():
        refs = value if isinstance(value, list) else [value]
        for ref in refs:
            if isinstance(ref, str) and ref.startswith("IPY_MODEL_"):
                yield from _widget_models(state, ref[len("IPY_MODEL_"):], seen)


def _format_value(value) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (list, tuple)):
        return " to ".join(_format_value(v) for v in value)
    return str(value)


def widget_note(view: dict, state: dict, link: str, link_text: str) -> list:
    """What stands on the page in place of a widget: a note, then the widget's last outputs."""
    controls, shown = [], []
    for model, buffers in _widget_models(state, view.get("model_id", "")):
        if model.get("_model_name") == "OutputModel":
            shown.extend(nbformat.from_dict(o) for o in model.get("outputs", []))
        elif model.get("_model_name") == "ImageModel" and buffers.get("value"):  # a picture it drew
            mime = f"image/{model.get('format', 'png')}"
            shown.append(nbformat.v4.new_output("display_data", data={mime: buffers["value"]}))
        elif "value" in model and model.get("description"):
            controls.append(
                f"<strong>{html.escape(str(model['description']).rstrip(':'))}</strong> "
                f"({html.escape(_format_value(model['value']))})"
            )
    what = "controls" + (": " + ", ".join(controls) if controls else "")
    after = " Below is what it showed with its starting values." if shown else ""
    note = (
        '<div class="admonition note lesson-widget-note">'
        '<p class="admonition-title">Interactive: run this in JupyterLab</p>'
        f"<p>In JupyterLab this cell shows {what}. They need Python running behind them, "
        f'so they do not work on this page. <a href="{html.escape(link)}">{html.escape(link_text)}</a> '
        f"to try them.{after}</p></div>"
    )
    display = nbformat.v4.new_output("display_data", data={"text/html": note})
    return [display, *_clean_streams(shown)]


def _clean_streams(outputs: list) -> list:
    kept = []
    for out in _merge_streams(outputs):
        if out.get("output_type") == "stream":
            if out.get("name") == "stderr":
                continue
            out["text"] = collapse_carriage_returns(out["text"])
        if out.get("output_type") != "error":
            kept.append(out)
    return kept


def clean_for_page(nb, link: str, link_text: str) -> list[str]:
    """Make a run release notebook fit a static page, in place. Returns the lesson's problems."""
    widgets = nb.metadata.pop("widgets", {})  # else myst-nb loads widget scripts from the web
    state = widgets.get(WIDGET_STATE, {}).get("state", {})
    problems = []
    for number, cell in enumerate(nb.cells, start=1):
        if cell.cell_type == "markdown" and cell_role(cell) == "exercise":
            cell.source = WRITTEN_ANSWER
        if cell.cell_type != "code":
            continue
        role = cell_role(cell)
        outputs = []
        for out in _merge_streams(cell.get("outputs", [])):
            kind = out.get("output_type")
            if kind == "error":
                if out.get("ename") not in EXPECTED_ERRORS.get(role, set()):
                    problems.append(f"cell {number} ({role} cell) raised {out.get('ename')}: {out.get('evalue')}")
                continue
            if kind == "stream" and out.get("name") == "stderr":
                if role == "test":
                    problems.append(f"cell {number} (test cell) writes to stderr, which scores it 0 in nbgrader")
                continue
            if kind == "stream":
                out["text"] = collapse_carriage_returns(out["text"])
            if WIDGET_VIEW in out.get("data", {}):
                outputs.extend(widget_note(out["data"][WIDGET_VIEW], state, link, link_text))
                continue
            outputs.append(out)
        cell.outputs = outputs
    return problems


def launch_url(theme_options: dict, lesson: str) -> str | None:
    """A link that opens the lesson's student notebook in JupyterLab online, if the book has one.

    >>> launch_url({"repository_url": "https://github.com/ex/course",
    ...             "launch_buttons": {"binderhub_url": "https://mybinder.org"}}, "02-cartpole-random")
    'https://mybinder.org/v2/gh/ex/course/main?urlpath=lab/tree/notebooks/02-cartpole-random/02-cartpole-random.ipynb'
    """
    repo = (theme_options.get("repository_url") or "").rstrip("/")
    branch = theme_options.get("repository_branch") or "main"
    buttons = theme_options.get("launch_buttons") or {}
    path = f"notebooks/{lesson}/{lesson}.ipynb"
    binder, hub = buttons.get("binderhub_url"), buttons.get("jupyterhub_url")
    if not repo:
        return None
    if binder and repo.startswith("https://github.com/"):
        owner_repo = repo[len("https://github.com/"):]
        return f"{binder.rstrip('/')}/v2/gh/{owner_repo}/{branch}?urlpath=lab/tree/{path}"
    if hub:
        name = repo.rsplit("/", 1)[-1]
        query = urlencode({"repo": repo, "urlpath": f"lab/tree/{name}/{path}", "branch": branch}, quote_via=quote)
        return f"{hub.rstrip('/')}/hub/user-redirect/git-pull?{query}"
    return None


def _fingerprint(notebook: Path, repo: Path) -> str:
    """A hash of everything that changes what a lesson's run prints."""
    digest = hashlib.sha256()
    inputs = sorted(p for p in notebook.parent.rglob("*") if p.is_file() and ".ipynb_checkpoints" not in p.parts)
    inputs += sorted(p for folder in ("helpers", "judge") for p in (repo / folder).rglob("*.py"))
    inputs += [repo / "requirements.txt"]
    for path in inputs:
        if path.is_file():
            digest.update(str(path.relative_to(repo)).encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


def _write_if_changed(path: Path, data: bytes) -> None:
    if path.is_file() and path.read_bytes() == data:
        return  # leave the file's time alone, so Sphinx does not re-read the page
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def _check_no_solutions(notebook: Path) -> None:
    text = notebook.read_text(encoding="utf-8")
    for marker in SOLUTION_MARKERS:
        if marker in text:
            raise ExtensionError(
                f"{notebook} contains '{marker}': it looks like a teacher's source notebook. "
                "notebooks/ must hold only what `nbgrader generate_assignment` makes from solutions/."
            )


def build_lesson_pages(app: Sphinx, config) -> None:
    srcdir = Path(app.srcdir)
    notebooks = (srcdir / config.lesson_notebooks).resolve()
    pages = srcdir / config.lesson_pages
    lessons = find_lessons(notebooks)
    if not lessons:
        logger.warning(f"[lessons] no lesson notebooks found in {notebooks}", type="lessons", subtype="missing")
    runs = _run_lessons(lessons, srcdir / "_build" / ".lesson-cache", notebooks.parent, config)
    wanted = _write_pages(lessons, runs, pages, config)
    if pages.is_dir():  # lessons that were removed or renamed
        _remove_unwanted(pages, wanted)


def _run_lessons(lessons: list[Path], cache: Path, repo: Path, config) -> dict[str, Path]:
    """Run every lesson whose cached run is out of date; give each lesson's cached run."""
    cache.mkdir(parents=True, exist_ok=True)
    runs: dict[str, Path] = {}
    to_run = []
    for notebook in lessons:
        _check_no_solutions(notebook)
        cached = cache / f"{notebook.stem}.{_fingerprint(notebook, repo)}.ipynb"
        runs[notebook.stem] = cached
        if not cached.is_file():
            to_run.append((notebook, cached))

    def run_and_cache(item):
        notebook, cached = item
        logger.info(f"[lessons] running {notebook.stem}")
        nb = run_lesson(notebook, config.lesson_timeout)
        for old in cache.glob(f"{notebook.stem}.*.ipynb"):
            old.unlink(missing_ok=True)
        _write_if_changed(cached, nbformat.writes(nb).encode())

    with ThreadPoolExecutor(max_workers=max(1, config.lesson_jobs)) as pool:
        list(pool.map(run_and_cache, to_run))
    return runs


def _write_pages(lessons: list[Path], runs: dict[str, Path], pages: Path, config) -> set[Path]:
    """Write each lesson's page (and the files its prose links to); give the paths written."""
    depth = len(Path(config.lesson_pages).parts) + 1
    guide = "../" * depth + "student-guide.html#open-a-lesson-in-jupyterlab"
    wanted = set()
    for notebook in lessons:
        nb = nbformat.read(runs[notebook.stem], as_version=4)
        online = launch_url(config.html_theme_options, notebook.stem)
        link, text = (online, "Open the lesson online") if online else (guide, "Open the lesson in JupyterLab")
        for problem in clean_for_page(nb, link, text):
            logger.warning(f"[lessons] {notebook.stem}: {problem}", type="lessons", subtype="cell")
        target = pages / notebook.stem / notebook.name
        _write_if_changed(target, nbformat.writes(nb).encode())
        wanted.add(target)
        for extra in notebook.parent.rglob("*"):  # pictures or data a lesson's prose links to
            if extra.is_file() and extra != notebook and ".ipynb_checkpoints" not in extra.parts:
                copy_target = pages / notebook.stem / extra.relative_to(notebook.parent)
                _write_if_changed(copy_target, extra.read_bytes())
                wanted.add(copy_target)
    return wanted


def _remove_unwanted(pages: Path, wanted: set[Path]) -> None:
    """Delete the files no lesson wrote any more, and the folders that leaves empty."""
    for path in sorted(pages.rglob("*"), reverse=True):
        if path.is_file() and path not in wanted:
            path.unlink()
        elif path.is_dir() and not any(path.iterdir()):
            path.rmdir()


def fix_launch_buttons(app: Sphinx, pagename: str, templatename: str, context: dict, doctree) -> None:
    """Point the theme's launch buttons on a lesson page at the student notebook in the repository."""
    prefix = app.config.lesson_pages.strip("/") + "/"
    if not pagename.startswith(prefix):
        return
    book = (app.config.html_theme_options.get("path_to_docs") or "").strip("/")
    generated = f"{book}/{prefix}" if book else prefix
    lesson = pagename[len(prefix):].split("/")[0]
    for button in context.get("header_buttons", []):
        for item in [button, *button.get("items", [])]:
            url = item.get("url")
            if isinstance(url, str):
                for old in (generated, quote(generated, safe="")):
                    url = url.replace(old + lesson, "notebooks/" + lesson)
                item["url"] = url


def offer_student_notebooks(app: Sphinx, exception) -> None:
    """Make a lesson page's download button give the student notebook itself: what the build ran
    has outputs and page-only notes in it, and is not what a student should start from."""
    if exception is not None or app.builder.format != "html":
        return
    notebooks = (Path(app.srcdir) / app.config.lesson_notebooks).resolve()
    for notebook in find_lessons(notebooks):
        offered = Path(app.outdir) / "_sources" / app.config.lesson_pages / notebook.stem / notebook.name
        if offered.is_file():
            shutil.copyfile(notebook, offered)


def drop_repeated_scripts(app: Sphinx, pagename: str, templatename: str, context: dict, doctree) -> None:
    """Include each script once. Inline settings that extensions add after the builder starts
    (sphinx-thebe's, sphinx-togglebutton's) reach the page twice, and sphinx-thebe's repeated
    ``const`` is a script error in the console of every page."""
    seen, scripts = set(), []
    for script in context.get("script_files", []):
        # the same inline script may come once with filename None and once with ""
        key = (getattr(script, "filename", script) or "", repr(sorted(getattr(script, "attributes", {}).items())))
        if key not in seen:
            seen.add(key)
            scripts.append(script)
    context["script_files"] = scripts


def setup(app: Sphinx) -> dict:
    app.add_config_value("lesson_notebooks", "../notebooks", "env")
    app.add_config_value("lesson_pages", "lessons", "env")
    app.add_config_value("lesson_timeout", 300, "env")  # seconds one cell may run
    app.add_config_value("lesson_jobs", 2, "env")  # lessons run side by side
    app.connect("config-inited", build_lesson_pages)
    app.connect("html-page-context", fix_launch_buttons, priority=900)  # after the theme adds them
    app.connect("html-page-context", drop_repeated_scripts, priority=1000)
    app.connect("build-finished", offer_student_notebooks)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
