"""``adv:`` specs work where policy specs work: ``--victim`` and ``--opponent`` of attacks (``victim_target``)."""
from __future__ import annotations

from pathlib import Path

import pytest

from bench.adversaries.policy import AdversaryPolicy
from bench.core.errors import BenchError
from bench.core.store import default_root
from bench.jobs.targets import victim_target
from tests.adversaries import convert_shared


@pytest.fixture()
def adv_env(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("BENCH_ADV_DIR", str(convert_shared(tmp_path / "adv", [("guo2021", "kick_and_defend"),
                                                                                ("wu2021", "sumo_ants")])))
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path / "results"))
    return tmp_path


def test_adversary_as_victim_has_its_zoo_victim_as_opponent(adv_env: Path) -> None:
    t = victim_target(None, "adv:guo2021:kick_and_defend", None, root=default_root())
    assert isinstance(t.policy, AdversaryPolicy) and (t.victim.game, t.victim.seat) == ("kick_and_defend", 1)
    assert t.victim.opponent_ref == "zoo:kick_and_defend:v1:0" and t.opponent is not None
    assert t.victim.tags["victim_ref"] == "adv:guo2021:kick_and_defend:1" and t.victim.tags["defense"] == "adv"


def test_adversary_as_opponent_of_a_zoo_victim(adv_env: Path) -> None:
    t = victim_target(None, "zoo:sumo_ants:v2", 0, opponent="adv:wu2021:sumo_ants", root=default_root())
    assert isinstance(t.opponent, AdversaryPolicy) and t.victim.opponent_ref == "adv:wu2021:sumo_ants"
    assert t.victim.tags["victim_ref"] == "zoo:sumo_ants:v2"
    with pytest.raises(BenchError, match="plays sumo_ants, not kick_and_defend"):
        victim_target(None, "zoo:kick_and_defend:v1", 1, opponent="adv:wu2021:sumo_ants", root=default_root())


def test_seat_conflicts_are_one_line_errors(adv_env: Path) -> None:
    with pytest.raises(BenchError, match="play seat 1 only"):
        victim_target(None, "adv:guo2021:kick_and_defend", 0, root=default_root())
    with pytest.raises(BenchError, match="player must be 0 or 1"):
        victim_target(None, "adv:guo2021:kick_and_defend", 3, root=default_root())
