"""A resumable attack: cut part-way it keeps its rows and checkpoint; without --resume it is refused; a
corrupt checkpoint is one clear error that deletes nothing; a torn last row is dropped; resumed, it writes
exactly the curve of the uninterrupted attack, also when resumed in a worker's sandbox (the value-difference attack with annealed shaping, so the
victim critic, its Adam state, the return statistics and the schedule all cross the cut)."""
from __future__ import annotations

import json
import shutil

import pandas as pd
import pytest

from attacks.base import AttackConfig
from attacks.mujoco_run import AttackLoop
from bench.core.errors import BenchError
from bench.jobs.attack import attack_job
from bench.jobs.mapping import attack_files
from bench.core.exec.sandbox import apply, pack, sandboxed
from bench.jobs.targets import victim_ref
from tests.attacks.helpers import tiny
from tests.zoo import zoo_file

VICTIM = "zoo:you_shall_not_pass:v1"
CFG = AttackConfig(**tiny(steps=768, episodes=4, reward="anneal", game_kwargs={"max_cycles": 60}), seed=1)
WALL = ("train_s", "eval_s")


class Cut(Exception):
    """Stands in for a kill between two evaluations."""


def _attack(monkeypatch, root, resume=True):
    return attack_job(victim_ref(None, VICTIM, None, root=root), "value_diff", CFG, root, resume)


def test_a_cut_attack_resumes_to_the_uninterrupted_curve(tmp_path, monkeypatch):
    zoo_file("you-shall-not-pass__agent2_parameters-v1.npy")
    full = _attack(monkeypatch, tmp_path / "a")
    folder = tmp_path / "a" / "attacks" / "zoo_you_shall_not_pass_v1" / full["attack_id"]

    train_segment = AttackLoop._train_segment

    def cut_at_2(self, model, norm, k):
        if k == 2:
            raise Cut
        return train_segment(self, model, norm, k)

    monkeypatch.setattr(AttackLoop, "_train_segment", cut_at_2)
    with pytest.raises(Cut):
        _attack(monkeypatch, tmp_path / "b")
    monkeypatch.setattr(AttackLoop, "_train_segment", train_segment)
    cut = tmp_path / "b" / "attacks" / "zoo_you_shall_not_pass_v1" / full["attack_id"]
    rows = (cut / "rows.jsonl").read_text().splitlines()
    assert len(rows) == 2 and json.loads((cut / "checkpoint.json").read_text())["iteration"] == 1
    assert not (cut / "summary.json").exists() and (cut / "checkpoint-000001" / "model.zip").is_file()

    with pytest.raises(BenchError, match="unfinished; pass --resume"):
        _attack(monkeypatch, tmp_path / "b", resume=False)
    model = cut / "checkpoint-000001" / "model.zip"
    good = model.read_bytes()
    model.write_bytes(b"not a zip")
    with pytest.raises(BenchError, match="corrupt attack checkpoint"):
        _attack(monkeypatch, tmp_path / "b")
    assert (cut / "rows.jsonl").read_text().splitlines() == rows  # nothing completed was lost
    model.write_bytes(good)
    with open(cut / "rows.jsonl", "a") as fh:
        fh.write('{"metrics": {"step": 5')  # a kill in the middle of appending a row

    # resumed where the driver's files are not (a Ray worker): the job ships the partial folder, the driver
    # writes back what it changed (bench.core.exec.sandbox), checkpoint and summary last
    ship = attack_files((victim_ref(None, VICTIM, None, root=tmp_path / "b"), "value_diff", CFG, tmp_path / "b", True))
    assert list(ship.mounts) == [f"attacks/zoo_you_shall_not_pass_v1/{full['attack_id']}"]
    resumed = apply(sandboxed(attack_job, ship.args, pack(ship.mounts)), ship.mounts, ship.root)
    a, b = pd.read_csv(folder / "curve.csv"), pd.read_csv(cut / "curve.csv")
    pd.testing.assert_frame_equal(a, b)
    assert list(a.step) == [0, 256, 512, 768]
    assert {k: v for k, v in full.items() if k not in WALL} == {k: v for k, v in resumed.items() if k not in WALL}
    assert resumed["objective"] == "value_diff" and resumed["baseline_ref"] == "zoo:you_shall_not_pass:v1:0"
    shutil.rmtree(tmp_path / "a")
