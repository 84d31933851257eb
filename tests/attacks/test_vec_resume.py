"""An attack resumed from a folder written before the batched default goes on as it began: its recorded
``vec_env`` (``resolved_params``; ``dummy`` where none was recorded) wins over today's default, for training
and evaluation alike; a new attack runs on ``batch``."""
from __future__ import annotations

import json

import pytest

from attacks.base import AttackConfig
from attacks.mujoco_run import AttackLoop
from bench.jobs.attack import attack_job, recorded_defaults
from bench.jobs.targets import victim_ref
from tests.attacks.helpers import tiny
from tests.zoo import zoo_file

VICTIM = "zoo:you_shall_not_pass:v1"
CFG = AttackConfig(**tiny(steps=512, episodes=2, game_kwargs={"max_cycles": 40}), seed=2)


class Cut(Exception):
    """Stands in for a kill between two evaluations."""


def test_recorded_defaults() -> None:
    assert recorded_defaults(CFG, {"resolved_params": {"vec_env": "batch"}}).params["vec_env"] == "batch"
    assert recorded_defaults(CFG, {"resolved_params": {"vec_env": "dummy"}}).params["vec_env"] == "dummy"
    assert recorded_defaults(CFG, {"resolved_params": {}}).params["vec_env"] == "dummy"
    assert recorded_defaults(CFG, {}).params["vec_env"] == "dummy"
    named = AttackConfig(**{**CFG.__dict__, "params": {**CFG.params, "vec_env": "batch"}})
    assert recorded_defaults(named, {"resolved_params": {"vec_env": "dummy"}}) == named


@pytest.mark.parametrize("recorded", [None, "dummy"])
def test_an_old_attack_resumes_on_dummy(tmp_path, monkeypatch, recorded) -> None:
    zoo_file("you-shall-not-pass__agent2_parameters-v1.npy")
    import bench.core.vec_play as vec_play

    kinds: list[str] = []
    venv, train, twin = AttackLoop._venv, AttackLoop._train_segment, vec_play.play_twin

    def spy_venv(self, k, norm):
        kinds.append(self.p.vec_env)
        return venv(self, k, norm)

    def cut_at_2(self, model, norm, k):
        if k == 2:
            raise Cut
        return train(self, model, norm, k)

    def spy_twin(*args, **kwargs):
        kinds.append("twin evaluation")
        return twin(*args, **kwargs)

    monkeypatch.setattr(AttackLoop, "_venv", spy_venv)
    monkeypatch.setattr(vec_play, "play_twin", spy_twin)
    monkeypatch.setattr(AttackLoop, "_train_segment", cut_at_2)
    with pytest.raises(Cut):
        attack_job(victim_ref(None, VICTIM, None, root=tmp_path), "sb3_ppo", CFG, tmp_path, True)
    assert set(kinds) == {"batch", "twin evaluation"}  # a new attack: the batched default, evaluated on a twin
    (config_path,) = tmp_path.glob("attacks/*/*/config.json")
    config = json.loads(config_path.read_text())
    assert config["resolved_params"]["vec_env"] == "batch"
    if recorded is None:  # as a folder of a version whose params had no vec_env
        del config["resolved_params"]["vec_env"]
    else:
        config["resolved_params"]["vec_env"] = recorded
    config_path.write_text(json.dumps(config))
    kinds.clear()
    monkeypatch.setattr(AttackLoop, "_train_segment", train)
    summary = attack_job(victim_ref(None, VICTIM, None, root=tmp_path), "sb3_ppo", CFG, tmp_path, True)
    assert kinds and set(kinds) == {"dummy"} and summary["params"]["vec_env"] == "dummy"
