"""Writing the report's tables and ``tables/report.md``: one ``Table`` as Markdown (formatted), CSV (numeric, full
precision), LaTeX (formatted) and its per-seed CSV; then ``report.md`` from every family's ``Page``.

Markdown and LaTeX show the formatted ``mean ± std`` view with its caption and notes; every file is written
atomically (``bench.report.files``).
"""
from __future__ import annotations

import re
from pathlib import Path
from typing import Iterable

import pandas as pd

from bench.report.files import write_text
from bench.report.fmt import Table
from bench.report.page import Page


def markdown_table(frame: pd.DataFrame) -> str:
    """A GitHub pipe table (written here: tabulate is not a dependency)."""
    if frame.empty:
        return "_(no data)_\n"
    cell = lambda v: str(v).replace("|", "\\|")  # noqa: E731
    lines = ["| " + " | ".join(cell(c) for c in frame.columns) + " |", "|" + "---|" * len(frame.columns)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in frame.itertuples(index=False)]
    return "\n".join(lines) + "\n"


def markdown(table: Table) -> str:
    notes = "".join(f"\n{n}\n" for n in table.notes)
    return f"**{table.title}.** {table.caption}\n\n{markdown_table(table.view)}{notes}"


TEX_SYMBOLS = {"≤": r"$\le$", "≥": r"$\ge$", "§": r"\S{}", "±": r"$\pm$",
               "†": r"$^\dagger$", "‡": r"$^\ddagger$", "−": "-", "·": r"$\cdot$", "—": "--"}


def tex_escape(text: str) -> str:
    """LaTeX-escape plain text, then map the few non-ASCII symbols the views use."""
    text = re.sub(r"([&%$#_{}])", r"\\\1", str(text))
    for symbol, tex in TEX_SYMBOLS.items():
        text = text.replace(symbol, tex)
    return text


def _plain_tabular(frame: pd.DataFrame) -> str:
    """A booktabs tabular, for when pandas' ``to_latex`` is unavailable (it needs jinja2)."""
    rows = [" & ".join(tex_escape(v) for v in row) + r" \\" for row in frame.itertuples(index=False)]
    head = " & ".join(tex_escape(c) for c in frame.columns) + r" \\"
    return "\n".join([r"\begin{tabular}{" + "l" * len(frame.columns) + "}", r"\toprule", head, r"\midrule",
                      *rows, r"\bottomrule", r"\end{tabular}"])


def tabular(frame: pd.DataFrame) -> str:
    """pandas' ``to_latex`` where jinja2 is installed, else the plain writer; escapes either way."""
    try:
        import jinja2  # noqa: F401
    except ImportError:
        return _plain_tabular(frame)
    text = frame.to_latex(index=False, escape=True)
    for symbol, tex in TEX_SYMBOLS.items():
        text = text.replace(symbol, tex)
    return text.strip()


def latex(table: Table) -> str:
    body = tabular(table.view) if not table.view.empty else r"\emph{no data}"
    notes = "".join(f"\n\\par\\footnotesize {tex_escape(n)}" for n in table.notes)
    return "\n".join([r"\begin{table}[t]", r"\centering", f"\\caption{{{tex_escape(table.title)}. "
                      f"{tex_escape(table.caption)}}}", f"\\label{{tab:{table.stem}}}", body + notes,
                      r"\end{table}", ""])


def write_table(table: Table, folder: Path) -> list[Path]:
    """``<stem>.md`` (formatted), ``<stem>.csv`` (numeric), ``<stem>.tex`` (formatted), and the per-seed values
    behind it, ``<stem>_seeds.csv``, where it has any."""
    out = [write_text(folder / f"{table.stem}.md", markdown(table)),
           write_text(folder / f"{table.stem}.csv", table.data.to_csv(index=False)),
           write_text(folder / f"{table.stem}.tex", latex(table))]
    if not table.seeds.empty:
        out.append(write_text(folder / f"{table.stem}_seeds.csv", table.seeds.to_csv(index=False)))
    return out


def report_markdown(pages: Iterable[Page], runs: int, skipped: int) -> str:
    """``report.md``: a head (finished runs, each page's lead), every table, then links to (and previews of)
    every figure, relative to ``tables/``."""
    pages = list(pages)
    tables = [t for page in pages for t in page.tables]
    figures = {s: paths for page in pages for s, paths in page.figures.items()}
    titles = {s: t for page in pages for s, t in page.titles.items()}
    leads = " ".join(page.lead for page in pages if page.lead)
    head = [f"# Benchmark report\n\nBuilt by `bench report` from {runs} finished runs"
            f"{f' ({skipped} unfinished runs skipped)' if skipped else ''}. {leads}\n"]
    body = [f"## {t.title}\n\n{markdown(t)}\nFiles: [{t.stem}.csv]({t.stem}.csv), [{t.stem}.tex]({t.stem}.tex)\n"
            for t in tables]
    figs = ["## Figures\n"] + [f"### {titles.get(stem, stem)}\n\n![{stem}](../figures/{paths[0].name})\n\n"
                                + ", ".join(f"[{p.suffix[1:].upper()}](../figures/{p.name})" for p in paths) + "\n"
                                for stem, paths in figures.items()]
    return "\n".join(head + body + (figs if figures else []))
