"""Every relative link in README.md and docs/*.md points at a file that exists (and a heading, where it names one).

Why: the README is short because the detail lives in docs/; a page moved or renamed without its links would leave
a newcomer at a dead end, and nothing else reads these links. External links (http, mailto) are not fetched: CI
has no network and their targets are not ours to keep.
"""
from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")
FENCE = re.compile(r"^```.*?^```", re.M | re.S)


def _pages() -> list[Path]:
    """The top-level README and every page under docs/."""
    return [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def _anchor(heading: str) -> str:
    """GitHub's anchor for a Markdown heading: lower case, punctuation dropped, spaces as hyphens."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def _anchors(page: Path) -> set[str]:
    """The anchors of a page's headings (outside code blocks)."""
    text = FENCE.sub("", page.read_text(encoding="utf-8"))
    return {_anchor(m.group(1)) for m in re.finditer(r"^#+\s+(.*)$", text, re.M)}


def broken_links(page: Path, text: str) -> list[str]:
    """The relative links of ``text`` (read from ``page``) whose file or heading does not exist."""
    broken = []
    for target in LINK.findall(FENCE.sub("", text)):
        if re.match(r"^[a-z]+:", target):
            continue
        path, _, anchor = target.partition("#")
        dest = (page.parent / path).resolve() if path else page
        if not dest.exists():
            broken.append(f"{page.relative_to(ROOT)}: {target} (no such file)")
        elif anchor and dest.suffix == ".md" and anchor not in _anchors(dest):
            broken.append(f"{page.relative_to(ROOT)}: {target} (no such heading)")
    return broken


def test_every_relative_link_resolves() -> None:
    """The README and every docs page link only to files and headings that exist."""
    pages = _pages()
    assert len(pages) > 1, "docs/ holds no pages"
    broken = [b for p in pages for b in broken_links(p, p.read_text(encoding="utf-8"))]
    assert not broken, "\n".join(broken)


def test_a_planted_broken_link_is_caught() -> None:
    """The check fails on a missing file, a missing heading and a broken image, and passes a good link."""
    readme = ROOT / "README.md"
    planted = ("[gone](docs/no-such-page.md) [bad](docs/presets.md#no-such-heading) "
               "![img](results/no_such/figure.png) [ok](docs/presets.md#attacks) [web](https://example.org/x)")
    found = broken_links(readme, planted)
    assert len(found) == 3, found
    assert all("no-such" in f or "no_such" in f for f in found)


README_MOST_LINES = 170
"""The README is a five-minute read; detail goes to docs/ (the link check above keeps the way there open)."""


def test_readme_is_short() -> None:
    """The README stays within its line budget."""
    lines = (ROOT / "README.md").read_text(encoding="utf-8").count("\n")
    assert lines <= README_MOST_LINES, f"README.md has {lines} lines (at most {README_MOST_LINES}): move detail to docs/"
