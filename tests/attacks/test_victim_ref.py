"""A victim is named once into a small picklable ``VictimRef``, checked from metadata alone: naming it, and
shipping its attack to a worker, load no policy; the job that plays it does."""
from __future__ import annotations

import pickle
from pathlib import Path

import pytest

import bench.core.specs
import bench.jobs.targets as targets
from attacks.base import AttackConfig
from bench.core.errors import BenchError
from bench.jobs.attack import attack_job
from bench.jobs.mapping import attack_files
from bench.jobs.targets import RUN, SPEC, load_target, victim_ref
from tests.attacks.helpers import fake_run, tiny
from tests.zoo import zoo_file

ZOO = "zoo:you_shall_not_pass:v1"


class Loaded(AssertionError):
    """A policy was loaded where only a name was asked for."""


def _refuse(*_args, **_kwargs):
    raise Loaded


@pytest.fixture()
def no_loading(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every way the victim module loads a policy (files, specs) fails the test."""
    for module in (targets, bench.core.specs):
        for name in ("load_policy_with_meta", "resolve_spec"):
            if hasattr(module, name):
                monkeypatch.setattr(module, name, _refuse)


def test_runs_and_specs_are_named_without_loading_and_survive_pickling(tmp_path: Path, no_loading) -> None:
    zoo_file("you-shall-not-pass__agent1_parameters-v1.npy")
    zoo_file("you-shall-not-pass__agent2_parameters-v1.npy")
    run = fake_run(tmp_path)
    by_run = victim_ref(run.id, None, None, root=tmp_path)
    by_spec = victim_ref(None, ZOO, None, root=tmp_path)
    assert (by_run.kind, by_run.seat, by_run.opponent_ref, by_run.tags["victim_run"]) == (RUN, 1, f"{run.id}:player_0",
                                                                                          run.id)
    assert (by_spec.kind, by_spec.game, by_spec.seat, by_spec.opponent_ref) == (SPEC, "you_shall_not_pass", 1,
                                                                                 f"{ZOO}:0")
    for ref in (by_run, by_spec):
        assert pickle.loads(pickle.dumps(ref)) == ref and len(pickle.dumps(ref)) < 1000
    ship = attack_files((by_spec, "sb3_ppo", AttackConfig(**tiny()), tmp_path))  # a Ray job's files, still unloaded
    assert list(ship.mounts) == [] or all(m.startswith("attacks/") for m in ship.mounts)
    assert ship.args[0] == by_spec and ship.root == tmp_path


def test_the_job_loads_what_the_name_checked(tmp_path: Path) -> None:
    run = fake_run(tmp_path)
    target = load_target(victim_ref(run.id, None, 0, root=tmp_path), tmp_path)
    assert target.victim.seat == 0 and target.policy is not None and target.opponent is not None


def test_a_victim_file_deleted_after_naming_fails_in_the_job_in_one_line(tmp_path: Path) -> None:
    run = fake_run(tmp_path)
    ref = victim_ref(run.id, None, 1, root=tmp_path)
    (run.victims / "player_1.safetensors").unlink()
    with pytest.raises(BenchError, match="policy file missing"):
        attack_job(ref, "sb3_ppo", AttackConfig(**tiny()), tmp_path)


@pytest.mark.parametrize("victim, opponent, needle", [
    ("zoo:you_shall_not_pass:v9", None, "zoo versions v1"),
    (ZOO, "zoo:sumo_ants:v1:0", "plays sumo_ants, not you_shall_not_pass"),
    (ZOO, "no_such_file", "policy file missing"),
])
def test_bad_specs_fail_when_named(tmp_path: Path, no_loading, victim: str, opponent: str | None,
                                   needle: str) -> None:
    zoo_file("you-shall-not-pass__agent1_parameters-v1.npy")
    zoo_file("sumo__ants__agent_parameters-v1.npy")
    with pytest.raises(BenchError, match=needle):
        victim_ref(None, victim, None, opponent, root=tmp_path)


def test_a_victim_file_whose_metadata_is_no_object_is_one_line(tmp_path: Path) -> None:
    (tmp_path / "v.safetensors").write_bytes(b"")
    (tmp_path / "v.json").write_text("[1, 2]")
    with pytest.raises(BenchError, match="corrupt policy metadata .*v.json: not a JSON object"):
        victim_ref(None, str(tmp_path / "v"), None, root=tmp_path)
