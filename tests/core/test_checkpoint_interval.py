"""Checkpoints are written every ``CHECKPOINT_EVERY_S`` loop seconds, not every iteration: a kill (which
cannot checkpoint) loses the iterations since the last one, and a resume replays them into the same rows and
victims as an uninterrupted run (same machine: exact). Why: writing every pool every iteration was about a
quarter of a Euclidean ``small`` run's CPU time."""
import hashlib

import pytest

import defenses.base as base
from bench.core.store import Run, default_root, run_path
from bench.jobs.training import build_config, run_id, train


class Kill(Exception):
    """Stands for a kill in the middle of an iteration (no checkpoint can be written then)."""


def _files(run: Run) -> list[str]:
    names = ["metrics.csv", "victims/player_0.safetensors", "victims/player_1.safetensors"]
    return [hashlib.sha256(run.file(n).read_bytes()).hexdigest() for n in names]


@pytest.mark.parametrize("defense", ["mmfatrol", "sp"])
def test_a_kill_after_the_last_checkpoint_resumes_into_the_same_rows(defense, tmp_path, monkeypatch):
    over = {"max_iterations": 16, "stop_rule": "budget", "defense.window": 5, "defense.opponent": "random"}
    cfg = build_config("euclidean_2", defense, 1, "smoke", over)
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path / "whole"))
    reference = _files(Run(run_path(default_root(), train(cfg, default_root())[0])))

    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path / "killed"))
    monkeypatch.setattr(base, "CHECKPOINT_EVERY_S", 0.0)  # every iteration, until iteration 4's is written
    iteration = base.Defense.iteration

    def after(t, row):
        if t == 4:
            monkeypatch.setattr(base, "CHECKPOINT_EVERY_S", 1e9)

    def killed(self, t, *args):
        if t == 9:
            raise Kill
        return iteration(self, t, *args)

    monkeypatch.setattr(base.Defense, "iteration", killed)
    with pytest.raises(Kill):
        train(cfg, default_root(), on_iteration=after)
    run = Run(run_path(default_root(), run_id(cfg)))
    assert run.latest_checkpoint()[0] == 4 and len(run.file("rows.jsonl").read_text().splitlines()) == 9
    monkeypatch.setattr(base.Defense, "iteration", iteration)
    train(cfg, default_root())
    assert _files(run) == reference
