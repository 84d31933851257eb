"""results/index.html: every table and figure of the report is in the page, and it loads in a real browser.

The static checks parse the page with the standard library; the browser check opens a copy of it (with a
small script appended that lists the tables and each image's ``complete`` / ``naturalWidth`` once the page has
loaded) in headless Chromium and reads the result from ``--dump-dom``. It is skipped, with the reason, where
no Chromium is installed (``.ci/run`` installs Debian's ``chromium`` when it can).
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

from bench.report import build_report
from tests.report import mujoco_fixture as fx
from tests.report.test_report import full_results

PROBE = """<script>window.addEventListener("load", function () {
  var out = {tables: [], images: []};
  document.querySelectorAll("table").forEach(function (t) { out.tables.push([t.id, t.rows.length]); });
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

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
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


def expected(root: Path) -> tuple[set[str], set[str]]:
    tables = {f"table-{p.stem}" for p in (root / "tables").glob("*.md") if p.stem != "report"}
    figures = {f"figures/{p.name}" for p in (root / "figures").glob("*.png")} | {"videos/victim_vs_adversary.gif"}
    return tables, figures


def test_page_has_every_table_figure_and_provenance(report: Path) -> None:
    page = Page()
    text = (report / "index.html").read_text()
    page.feed(text)
    tables, figures = expected(report)
    assert len(tables) >= 6 and len(figures) >= 5  # table1, robustness, k_sweep, table2, table3, robustness_mujoco
    assert tables <= set(page.tables) and "table-provenance" in page.tables
    assert set(page.images) == figures
    for link in page.links:  # every relative link resolves inside the results folder
        if not link.startswith("#"):
            assert (report / link).exists(), link
    assert f"runs/{fx.run_id('sp', 0)}/" in page.links
    assert "bench reproduce --suite mujoco --preset smoke" in text and "d" * 12 in text
    assert f"bench run --defense sp --game {fx.GAME} --seed 0 --preset smoke" in text
    assert "bench eval --game you_shall_not_pass --preset smoke" in text
    assert html.escape("W 45.0% [") in text  # the same formatted cells as the Markdown
    assert "<script" not in text  # static: nothing to run


def chromium() -> str | None:
    return next((shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome") if shutil.which(n)), None)


def test_page_loads_in_headless_chromium(report: Path) -> None:
    browser = chromium()
    if browser is None:
        pytest.skip("no chromium on PATH (apt-get install chromium); the static checks above still ran")
    probe = report / ".probe.html"
    probe.write_text((report / "index.html").read_text().replace("</body>", PROBE + "</body>"))
    out = subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--virtual-time-budget=10000",
                          "--dump-dom", probe.as_uri()], capture_output=True, text=True, timeout=120)
    found = re.search(r'<pre id="bench-probe">(.*?)</pre>', out.stdout, re.S)
    assert found, f"chromium did not run the page (rc {out.returncode}): {out.stderr[-500:]}"
    seen = json.loads(html.unescape(found.group(1)))
    tables, figures = expected(report)
    assert tables <= {t for t, _ in seen["tables"]}
    assert all(rows >= 1 for _, rows in seen["tables"])
    assert {src for src, _, _ in seen["images"]} == figures
    broken = [src for src, complete, width in seen["images"] if not complete or width < 100]
    assert not broken, f"images that did not load: {broken}"
