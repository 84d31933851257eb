"""``index.html`` and one page per game family: the report as a person reads it (no server, no script).

The index answers first: each family's lead figure with every figure's reading and every table's verdict lines,
linked to where they sit; then the family pages (``euclidean.html``, ``mujoco.html``; only families with results)
with their sections; the provenance of every result last (the command that makes it again, its commit, its wall
seconds), because it is for the reader who checks, not the one who asks. A family page is
drawn from the ``Page`` its render step returns: its figures first, each with a one-line reading computed from
the data, then its tables, built from the same ``Table`` objects as the Markdown and LaTeX files. Sections
without data are left out. Tables stay within a 1,400-px window: a view with more than ``MAX_COLUMNS`` columns
is split into parts that repeat its key columns, and cells wrap; every column is in the table's CSV. Every link
is relative, so the results folder can be copied or served anywhere.
"""
from __future__ import annotations

import datetime as dt
import html
import math
from pathlib import Path
from typing import Any, Iterable

import pandas as pd

from bench.core.families import FAMILIES
from bench.report.files import write_text
from bench.report.fmt import Table
from bench.report.page import Page

WIDTH_PX = 1400
MAX_COLUMNS = 10
KEY_COLUMNS = ("Game", "K", "Method", "Defense", "Line", "Basis", "Preset", "Victim seat", "Attack", "Adversary")
"""Columns that identify a line; each part of a split table repeats them."""
STYLE = """
body { font-family: system-ui, sans-serif; margin: 2rem auto; max-width: 1360px; padding: 0 1rem; color: #222; }
table { border-collapse: collapse; font-size: 0.82rem; margin: 0.5rem 0 1rem; max-width: 100%; }
th, td { border: 1px solid #ccc; padding: 0.2rem 0.45rem; text-align: left; vertical-align: top;
         overflow-wrap: anywhere; }
th { background: #f1f1f1; }
.note { font-size: 0.82rem; color: #444; max-width: 1100px; }
img { max-width: 100%; border: 1px solid #ddd; }
code { font-size: 0.8rem; }
"""


def esc(value: Any) -> str:
    return html.escape(str(value), quote=True)


def split_view(view: pd.DataFrame, limit: int = MAX_COLUMNS) -> list[pd.DataFrame]:
    """A view of at most ``limit`` columns, or parts that each repeat the key columns and carry the rest."""
    if len(view.columns) <= limit:
        return [view]
    keys = [c for c in view.columns if c in KEY_COLUMNS] or [view.columns[0]]
    rest = [c for c in view.columns if c not in keys]
    step = max(1, limit - len(keys))
    return [view[keys + rest[i:i + step]] for i in range(0, len(rest), step)]


def table_html(table: Table) -> str:
    """A table's section: title, caption, the formatted view (escaped, split where wide), notes, file links."""
    parts = split_view(table.view)
    body = "".join(part.to_html(index=False, escape=True, border=0, na_rep="—",
                                table_id=f"table-{table.stem}" + (f"-{i + 1}" if i else ""))
                   for i, part in enumerate(parts))
    notes = "".join(f'<p class="note">{esc(n)}</p>' for n in table.notes)
    files = ", ".join(f'<a href="tables/{table.stem}.{ext}">{ext}</a>' for ext in ("csv", "md", "tex"))
    if not table.seeds.empty:
        files += f', <a href="tables/{table.stem}_seeds.csv">per-seed values (csv)</a>'
    return (f'<section id="{esc(table.stem)}"><h2>{esc(table.title)}</h2><p class="note">{esc(table.caption)}</p>'
            f"{body}{notes}<p class=\"note\">Files: {files}</p></section>")


def figure_html(stem: str, title: str, paths: list[Path], reading: str = "") -> str:
    """A figure's section: title, its one-line reading, the PNG, links to every format."""
    png = next((p for p in paths if p.suffix == ".png"), paths[0])
    others = ", ".join(f'<a href="figures/{esc(p.name)}">{esc(p.suffix[1:].upper())}</a>' for p in paths)
    lead = f'<p class="reading"><strong>{esc(reading)}</strong></p>' if reading else ""
    return (f'<section id="{esc(stem)}"><h2>{esc(title)}</h2>{lead}<figure><img src="figures/{esc(png.name)}" '
            f'alt="{esc(title)}"><figcaption class="note">{others}</figcaption></figure></section>')


def _seconds(value: Any) -> str:
    try:
        value = float(value)
    except (TypeError, ValueError):
        return "—"
    return "—" if math.isnan(value) else f"{value:,.1f}"


def provenance_html(prov: pd.DataFrame) -> str:
    """What made each result: one line per reproduction, run, attack and cross-play, with its folder."""
    if prov is None or prov.empty:
        return ""  # a section without data is left out
    lines = []
    for r in prov.to_dict("records"):
        dirty = " (uncommitted changes)" if r.get("git_dirty") is True else ""
        commit = str(r.get("git_commit") or "unknown")
        lines.append(f"<tr><td>{esc(r['kind'])}</td><td>{esc(r['what'])}</td><td><code>{esc(r['command'])}</code></td>"
                     f"<td><code>{esc(commit[:12] if len(commit) == 40 else commit)}</code>{esc(dirty)}</td>"
                     f"<td>{_seconds(r.get('wall_s'))}</td><td><a href=\"{esc(r['link'])}\">{esc(r['link'])}</a></td></tr>")
    head = "<tr><th>kind</th><th>what</th><th>command</th><th>commit</th><th>wall s</th><th>folder</th></tr>"
    return (f'<section id="provenance"><h2>Provenance</h2><p class="note">The command that makes each result '
            f"again, the commit of the code that made it, and its wall seconds (runs: meta.json's start to end; "
            f"cross-play: the sum of its pairings' play time).</p><table id=\"table-provenance\">{head}"
            f"{''.join(lines)}</table></section>")


def videos_html(videos: Iterable[str]) -> str:
    """The ``bench render`` videos: GIFs shown, MP4s as players; empty where none were made."""
    items = [f'<figure><img src="{esc(v)}" alt="{esc(v)}"><figcaption class="note">{esc(v)}</figcaption></figure>'
             if v.endswith(".gif") else f'<figure><video src="{esc(v)}" controls></video><figcaption class="note">'
             f"{esc(v)}</figcaption></figure>" for v in videos]
    return f'<section id="videos"><h2>Videos (bench render)</h2>{"".join(items)}</section>' if items else ""


def _document(title: str, body: str) -> str:
    return (f"<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>{esc(title)}</title>"
            f"<style>{STYLE}</style></head><body>{body}</body></html>\n")


def family_page(page: Page) -> str:
    """One family's page: figures first (each with its reading), then its tables, then its videos."""
    title = FAMILIES[page.family].title
    figs = "".join(figure_html(s, page.titles.get(s, s), p, page.readings.get(s, "")) for s, p in page.figures.items())
    toc = "".join(f'<li><a href="#{esc(s)}">{esc(page.titles.get(s, s))}</a></li>' for s in page.figures)
    toc += "".join(f'<li><a href="#{esc(t.stem)}">{esc(t.title)}</a></li>' for t in page.tables)
    body = (f'<p><a href="index.html">Report index</a></p><h1>{esc(title)}</h1>'
            f'<nav><ul>{toc}</ul></nav>'
            f"{figs}{''.join(table_html(t) for t in page.tables)}{videos_html(page.videos)}")
    return _document(f"advrobust-bench: {title}", body)


def _lead_figure(page: Page) -> str:
    """The stem of the figure the index shows for a family: the one it names, else its first; "" if none."""
    return page.lead_figure if page.lead_figure in page.figures else next(iter(page.figures), "")


def headline_html(page: Page) -> str:
    """A family's answer in one short block: its lead figure, then each figure's reading and each table's
    verdict lines, every line linked to its section on the family page."""
    href = f"{page.family}.html"
    stem = _lead_figure(page)
    lines = [f'<li><a href="{href}#{esc(s)}">{esc(page.titles.get(s, s))}</a>: {esc(r)}</li>'
             for s, r in page.readings.items() if s in page.figures and r]
    lines += [f'<li><a href="{href}#{esc(t.stem)}">{esc(t.title)}</a>: {esc(v)}</li>'
              for t in page.tables for v in page.verdicts.get(t.stem, ())]
    figure = ""
    if stem:
        png = next((p for p in page.figures[stem] if p.suffix == ".png"), page.figures[stem][0])
        figure = (f'<figure><a href="{href}#{esc(stem)}"><img src="figures/{esc(png.name)}" '
                  f'alt="{esc(page.titles.get(stem, stem))}"></a></figure>')
    items = f"<ul>{''.join(lines)}</ul>" if lines else ""
    return (f'<section id="headline-{esc(page.family)}"><h2>{esc(FAMILIES[page.family].title)}</h2>{figure}{items}'
            f"</section>") if figure or items else ""


def families_html(pages: list[Page]) -> str:
    """The family pages, each with the titles of its figures and tables as links into it."""
    items = []
    for page in pages:
        href = f"{page.family}.html"
        parts = [(s, page.titles.get(s, s)) for s in page.figures] + [(t.stem, t.title) for t in page.tables]
        parts = list(dict(parts).items())  # a figure and its table share an anchor: one link
        sub = "".join(f'<li><a href="{href}#{esc(s)}">{esc(title)}</a></li>' for s, title in parts)
        items.append(f'<li><a href="{href}">{esc(FAMILIES[page.family].title)}</a><ul>{sub}</ul></li>')
    return f'<section id="families"><h2>Results by game family</h2><ul>{"".join(items)}</ul></section>'


def index_page(pages: list[Page], prov: pd.DataFrame, summary: str) -> str:
    """The index: the headline of every family first, then the family pages, provenance last."""
    built = dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    body = (f"<h1>Benchmark report</h1><p>{esc(summary)} Built {esc(built)} by <code>bench report</code> from the "
            f"stored results (it never trains). Markdown: <a href=\"tables/report.md\">tables/report.md</a>.</p>"
            f"{''.join(headline_html(page) for page in pages)}{families_html(pages)}{provenance_html(prov)}")
    return _document("advrobust-bench report", body)


def write_html(root: Path, pages: Iterable[Page], prov: pd.DataFrame, summary: str) -> list[Path]:
    """Write ``index.html`` and the page of every family with a table or figure, atomically; returns their paths."""
    order = list(FAMILIES)
    shown = sorted((page for page in pages if page.tables or page.figures), key=lambda p: order.index(p.family))
    out = [write_text(Path(root) / "index.html", index_page(shown, prov, summary))]
    out += [write_text(Path(root) / f"{page.family}.html", family_page(page)) for page in shown]
    return out
