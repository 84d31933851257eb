"""The report's layout holds in its imports: ``check`` over ``build`` over the two family packages over the shared
pieces. A family never imports the other family, nor anything above it; a shared piece imports neither family
nor what joins them. Read from the source (``ast``), so a moved import fails here, not in a reader's head."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPORT = Path(__file__).resolve().parents[2] / "bench" / "report"
FAMILIES = ("euclidean", "mujoco")
TOP = ("bench.report.build", "bench.report.check")


def imports(path: Path) -> set[str]:
    """Every module ``path`` imports (``from a import b`` counts as ``a`` and ``a.b``), at any depth."""
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
            out.update(f"{node.module}.{a.name}" for a in node.names)
    return out


def forbidden(path: Path) -> list[str]:
    """The imports of one report file that run against the layout."""
    rel = path.relative_to(REPORT).parts
    mine = rel[0] if len(rel) > 1 else None
    above = [*TOP, *(f"bench.report.{f}" for f in FAMILIES if f != mine)]
    if mine is None and path.stem not in ("build", "check"):  # a shared piece
        above = [*TOP, *(f"bench.report.{f}" for f in FAMILIES)]
    elif mine is None:
        return []
    return sorted(m for m in imports(path) if any(m == a or m.startswith(a + ".") for a in above))


@pytest.mark.parametrize("path", sorted(REPORT.rglob("*.py")), ids=lambda p: p.relative_to(REPORT).as_posix())
def test_imports_only_point_down(path: Path) -> None:
    assert forbidden(path) == []


def test_a_family_importing_the_other_is_caught(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    fake = tmp_path / "bench" / "report"
    (fake / "mujoco").mkdir(parents=True)
    (fake / "fmt.py").write_text("from bench.report.euclidean.views import label\n")
    (fake / "mujoco" / "views.py").write_text("from bench.report.euclidean import psro\nfrom bench.report.fmt import Table\n")
    monkeypatch.setitem(globals(), "REPORT", fake)
    assert forbidden(fake / "mujoco" / "views.py") == ["bench.report.euclidean", "bench.report.euclidean.psro"]
    assert forbidden(fake / "fmt.py") == ["bench.report.euclidean.views", "bench.report.euclidean.views.label"]
