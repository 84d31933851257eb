"""The engine names no plugin above it: spec schemes, starting points and policy kinds of the zoo and the
published adversaries come from entry-point groups declared in ``pyproject.toml`` (``bench.core.registry``)."""
from __future__ import annotations

import re
from importlib.metadata import EntryPoint
from pathlib import Path

import pytest

import bench.core.registry as registry
from bench.core.errors import BenchError
from bench.core.registry import Registry

ENGINE = Path(__file__).resolve().parents[2] / "bench" / "core"
ABOVE = re.compile(r"""["'](bench\.(zoo|adversaries|literature|jobs|cli|report|reproduce|evaluate)|attacks|defenses)[.:"']""")


def test_the_engine_names_no_package_above_it_in_a_string() -> None:
    """Fails on a registration such as ``STARTS.register("zoo", "bench.zoo.start:ZooStart")`` put back."""
    hits = [f"{p.relative_to(ENGINE)}:{i}" for p in sorted(ENGINE.rglob("*.py"))
            for i, line in enumerate(p.read_text().splitlines(), 1) if ABOVE.search(line)]
    assert hits == []
    assert ABOVE.search('STARTS.register("zoo", "bench.zoo.start:ZooStart")')  # the check sees one


def test_a_registry_reads_its_group_and_an_explicit_entry_wins(monkeypatch: pytest.MonkeyPatch) -> None:
    found = [EntryPoint("plain", "pathlib:Path", "g"), EntryPoint("mod", "pathlib", "g"),
             EntryPoint("mine", "json:dumps", "g")]
    monkeypatch.setattr(registry, "entry_points", lambda group: [e for e in found if e.group == group])
    reg: Registry = Registry("thing", group="g")
    reg.register("mine", "json:loads")
    assert reg.names() == ["mine", "mod", "plain"]
    assert reg.load("plain") is Path and reg.load("mod").__name__ == "pathlib"
    assert reg.load("mine").__name__ == "loads"
    with pytest.raises(BenchError, match="unknown thing 'nope'; valid: mine, mod, plain"):
        reg.load("nope")


def test_the_installed_package_declares_the_zoo_and_the_adversaries() -> None:
    """The groups come from the installed metadata: a stale install (``pip install -e .`` not rerun) fails here."""
    from bench.core.policy import _LOADERS, _import_kind_plugins
    from bench.core.specs import SCHEMES
    from bench.core.starts import STARTS

    assert {"zoo", "adv", "lit"} <= set(SCHEMES.names()) and "zoo" in STARTS.names()
    _import_kind_plugins()
    assert {"zoo_mlp", "zoo_lstm", "sb2_mlp", "rllib_filtered", "residual"} <= set(_LOADERS)
