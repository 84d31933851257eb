"""No product docstring or comment cites a commit hash: results and their history belong in ``results/*/README.md``.

Why: a docstring that records which commit measured what turns into a lab notebook that no test keeps true; the
code says why it is as it is, and the results READMEs keep each figure with its command, commit and machine.
What counts as a citation: a word of 7-40 hex digits (at least one digit and one letter, so plain numbers such as
"at 1500000 steps" pass) right after "commit", "commits", "revision" or "at", in a docstring (any string that
stands alone as a statement) or a comment of ``bench/``, ``defenses/``, ``attacks/`` or ``games/``. A string the
code uses (an upstream revision it names, a constant) is data, not a citation, and is not read.
"""
from __future__ import annotations

import ast
import io
import re
import tokenize
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
PRODUCT = ("bench", "defenses", "attacks", "games")
CITATION = re.compile(r"\b(?:commits?|revision|at)\b[\s`'\"(:]*(?=[0-9a-f]*[0-9])(?=[0-9a-f]*[a-f])([0-9a-f]{7,40})\b")

PENDING: set[tuple[str, str]] = set()
"""Citations another change removes (``SMALL_MUJOCO_ATTACK`` and ``mujoco_attack``, whose budgets are being
rewritten elsewhere). Each must still be there, so the allowance is deleted as soon as it is no longer needed."""


def citations(source: str) -> list[tuple[int, str]]:
    """(line, hash) of every commit hash cited in ``source``'s docstrings and comments."""
    found: list[tuple[int, str]] = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) and isinstance(node.value.value, str):
            found += [(node.lineno, m.group(1)) for m in CITATION.finditer(node.value.value)]
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.COMMENT:
            found += [(tok.start[0], m.group(1)) for m in CITATION.finditer(tok.string)]
    return found


def product_citations() -> dict[tuple[str, str], int]:
    """(file, hash) -> line, over every product module."""
    out: dict[tuple[str, str], int] = {}
    for top in PRODUCT:
        for path in sorted((REPO / top).rglob("*.py")):
            rel, text = path.relative_to(REPO).as_posix(), path.read_text()
            if not CITATION.search(text):  # most files: nothing to parse
                continue
            for line, digest in citations(text):
                out.setdefault((rel, digest), line)
    return out


def test_no_product_docstring_or_comment_cites_a_commit() -> None:
    found = product_citations()
    cited = {f"{rel}:{line}: {digest}" for (rel, digest), line in found.items() if (rel, digest) not in PENDING}
    assert not cited, "move these figures and their commits to results/*/README.md:\n" + "\n".join(sorted(cited))
    stale = PENDING - set(found)
    assert not stale, f"no longer cited, so remove from PENDING: {sorted(stale)}"


def test_a_planted_citation_is_found_and_plain_numbers_are_not() -> None:
    planted = "\n".join([
        '"""Module.',
        '',
        'Measured at 13c2645 on the 2-core machine (commit `a1042dd`)."""',
        'X = 1  # 43.2% at step 0 (seed 0, commit 209d00c)',
        '',
        '',
        'def f():',
        '    """Trained for 1500000 steps at 2048000 samples; sha 0123456 of nothing."""',
        '    return "revision 3ba18af"  # a string the code uses is data',
        ''])
    assert [d for _, d in citations(planted)] == ["13c2645", "a1042dd", "209d00c"]
    assert citations('"""1,500 iterations at 2.5x, at 1000000 steps, at deadbeef."""\n') == []
