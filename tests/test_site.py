"""The course website (jupyter_book/) in a real browser.

The book is built once per test run (``jupyter-book build -W``), served on 127.0.0.1 and every
page is loaded in headless Chromium: it has its title and content, every picture on it decodes
(episode GIFs are animated), "next" leads to the next page, and nothing goes wrong in the
console. The built site is also searched for every line of the teachers' solutions, hidden
tests and model answers: none may be published.

Screenshots of every page go to test-artifacts/site/.
"""

from __future__ import annotations

import base64
import contextlib
import fcntl
import html
import io
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import pytest
import yaml
from PIL import Image

from browser_support import ARTIFACTS, REPO, UNDECODED_IMAGES_JS, PageWatch, chromium, serve_directory

BOOK = REPO / "jupyter_book"
NOTEBOOKS = REPO / "notebooks"
SOLUTIONS = REPO / "solutions"
sys.path.insert(0, str(BOOK / "_ext"))
import lesson_pages  # noqa: E402 (the book's own Sphinx extension)

BUILD_SECONDS_TARGET = 120


def book_pages() -> list[str]:
    """The book's pages in reading order, as docnames: what _toc.yml lists, lessons included."""
    toc = yaml.safe_load((BOOK / "_toc.yml").read_text())
    lessons = [f"lessons/{p.stem}/{p.stem}" for p in lesson_pages.find_lessons(NOTEBOOKS)]
    pages = [toc["root"]]

    def walk(entries):
        for entry in entries or []:
            if "file" in entry:
                pages.append(entry["file"])
            if "glob" in entry:
                pages.extend(d for d in lessons if re.fullmatch(entry["glob"].replace("*", "[^/]+"), d))
            walk(entry.get("chapters"))
            walk(entry.get("sections"))
            for part in entry.get("parts", []) or []:
                walk(part.get("chapters"))

    for part in toc.get("parts", []):
        walk(part.get("chapters"))
    walk(toc.get("chapters"))
    return pages


PAGES = book_pages()


# --- building the site --------------------------------------------------------------------


class Site:
    def __init__(self, root: Path):
        self.html = root / "_build" / "html"
        result = json.loads((root / "result.json").read_text())
        self.returncode, self.log, self.seconds = result["returncode"], result["log"], result["seconds"]


@contextlib.contextmanager
def _locked(path: Path):
    with open(path, "w") as handle:  # one build at a time, also across pytest-xdist workers
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


@pytest.fixture(scope="session")
def site(tmp_path_factory) -> Site:
    """The book, built once per test run into a temporary folder (warnings count as errors)."""
    shared = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        shared = shared.parent  # the workers of one run share their parent folder
    root = shared / "site"
    with _locked(shared / "site.lock"):
        if not (root / "result.json").is_file():
            root.mkdir(parents=True, exist_ok=True)
            command = [
                sys.executable, "-c", "from jupyter_book.cli.main import main; main()",
                "build", str(BOOK), "--path-output", str(root), "-W", "-n", "--keep-going",
            ]  # fmt: skip
            start = time.perf_counter()
            proc = subprocess.run(command, cwd=REPO, capture_output=True, text=True, timeout=900)
            seconds = time.perf_counter() - start
            log = proc.stdout[-20000:] + "\n" + proc.stderr[-20000:]
            result = {"returncode": proc.returncode, "log": log, "seconds": seconds}
            (root / "result.json").write_text(json.dumps(result))
    return Site(root)


@pytest.fixture(scope="module")
def browser():
    with chromium() as browser:
        yield browser


@pytest.fixture(scope="module")
def server(site):
    with serve_directory(site.html) as url:
        yield url


def test_book_builds_without_warnings(site):
    print(f"site build: {site.seconds:.1f} s")
    warnings = [line for line in site.log.splitlines() if "WARNING" in line or "ERROR" in line]
    assert site.returncode == 0 and not warnings, (
        f"`jupyter-book build -W jupyter_book/` failed (exit {site.returncode}):\n"
        + "\n".join(warnings or [site.log[-3000:]])
    )
    assert (site.html / "index.html").is_file()


def test_every_lesson_has_a_page_in_course_order(site):
    lessons = lesson_pages.find_lessons(NOTEBOOKS)
    assert lessons, "notebooks/ has no lessons (notebooks/NN-slug/NN-slug.ipynb)"
    for notebook in lessons:
        lesson_page = site.html / "lessons" / notebook.stem / f"{notebook.stem}.html"
        assert lesson_page.is_file(), f"no page for {notebook.stem}"
    numbers = [int(p.stem.split("-")[0]) for p in lessons]
    assert numbers == sorted(numbers)
    intro = (site.html / "intro.html").read_text()
    positions = [intro.find(f"lessons/{p.stem}/{p.stem}.html") for p in lessons]
    assert all(pos >= 0 for pos in positions), "the navigation does not list every lesson"
    assert positions == sorted(positions), "the navigation lists the lessons out of order"


# --- every page in the browser ------------------------------------------------------------


def _page_notebook(page: str):
    """The notebook a lesson page was made from (after the build cleaned it), or None."""
    path = BOOK / f"{page}.ipynb"
    return nbformat.read(path, as_version=4) if page.startswith("lessons/") and path.is_file() else None


def _headings(markdown: str) -> list[str]:
    found = []
    for line in markdown.splitlines():
        match = re.match(r"^(#{1,3})\s+(.+?)\s*#*\s*$", line)
        if match:
            text = re.sub(r"[*_`]", "", re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", match.group(2)))
            found.append((len(match.group(1)), text.strip()))
    return found


def _expected_title(page: str) -> str:
    nb = _page_notebook(page)
    if nb is not None:
        sources = "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
    else:
        sources = (BOOK / f"{page}.md").read_text()
    levels = _headings(sources)
    assert levels and levels[0][0] == 1, f"{page} does not start with a '# Title' heading"
    return levels[0][1]


def _gif_frames(src: str) -> int:
    return Image.open(io.BytesIO(base64.b64decode(src.split(",", 1)[1]))).n_frames


def _clean_text(text: str) -> str:
    # Sphinx prints quotes typographically ("board's" becomes "board’s"); compare them plain
    text = text.replace("\u2019", "'").replace("\u2018", "'").replace("\u201c", '"').replace("\u201d", '"')
    return re.sub(r"\s+", " ", text.replace("\u00b6", "").replace("#", "")).strip()


@pytest.mark.parametrize("page", PAGES)
def test_page_in_browser(page, site, server, browser):
    tab = browser.new_page(viewport={"width": 1280, "height": 900})
    watch = PageWatch(tab)
    try:
        tab.goto(server + page + ".html", wait_until="load")
        tab.wait_for_load_state("networkidle")

        title = _expected_title(page)
        h1 = _clean_text(tab.locator("article h1").first.inner_text())
        assert h1 == _clean_text(title), f"{page}: the page's heading is {h1!r}, expected {title!r}"
        shown = tab.title()
        assert _clean_text(title) in _clean_text(shown), f"{page}: the browser title {shown!r} lacks {title!r}"
        article = tab.locator("article")
        text = article.inner_text()
        assert len(text) > 400, f"{page}: the page has almost no content ({len(text)} characters)"

        nb = _page_notebook(page)
        if nb is not None:
            headings = {_clean_text(h) for h in tab.locator("article h2, article h3").all_inner_texts()}
            for level, heading in _headings("\n".join(c.source for c in nb.cells if c.cell_type == "markdown"))[1:]:
                assert _clean_text(heading) in headings, f"{page}: section {heading!r} is missing from the page"
            code_cells = sum(c.cell_type == "code" for c in nb.cells)
            assert tab.locator("article div.cell").count() == code_cells, f"{page}: not every code cell is on the page"
            gifs_in_lesson = sum(
                "data:image/gif" in o.get("data", {}).get("text/html", "")
                for c in nb.cells for o in c.get("outputs", [])
            )
            gif_sources = tab.eval_on_selector_all('article img[src^="data:image/gif"]', "els => els.map(e => e.src)")
            assert len(gif_sources) == gifs_in_lesson, (
                f"{page}: {gifs_in_lesson} episode GIFs in the lesson, {len(gif_sources)} on the page")
            for src in gif_sources:
                assert _gif_frames(src) > 1, f"{page}: an episode GIF is not animated"
            outputs = " ".join(tab.locator("article .cell_output").all_inner_texts())
            for bad in ("Traceback", "NotImplementedError", "CheckFailed"):
                assert bad not in outputs, f"{page}: an output shows {bad!r} (an error from a stub cell)"
            repr_match = re.search(r"\b(\w*Box|interactive|Tab|Accordion)\(children=|\b\w+Slider\(|\bOutput\(\)",
                                   outputs)
            assert not repr_match, f"{page}: a widget shows as text ({repr_match.group(0)}...) instead of a note"
            has_widget = any(lesson_pages.WIDGET_VIEW in str(o) for c in nb.cells for o in c.get("outputs", []))
            assert not has_widget, f"{page}: a widget output reached the page"
            widget_notes = sum("lesson-widget-note" in str(o) for c in nb.cells for o in c.get("outputs", []))
            assert tab.locator("article .lesson-widget-note").count() == widget_notes

        undecoded = tab.evaluate(UNDECODED_IMAGES_JS)
        assert not undecoded, f"{page}: pictures that did not load: {undecoded}"

        (ARTIFACTS / "site").mkdir(parents=True, exist_ok=True)
        tab.screenshot(path=str(ARTIFACTS / "site" / (page.replace("/", "__") + ".png")), full_page=True)

        following = PAGES.index(page) + 1
        if following < len(PAGES):
            tab.locator(".prev-next-area a.right-next").click()
            tab.wait_for_url(re.compile(re.escape(PAGES[following]) + r"\.html$"))
            tab.wait_for_load_state("load")
            next_heading = tab.locator("article h1").first.inner_text()
            assert _clean_text(next_heading) == _clean_text(_expected_title(PAGES[following]))
        else:
            assert tab.locator(".prev-next-area a.right-next").count() == 0

        assert not watch.problems, f"{page}: " + "\n".join(watch.problems)
    finally:
        tab.close()


def test_download_button_gives_the_student_notebook(site):
    """What a reader downloads from a lesson page is the student notebook, unchanged."""
    for notebook in lesson_pages.find_lessons(NOTEBOOKS):
        page = (site.html / "lessons" / notebook.stem / f"{notebook.stem}.html").read_text()
        link = f"../../_sources/lessons/{notebook.stem}/{notebook.name}"
        assert f'href="{link}"' in page, f"{notebook.stem}: the page has no download link to its notebook"
        offered = site.html / "_sources" / "lessons" / notebook.stem / notebook.name
        assert offered.read_bytes() == notebook.read_bytes(), (
            f"{notebook.stem}: the download is not the student notebook")


def test_lesson_pages_show_episode_gifs(site):
    """At least one lesson page shows a game, so the GIF checks above check something."""
    with_gifs = [p for p in PAGES
                 if p.startswith("lessons/") and "data:image/gif;base64," in (site.html / f"{p}.html").read_text()]
    assert with_gifs, "no lesson page shows an episode GIF"


def test_widget_note_says_to_run_the_lesson_in_jupyterlab(site):
    """Where a lesson shows a widget, its page says why it is missing and links to the student guide."""
    notes = [p for p in PAGES
             if p.startswith("lessons/") and "lesson-widget-note" in (site.html / f"{p}.html").read_text()]
    if not notes:
        pytest.skip("no lesson shows an interactive widget when run untouched")
    for page in notes:
        text = (site.html / f"{page}.html").read_text()
        assert "JupyterLab" in text and "student-guide.html#open-a-lesson-in-jupyterlab" in text
        assert (site.html / "student-guide.html").read_text().count('id="open-a-lesson-in-jupyterlab"') == 1


# --- nothing secret is published ----------------------------------------------------------

# Lines too common to give anything away.
TRIVIAL = re.compile(r"^(pass|return|break|continue|else:|try:|finally:|return (None|True|False)|[\[\](){},:;.]*)$")
BLOCKS = (("BEGIN SOLUTION", "END SOLUTION"), ("BEGIN HIDDEN TESTS", "END HIDDEN TESTS"))


def _normalise(line: str) -> str:
    return re.sub(r"\s+", " ", line).strip()


def _plain(text: str) -> str:
    """Markdown as a reader sees it: no list markers, ** or backticks, whitespace collapsed."""
    text = re.sub(r"(?m)^\s*([-*+]|\d+\.|#+|>)\s+", "", text)
    return _normalise(text.replace("**", "").replace("`", ""))


def _release_text() -> str:
    """All that students get anyway: a solution line found in it gives nothing away."""
    parts = []
    for path in sorted(NOTEBOOKS.glob("*/*.ipynb")):
        for cell in nbformat.read(path, as_version=4).cells:
            parts += [_normalise(cell.source), _plain(cell.source)]
    return "\n".join(parts)


def secret_lines(notebook) -> set[str]:
    """Lines of a teacher's notebook that students must not see: solution code, hidden tests,
    and the model answers of written questions."""
    secrets = set()
    for cell in notebook.cells:
        meta = cell.get("metadata", {}).get("nbgrader", {})
        if cell.cell_type == "markdown":
            if meta.get("solution"):
                secrets.update(_plain(line) for line in cell.source.splitlines())
            continue
        inside = False
        for line in cell.source.splitlines():
            marker = next((m for pair in BLOCKS for m in pair if m in line), None)
            if marker:
                inside = marker.startswith("BEGIN")
                continue
            if inside:
                secrets.add(_normalise(line))
    return {s for s in secrets if not TRIVIAL.match(s)}


def _site_texts(root: Path):
    """(path, text) for every text file of the site; HTML also as the text a reader sees."""
    for path in sorted(root.rglob("*")):
        if path.suffix not in {".html", ".js", ".txt", ".ipynb", ".json", ".md"} or "_static" in path.parts:
            continue  # _static holds the theme's scripts and styles, none of ours
        raw = path.read_text(encoding="utf-8", errors="replace")
        yield path, raw
        if path.suffix == ".html":  # highlighted code is split into <span>s: compare the visible text
            yield path, html.unescape(re.sub(r"<[^>]+>", "", raw))


def find_leaks(texts, secrets: set[str]) -> list[str]:
    leaks = []
    for path, text in texts:
        flat = _normalise(text)
        for secret in secrets:
            if secret in flat:
                leaks.append(f"{path}: {secret!r}")
    return leaks


def test_site_shows_no_solution_hidden_test_or_model_answer(site):
    teacher_notebooks = sorted(SOLUTIONS.glob("*/*.ipynb"))
    assert teacher_notebooks, "solutions/ has no notebooks"
    public = _release_text()
    secrets = set()
    for path in teacher_notebooks:
        found = secret_lines(nbformat.read(path, as_version=4))
        assert found, f"{path.name} has no solution or hidden-test lines to look for"
        secrets |= {line for line in found if line not in public and _plain(line) not in public}
    assert secrets, "every solution line is also in the student notebooks: nothing to look for"
    leaks = find_leaks(_site_texts(site.html), secrets)
    assert not leaks, "the website shows teachers' lines:\n" + "\n".join(sorted(set(leaks))[:40])


def test_leak_search_finds_a_planted_solution_line(tmp_path):
    """The search above would notice a solution that slipped onto a page, even when highlighted."""
    nb = nbformat.v4.new_notebook()
    nb.cells.append(nbformat.v4.new_code_cell(
        "def act(state):\n    ### BEGIN SOLUTION\n    return 1 if state[2] > 0 else 0\n    ### END SOLUTION"
    ))
    nb.cells.append(nbformat.v4.new_code_cell(
        "check(act)\n### BEGIN HIDDEN TESTS\ncheck(act, seeds=range(900, 920))\n### END HIDDEN TESTS"))
    written = nbformat.v4.new_markdown_cell("The pole falls **sooner** when pushed the wrong way.")
    written.metadata["nbgrader"] = {"solution": True, "grade": True}
    nb.cells.append(written)
    secrets = secret_lines(nb)
    assert secrets == {
        "return 1 if state[2] > 0 else 0",
        "check(act, seeds=range(900, 920))",
        "The pole falls sooner when pushed the wrong way.",
    }
    page = tmp_path / "page.html"
    page.write_text(
        '<pre><span class="k">return</span> <span class="mi">1</span> <span class="k">if</span> '
        "state[2] &gt; 0 <span>else</span> 0</pre>"
        "<p>The pole falls <strong>sooner</strong> when pushed the wrong way.</p>"
    )
    leaks = find_leaks(_site_texts(tmp_path), secrets)
    assert any("return 1 if state[2] > 0 else 0" in leak for leak in leaks)
    assert any("sooner" in leak for leak in leaks)
    assert not any("900" in leak for leak in leaks)
    assert secret_lines(nbformat.v4.new_notebook()) == set()
