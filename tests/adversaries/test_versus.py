"""``bench versus --against adv:...``: a run's victim against a published adversary, beside the zoo agent of
its seat on the same episodes (the transfer measurement), only in the seats the adversary can face."""
from __future__ import annotations

from pathlib import Path

import pytest

from bench.core.errors import BenchError
from bench.core.store import read_json
from bench.evaluate.versus import versus
from tests.adversaries import convert_shared
from tests.e2e.mujoco_runs import fake_run

SPEC = "adv:guo2021:you_shall_not_pass"


@pytest.fixture()
def run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("BENCH_ADV_DIR", str(convert_shared(tmp_path / "adv", [("guo2021", "you_shall_not_pass"),
                                                                                ("guo2021", "sumo_ants")])))
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path / "results"))
    return fake_run(tmp_path / "results", "sp", 0)  # 12-step YouShallNotPass: seat 0 wins every episode


def test_victim_faces_the_adversary_in_its_seat_only(run: Path) -> None:
    record, _ = versus(str(run), SPEC, (0, 1), 3, 0, run.parents[1])
    assert set(record["seats"]) == {"1"}  # the adversary blocks (seat 0): only the runner can face it
    seat = record["seats"]["1"]
    assert seat["opponent"] == f"{SPEC}:0" and seat["baseline"]["policy"] == "zoo:you_shall_not_pass:v1:1"
    assert seat["result"]["losses"] == seat["baseline"]["result"]["losses"] == 3  # known answer: seat 0 wins
    assert read_json(run / "checks" / "versus-adv_guo2021_you_shall_not_pass.json")["against"] == SPEC


def test_impossible_seats_and_other_games_are_one_line_errors(run: Path) -> None:
    with pytest.raises(BenchError, match="play seat 0 only"):
        versus(str(run), SPEC, (0,), 3, 0, run.parents[1])
    with pytest.raises(BenchError, match="plays sumo_ants, not the run's game you_shall_not_pass"):
        versus(str(run), "adv:guo2021:sumo_ants", (1,), 3, 0, run.parents[1])
    with pytest.raises(BenchError, match="or a policy spec"):
        versus(str(run), "greedy", (1,), 3, 0, run.parents[1])
