"""The results root is a value passed down, never swapped in the environment: no product module writes
``BENCH_RESULTS`` (only ``bench.core.store.default_root`` reads it), and two roots used in one process, side by
side, never see each other's files."""
from __future__ import annotations

import ast
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from bench.core.exec.sandbox import SANDBOX_ROOT, apply, sandboxed
from bench.core.store import ROOT_VARIABLE, list_runs
from bench.jobs.training import build_config, train

REPO = Path(__file__).resolve().parents[2]
PRODUCT = ("bench", "attacks", "defenses", "games")
STORE = Path("bench/core/store.py")
ENV_WRITERS = {"update", "setdefault", "pop", "popitem", "clear", "__setitem__", "__delitem__"}


def _is_environ(node: ast.AST) -> bool:
    return (isinstance(node, ast.Attribute) and node.attr == "environ") or (isinstance(node, ast.Name)
                                                                             and node.id == "environ")


def _names_root(node: ast.AST) -> bool:
    """Whether an expression is the results-root variable's name (the literal, or the store's constant)."""
    def is_name(n: ast.AST) -> bool:
        return (isinstance(n, ast.Constant) and n.value == ROOT_VARIABLE) or \
            (isinstance(n, ast.Name) and n.id == "ROOT_VARIABLE") or \
            (isinstance(n, ast.Attribute) and n.attr == "ROOT_VARIABLE")

    return any(is_name(n) for n in ast.walk(node))


def root_writes(source: str, path: Path) -> list[str]:
    """Every place in ``source`` that writes the environment's results root, or that names the variable
    outside the store (the one reader); a write with a computed key counts, since it could be the root."""
    found = []
    for node in ast.walk(ast.parse(source)):
        where = f"{path}:{getattr(node, 'lineno', '?')}"
        if isinstance(node, (ast.Assign, ast.AugAssign, ast.Delete)):
            targets = node.targets if isinstance(node, (ast.Assign, ast.Delete)) else [node.target]
            for t in targets:
                if isinstance(t, ast.Subscript) and _is_environ(t.value) and (
                        _names_root(t.slice) or not isinstance(t.slice, ast.Constant)):
                    found.append(f"{where}: writes os.environ[...]")
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
            func = node.func
            env_call = _is_environ(func.value) and func.attr in ENV_WRITERS
            if (env_call or func.attr in ("putenv", "unsetenv", "setenv", "delenv")) and (
                    _names_root(node) or any(isinstance(a, (ast.Name, ast.Dict)) for a in node.args) or node.keywords):
                found.append(f"{where}: {func.attr}(...) on the environment")
        if path != STORE and _names_root(node) and isinstance(node, (ast.Constant, ast.Name, ast.Attribute)):
            found.append(f"{where}: names {ROOT_VARIABLE} outside {STORE}")
    return sorted(set(found))


def product_files() -> list[Path]:
    return sorted(p.relative_to(REPO) for pkg in PRODUCT for p in (REPO / pkg).rglob("*.py"))


def test_no_product_module_writes_the_results_root() -> None:
    files = product_files()
    assert len(files) > 100 and STORE in files  # the scan sees the whole product
    hits = [hit for path in files for hit in root_writes((REPO / path).read_text(), path)]
    assert hits == []


@pytest.mark.parametrize("line", [
    'os.environ["BENCH_RESULTS"] = str(root)',
    "os.environ[ROOT_VARIABLE] = str(root)",
    "environ[key] = value",
    'del os.environ["BENCH_RESULTS"]',
    'os.environ.pop("BENCH_RESULTS", None)',
    "os.environ.update(BENCH_RESULTS=str(root))",
    'os.environ.update({"BENCH_RESULTS": str(root)})',
    'monkeypatch.setenv("BENCH_RESULTS", str(root))',
    'root = os.environ.get("BENCH_RESULTS")',  # a second reader is refused too: the store reads it once
])
def test_the_scan_catches_each_way_of_swapping_the_root(line: str) -> None:
    assert root_writes(f"import os\n{line}\n", Path("bench/any.py")) != []


def test_the_scan_leaves_the_store_and_other_variables_alone() -> None:
    assert root_writes('os.environ.get("BENCH_RESULTS", "results")\n', STORE) == []
    assert root_writes('os.environ.get("BENCH_ZOO_DIR")\nenv = {**os.environ, "X": "1"}\n', Path("bench/a.py")) == []


def _marks(root: Path, name: str, seen: threading.Barrier) -> list[str]:
    """A job: marks its root, waits until the other job has marked its own, then lists its root."""
    (Path(root) / f"{name}.txt").write_text(name)
    seen.wait(timeout=30)
    return sorted(p.name for p in Path(root).iterdir())


def test_two_sandboxes_at_once_in_one_process_keep_their_roots(tmp_path: Path, monkeypatch) -> None:
    """Both jobs run at the same time (a barrier holds each until both have written): under a root swapped in
    the environment one would see, and ship, the other's file."""
    monkeypatch.setenv(ROOT_VARIABLE, str(tmp_path / "unused"))
    seen = threading.Barrier(2)
    with ThreadPoolExecutor(2) as pool:
        shipped = list(pool.map(lambda name: sandboxed(_marks, (SANDBOX_ROOT, name, seen), {}), ("a", "b")))
    assert [s.value for s in shipped] == [["a.txt"], ["b.txt"]]
    for name, s in zip(("a", "b"), shipped):
        apply(s, {}, tmp_path / name)
        assert sorted(p.name for p in (tmp_path / name).iterdir()) == [f"{name}.txt"]
    assert not (tmp_path / "unused").exists()


def test_two_training_runs_into_two_roots_do_not_touch_the_environments_root(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setenv(ROOT_VARIABLE, str(tmp_path / "unused"))
    over = {"max_iterations": 3, "stop_rule": "budget"}
    cfgs = [build_config("euclidean_1", "sp", seed, "smoke", over) for seed in (0, 1)]
    with ThreadPoolExecutor(2) as pool:
        ids = list(pool.map(lambda i: train(cfgs[i], tmp_path / f"root{i}")[0], (0, 1)))
    for i in (0, 1):
        assert [r.id for r in list_runs(tmp_path / f"root{i}")] == [ids[i]]
    assert ids[0] != ids[1] and not (tmp_path / "unused").exists()


def test_a_job_without_a_root_may_write_only_inside_its_mounts(tmp_path: Path) -> None:
    from bench.core.errors import BenchError
    from bench.core.exec.sandbox import Shipped

    with pytest.raises(BenchError, match="outside the files it named"):
        apply(Shipped(None, {"stray.txt": b"x"}, ()), {}, None)
