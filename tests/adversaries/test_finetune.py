"""A published adversary as the start of a PPO attack (``init=adv:<source>:<game>``): its SB3 twin acts as the
SB2 original (mean actions and values, to 1e-5 on real observations), an attack from it at learning rate 0
ends where it started, the CLI smoke attack records its start, and broken conversions are caught."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Callable

import numpy as np
import pytest

from attacks.starts import StartPolicy, trainable
from bench.adversaries import sb3 as conversion
from bench.core.specs import resolve_spec
from bench.core.store import default_root
from bench.jobs.targets import victim_ref
from tests.adversaries import GAME_FOLDERS, SOURCE_FOLDERS, convert_shared, real_observations, shared_arrays

TOL = 1e-5
"""Action and value tolerance: float32 torch towers against the float64 formula (measured: at most 2.4e-6)."""
YSNP = "you_shall_not_pass"
SPEC = f"adv:guo2021:{YSNP}"


@pytest.fixture(scope="module")
def adv_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return convert_shared(tmp_path_factory.mktemp("adv"))


def _formula(a: dict[str, np.ndarray], obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean actions and values of the SB2 MlpPolicy in float64 (the shared README's formula)."""
    x = np.clip((obs - a["obs_mean"]) / np.sqrt(a["obs_var"] + 1e-8), -10, 10)
    pi = np.tanh(np.tanh(x @ a["pi_fc0_w"] + a["pi_fc0_b"]) @ a["pi_fc1_w"] + a["pi_fc1_b"])
    vf = np.tanh(np.tanh(x @ a["vf_fc0_w"] + a["vf_fc0_b"]) @ a["vf_fc1_w"] + a["vf_fc1_b"])
    return pi @ a["pi_w"] + a["pi_b"], (vf @ a["vf_w"] + a["vf_b"]).reshape(-1)


def _errors(source: str, game: str) -> tuple[float, float, float]:
    """Largest gaps between the fresh SB3 module (SB3's own ``predict`` and value head, as PPO's model runs
    them) and the original: clipped deterministic actions, unclipped means, values."""
    import torch

    policy, _, seat = resolve_spec(f"adv:{source}:{game}")
    twin = trainable(StartPolicy(policy, f"adv:{source}:{game}:{seat}"), game, {}, seat, 1)
    module = twin.module()
    obs = real_observations(game, seat, steps=40)
    means, values = _formula({k: v.astype(np.float64) for k, v in shared_arrays(source, game).items()}, obs)
    acts, _ = module.predict(obs, deterministic=True)
    with torch.no_grad():
        t = torch.as_tensor(obs)
        got_means = module.get_distribution(t).distribution.mean.numpy()
        got_values = module.predict_values(t).numpy().reshape(-1)
    return (float(np.abs(acts - np.clip(means, twin.act_low, twin.act_high)).max()),
            float(np.abs(got_means - means).max()), float(np.abs(got_values - values).max()))


@pytest.mark.parametrize("source", list(SOURCE_FOLDERS))
@pytest.mark.parametrize("game", list(GAME_FOLDERS))
def test_the_sb3_twin_acts_and_values_as_the_original(adv_dir: Path, monkeypatch: pytest.MonkeyPatch,
                                                      source: str, game: str) -> None:
    monkeypatch.setenv("BENCH_ADV_DIR", str(adv_dir))
    assert max(_errors(source, game)) < TOL


REAL = conversion.sb2_to_sb3
"""The mapping under test, kept before any test patches it."""


def _no_transpose(a: dict[str, np.ndarray], t: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    out = REAL(a, t)
    out["mlp_extractor.policy_net.2.weight"] = np.ascontiguousarray(a["pi_fc1_w"], np.float32)  # square: fits
    return out


def _no_normaliser(a: dict[str, np.ndarray], t: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    size = a["obs_mean"].size
    return conversion.with_normaliser(REAL(a, t), np.zeros(size), np.ones(size), 10.0)


def _value_not_transposed(a: dict[str, np.ndarray], t: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    out = REAL(a, t)
    out["mlp_extractor.value_net.2.weight"] = np.ascontiguousarray(a["vf_fc1_w"], np.float32)
    return out


@pytest.mark.parametrize("broken", [_no_transpose, _no_normaliser, _value_not_transposed])
def test_a_broken_conversion_fails_the_check(adv_dir: Path, monkeypatch: pytest.MonkeyPatch,
                                             broken: Callable[..., dict[str, np.ndarray]]) -> None:
    """The check above can fail: each broken mapping misses by far more than its tolerance."""
    monkeypatch.setenv("BENCH_ADV_DIR", str(adv_dir))
    monkeypatch.setattr(conversion, "sb2_to_sb3", broken)
    assert max(_errors("guo2021", YSNP)) > 100 * TOL


@pytest.fixture()
def results(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, adv_dir: Path) -> Path:
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path))
    monkeypatch.setenv("BENCH_ADV_DIR", str(adv_dir))
    return tmp_path


def test_an_attack_from_the_adversary_at_learning_rate_0_ends_as_the_adversary(results: Path) -> None:
    from attacks.base import AttackConfig
    from bench.core.policy import load_policy
    from bench.jobs.attack import attack_job
    from tests.attacks.helpers import tiny

    cfg = AttackConfig(**tiny(steps=256, episodes=2, game_kwargs={"max_cycles": 30}, init=SPEC,
                              learning_rate=0.0), seed=0)
    summary = attack_job(victim_ref(None, f"zoo:{YSNP}:v1", 1, root=default_root()), "sb3_ppo", cfg, default_root())
    assert (summary["init"], summary["start_ref"]) == (SPEC, f"{SPEC}:0")
    attacker = load_policy(next(results.glob(f"attacks/*/{summary['attack_id']}")) / "attacker")
    adversary = resolve_spec(SPEC)[0]
    obs = real_observations(YSNP, 0, steps=40)
    assert attacker.kind == "sb3_mlp" and SPEC in attacker.origin
    want = np.clip(adversary.mean_actions(obs, None)[0], attacker.act_low, attacker.act_high)
    got = attacker.actions(attacker.mean_actions(obs, None)[0], True, [])
    assert np.abs(got - want).max() < TOL


def test_the_cli_smoke_attack_from_a_published_adversary_records_its_start(results: Path) -> None:
    cmd = [sys.executable, "-m", "bench.cli", "attack", "--victim", f"zoo:{YSNP}:v1", "--player", "1",
           "--preset", "smoke", "--set", f"init={SPEC}"]
    out = subprocess.run(cmd, cwd=Path(__file__).resolve().parents[2], env=dict(os.environ), capture_output=True,
                         text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    (config_file,) = results.glob("attacks/*/*/config.json")
    config = json.loads(config_file.read_text())
    assert (config["init"], config["start_ref"], config["attacker_seat"]) == (SPEC, f"{SPEC}:0", 0)
    assert "public policy" in config["threat_model"]["attacker_start"]
    assert (config_file.parent / "summary.json").is_file()
