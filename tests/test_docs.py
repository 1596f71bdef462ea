"""The documentation site: its layout page matches the tree, and the built site works in a real browser.

The layout test's reference is the source tree itself. The browser test opens
the built site (``docs/_build/html``, built by ``.ci/run`` before the tests, or
built here into a temporary folder) in headless Chromium through Selenium and
checks what a reader meets: every page loads, every image resolves (its
``naturalWidth`` > 0 once loaded), and the search page finds the paper's terms.
Skipped, with the reason, where Chromium, its driver or Selenium is missing.
"""

from __future__ import annotations

import functools
import http.server
import re
import shutil
import subprocess
import sys
import threading
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "ringbuckle"
LAYOUT = ROOT / "docs" / "layout.md"


def _modules(layer: str) -> set[str]:
    """The layer's modules; a subpackage's as ``sub/module`` (the layout page lists them so)."""
    mods = {p.stem for p in (PACKAGE / layer).glob("*.py") if p.stem not in ("__init__", "__main__")}
    for sub in (PACKAGE / layer).iterdir():
        if sub.is_dir() and (sub / "__init__.py").is_file():
            mods |= {f"{sub.name}/{p.stem}" for p in sub.glob("*.py") if p.stem != "__init__"}
    return mods


def test_layout_page_lists_every_module_of_every_layer():
    rows = re.findall(r"^\| `(\w+)/` \| ([^|]+) \|", LAYOUT.read_text(), flags=re.MULTILINE)
    listed = {layer: set(re.findall(r"`(\w+(?:/\w+)?)`", mods)) for layer, mods in rows}
    layers = {p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").is_file()}
    assert set(listed) == layers, f"layers in docs/layout.md {sorted(listed)} vs the tree {sorted(layers)}"
    for layer in sorted(layers):
        assert listed[layer] == _modules(layer), (
            f"docs/layout.md, {layer}/: missing {sorted(_modules(layer) - listed[layer])}, "
            f"gone {sorted(listed[layer] - _modules(layer))}")


def test_layout_page_names_every_top_level_module():
    text = LAYOUT.read_text()
    top = {p.stem for p in PACKAGE.glob("*.py") if p.stem not in ("__init__", "__main__")}
    missing = [m for m in sorted(top) if f"`{m}`" not in text]
    assert not missing, f"docs/layout.md does not name {missing}"


def test_what_differs_has_one_section_per_figure():
    """Every figure of the build says what differs from the paper, and no section names a figure that is gone.

    The reference is the pipeline's figure catalog (``pipeline.FIGURES``), not the page itself.
    """
    from ringbuckle import pipeline

    sections = re.findall(r"^## (\S+)\s*$", (ROOT / "docs" / "what_differs.md").read_text(), flags=re.MULTILINE)
    assert len(sections) == len(set(sections)), f"a figure has two sections: {sorted(sections)}"
    assert set(sections) == set(pipeline.FIGURES), (
        f"missing {sorted(set(pipeline.FIGURES) - set(sections))}, stale {sorted(set(sections) - set(pipeline.FIGURES))}")


def test_every_figure_has_a_report_caption():
    """``snakemake --report`` captions each figure from ``workflow/report/<stem>.rst`` (workflow/rules/common.smk)."""
    from ringbuckle import pipeline

    missing = [s for s in pipeline.FIGURES if not (ROOT / "workflow" / "report" / f"{s}.rst").is_file()]
    assert not missing, f"no caption in workflow/report/ for {missing}"


# -- the built site in a browser ---------------------------------------------------------------

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
CHROMEDRIVER = shutil.which("chromedriver")
try:
    import selenium  # noqa: F401
    HAVE_SELENIUM = True
except ImportError:
    HAVE_SELENIUM = False

PAGES = ["index.html", "replication.html", "_generated/figures.html", "_generated/reference.html",
         "what_differs.html", "user/cli.html", "user/api.html", "user/reproducibility.html", "studies.html", "paper_notes.html",
         "solver.html", "layout.html"]


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    built = ROOT / "docs" / "_build" / "html"
    if not (built / "index.html").is_file():
        built = tmp_path_factory.mktemp("site")
        subprocess.run([sys.executable, "-m", "sphinx", "-b", "html", "-q", "-W", str(ROOT / "docs"), str(built)],
                       check=True, timeout=900)
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(built))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{server.server_address[1]}/"
    server.shutdown()


@pytest.fixture(scope="module")
def browser():
    if not (CHROMIUM and CHROMEDRIVER and HAVE_SELENIUM):
        pytest.skip("no headless browser here (needs chromium, chromedriver and selenium: "
                    "apt-get install chromium chromium-driver; pip install selenium)")
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--disable-dev-shm-usage"):
        opts.add_argument(flag)
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    driver.set_page_load_timeout(60)
    yield driver
    driver.quit()


@pytest.mark.parametrize("page", PAGES)
def test_page_loads_and_every_image_resolves(site, browser, page):
    browser.get(site + page)
    assert "404" not in browser.title and browser.title.strip(), f"{page}: title {browser.title!r}"
    assert browser.find_elements("css selector", "main h1"), f"{page}: no heading in the main column"
    broken = browser.execute_script(
        "return Array.from(document.images).filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src);")
    assert not broken, f"{page}: images that do not load: {broken}"


def test_figures_page_shows_every_figure(site, browser):
    from ringbuckle import pipeline

    browser.get(site + "_generated/figures.html")
    sources = browser.execute_script("return Array.from(document.images).map(i => i.src);")
    for stem in pipeline.FIGURES:
        assert any(stem in s for s in sources), f"figure {stem} is not on the figures page"


def test_search_finds_the_paper_terms(site, browser):
    from selenium.webdriver.support.ui import WebDriverWait

    browser.get(site + "search.html?q=buckling")
    WebDriverWait(browser, 60).until(
        lambda d: d.find_elements("css selector", "#search-results li")
        or "did not match" in d.find_element("css selector", "#search-results").text)
    hits = browser.find_elements("css selector", "#search-results li")
    assert len(hits) >= 3, f"search for 'buckling' found {len(hits)} pages"
