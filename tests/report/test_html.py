"""index.html and the family pages: every table and figure is on its family's page, figures first with a
reading, no empty section, and in a real browser every page fits a 1,400-px window.

The static checks parse the pages with the standard library; the browser check opens a copy of each (with a
small script appended that lists the tables, each image's ``complete`` / ``naturalWidth``, the page's scroll
width and every section's content once the page has loaded) in headless Chromium at 1,400 x 900 and reads the
result from ``--dump-dom``. It is skipped, naming Chromium, where no Chromium is installed (``.ci/run``
installs Debian's ``chromium`` when it can).
"""
from __future__ import annotations

import html
import json
import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import pytest

from bench.report.build import build_report
from tests.report import mujoco_fixture as fx
from tests.report.test_report import full_results

PROBE = """<script>window.addEventListener("load", function () {
  var out = {tables: [], images: []};
  document.querySelectorAll("table").forEach(function (t) {
    out.tables.push([t.id, t.rows.length, t.getBoundingClientRect().right]); });
  out.width = document.documentElement.scrollWidth;
  out.sections = [];
  document.querySelectorAll("section").forEach(function (s) {
    out.sections.push([s.id, s.querySelectorAll("tr").length + s.querySelectorAll("img, video, li").length]); });
  document.querySelectorAll("img").forEach(function (i) {
    out.images.push([i.getAttribute("src"), i.complete, i.naturalWidth]); });
  var pre = document.createElement("pre"); pre.id = "bench-probe"; pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});</script>"""


class Page(HTMLParser):
    """Table ids, image sources and link targets of a page."""

    def __init__(self) -> None:
        super().__init__()
        self.tables: list[str] = []
        self.images: list[str] = []
        self.links: list[str] = []
        self.order: list[str] = []  # "img" (figures only) / "table" in document order

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if tag == "table" or (tag == "img" and str(a.get("src")).startswith("figures/")):
            self.order.append(tag)
        if tag == "table":
            self.tables.append(str(a.get("id")))
        elif tag == "img":
            self.images.append(str(a.get("src")))
        elif tag == "a":
            self.links.append(str(a.get("href")))


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("html")
    full_results(root)  # the Euclidean tables and figures
    fx.mujoco_results(root)  # Table 2, Table 3, MuJoCo robustness, Figure 1
    (root / "videos").mkdir()
    from PIL import Image

    frames = [Image.new("RGB", (160, 120), (40 * i, 80, 160)) for i in range(3)]
    frames[0].save(root / "videos" / "victim_vs_adversary.gif", save_all=True, append_images=frames[1:])
    (root / "reproduce").mkdir()
    (root / "reproduce" / "mujoco-smoke.json").write_text(json.dumps(
        {"command": "bench reproduce --suite mujoco --preset smoke", "git_commit": "d" * 40, "wall_s": 42.0}))
    build_report(root)
    return root


PAGES = ("index.html", "euclidean.html", "mujoco.html")


def parse(path: Path) -> Page:
    page = Page()
    page.feed(path.read_text())
    return page


def expected(root: Path) -> tuple[set[str], set[str]]:
    tables = {f"table-{p.stem}" for p in (root / "tables").glob("*.md") if p.stem != "report"}
    figures = {f"figures/{p.name}" for p in (root / "figures").glob("*.png")} | {"videos/victim_vs_adversary.gif"}
    return tables, figures


def test_pages_hold_every_table_and_figure_figures_first(report: Path) -> None:
    pages = {name: parse(report / name) for name in PAGES}
    tables, figures = expected(report)
    assert len(tables) >= 7 and len(figures) >= 5  # table1 (2), robustness, k_sweep, table2, table3, MuJoCo robustness
    assert tables <= set(pages["euclidean.html"].tables) | set(pages["mujoco.html"].tables)
    assert "table-table2" in pages["mujoco.html"].tables and "table-table1" in pages["euclidean.html"].tables
    assert "table-provenance" in pages["index.html"].tables
    assert {"euclidean.html", "mujoco.html"} <= set(pages["index.html"].links)
    assert set(pages["euclidean.html"].images) | set(pages["mujoco.html"].images) == figures
    for name in ("euclidean.html", "mujoco.html"):
        order = pages[name].order
        assert order.index("table") > max(i for i, t in enumerate(order) if t == "img")  # figures first
        text = (report / name).read_text()
        assert text.count('class="reading"') == sum(1 for i in pages[name].images if i.startswith("figures/"))
        assert "(no data)" not in text
    for name, page in pages.items():  # every relative link resolves inside the results folder, anchors too
        for link in page.links:
            path, _, anchor = link.partition("#")
            if path:
                assert (report / path).exists(), (name, link)
            if path.endswith(".html") and anchor:
                assert f'id="{anchor}"' in (report / path).read_text(), (name, link)
    index = (report / "index.html").read_text()
    assert f"runs/{fx.run_id('sp', 0)}/" in pages["index.html"].links
    assert "bench reproduce --suite mujoco --preset smoke" in index and "d" * 12 in index
    assert f"bench run --defense sp --game {fx.GAME} --seed 0 --preset smoke" in index
    assert "bench eval --game you_shall_not_pass --preset smoke" in index
    assert html.escape("W 45.0% [") in (report / "mujoco.html").read_text()  # the Markdown's cells
    assert index.index('id="headline-euclidean"') < index.index('id="headline-mujoco"') < index.index(
        'id="families"') < index.index('id="provenance"')  # the answer first, provenance last
    headline = index[index.index('id="headline-mujoco"'):index.index('id="families"')]
    assert "some attackers reach the original opponent's rate" in html.unescape(headline)  # Figure 1's reading
    assert 'src="figures/figure1_you_shall_not_pass.png"' in headline
    assert all("<script" not in (report / n).read_text() for n in PAGES)  # static: nothing to run


def test_readings_are_computed_from_the_data(report: Path) -> None:
    """Figure 1's reading quotes the fixture's rates: mean finals from MM-FATROL's 2.5% to the zoo victim's
    70%, original opponents from MM-FATROL's 5% to the zoo's 25%, every attacker at 0% at step 0."""
    text = html.unescape((report / "mujoco.html").read_text())
    assert "Final attacker win rates 2.5%–70.0% against 5.0%–25.0% for the victims' original opponents and 0.0% at " \
           "step 0" in text
    assert "some attackers reach the original opponent's rate" in text


def test_the_index_shows_a_tables_verdicts_and_the_named_lead_figure(tmp_path: Path) -> None:
    """A page's verdict lines reach the index, linked to their table; the lead figure it names is the one shown."""
    import pandas as pd

    from bench.report.fmt import Table
    from bench.report.html import index_page
    from bench.report.page import Page as ReportPage

    table = Table("table2", "Table 2", pd.DataFrame({"a": [1]}), pd.DataFrame({"a": [1]}), "caption")
    figures = {"first": [tmp_path / "first.png"], "aggregate": [tmp_path / "aggregate.png"]}
    page = ReportPage("mujoco", (table,), figures, {"aggregate": "Aggregate"}, {"aggregate": "reads so"},
                      lead_figure="aggregate", verdicts={"table2": ("no defense is separated",)})
    index = index_page([page], pd.DataFrame(), "1 finished run.")
    headline = index[index.index('id="headline-mujoco"'):index.index('id="families"')]
    assert 'href="mujoco.html#table2">Table 2</a>: no defense is separated' in headline
    assert 'href="mujoco.html#aggregate">Aggregate</a>: reads so' in headline
    assert 'src="figures/aggregate.png"' in headline and "first.png" not in headline


def test_a_family_without_results_gets_no_page(tmp_path: Path) -> None:
    fx.mujoco_results(tmp_path)
    build_report(tmp_path)
    assert not (tmp_path / "euclidean.html").exists() and (tmp_path / "mujoco.html").is_file()
    assert "euclidean.html" not in parse(tmp_path / "index.html").links


def test_wide_views_are_split_with_their_key_columns() -> None:
    import pandas as pd

    from bench.report.html import split_view

    view = pd.DataFrame([{"Game": "g", "Method": "m", **{f"c{i}": i for i in range(20)}}])
    parts = split_view(view, limit=8)
    assert len(parts) == 4 and all(list(p.columns[:2]) == ["Game", "Method"] and len(p.columns) <= 8 for p in parts)
    assert sorted(c for p in parts for c in p.columns[2:]) == sorted(f"c{i}" for i in range(20))


def chromium() -> str | None:
    return next((shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome") if shutil.which(n)), None)


def test_pages_fit_a_1400px_window_in_headless_chromium(report: Path) -> None:
    browser = chromium()
    if browser is None:
        pytest.skip("Chromium is not installed (apt-get install chromium); the static checks above still ran")
    tables, figures = expected(report)
    seen_tables, seen_images = set(), set()
    for name in PAGES:
        probe = report / f".probe-{name}"
        probe.write_text((report / name).read_text().replace("</body>", PROBE + "</body>"))
        out = subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--window-size=1400,900",
                              "--virtual-time-budget=10000", "--dump-dom", probe.as_uri()],
                             capture_output=True, text=True, timeout=120)
        found = re.search(r'<pre id="bench-probe">(.*?)</pre>', out.stdout, re.S)
        assert found, f"chromium did not run {name} (rc {out.returncode}): {out.stderr[-500:]}"
        seen = json.loads(html.unescape(found.group(1)))
        assert seen["width"] <= 1400, (name, seen["width"])
        wide = [(t, right) for t, _, right in seen["tables"] if right > 1400]
        assert not wide, f"{name}: tables past a 1,400-px window: {wide}"
        assert all(rows >= 2 for _, rows, _ in seen["tables"]), name
        empty = [s for s, content in seen["sections"] if content == 0]
        assert not empty, f"{name}: empty sections {empty}"
        broken = [src for src, complete, width in seen["images"] if not complete or width < 100]
        assert not broken, f"{name}: images that did not load: {broken}"
        seen_tables |= {t for t, _, _ in seen["tables"]}
        seen_images |= {src for src, _, _ in seen["images"]}
    assert tables <= seen_tables and seen_images == figures
