"""Attack starting points (``attacks.starts``): a fine-tuned start is the opponent at step 0 (MLP and LSTM), a
residual adversary stays within its bound of the opponent and its file plays as it did, a policy spec or an
earlier attacker file can be fine-tuned, each attack records its threat model and start, and bad starts are one
line. Tiny budgets: one PPO update of 2 x 128 steps, games cut short."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import games
from attacks.base import AttackConfig
from bench.core.errors import BenchError
from bench.core.policy import load_policy
from bench.core.store import default_root
from bench.jobs.attack import attack_job
from bench.jobs.targets import victim_ref, victim_target
from tests.attacks.helpers import tiny, zero_policy_file
from tests.zoo import zoo_file

YSNP = "zoo:you_shall_not_pass:v1"
SHORT = {"max_cycles": 30}


@pytest.fixture()
def results(tmp_path, monkeypatch):
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path))
    zoo_file("you-shall-not-pass__agent1_parameters-v1.npy")
    return tmp_path


def _attack(victim: str, attack: str = "sb3_ppo", player: int | None = None, **params) -> dict:
    cfg = AttackConfig(**tiny(steps=256, episodes=2, game_kwargs=SHORT, **params), seed=0)
    return attack_job(victim_ref(None, victim, player, root=default_root()), attack, cfg, default_root())


def _folder(results, summary):
    return next(results.glob(f"attacks/*/{summary['attack_id']}"))


def _observations(game: str, seat: int, steps: int = 12) -> np.ndarray:
    """Real observations of ``seat`` along a random-action episode (seeded)."""
    env, rng, out = games.make(game), np.random.default_rng(0), []
    obs, _ = env.reset(seed=3)
    for _ in range(steps):
        out.append(obs[f"player_{seat}"])
        obs, *_ = env.step({a: rng.uniform(-0.4, 0.4, env.action_space(a).shape).astype(np.float32)
                            for a in env.agents})
    env.close()
    return np.stack(out)


def _means(policy, obs: np.ndarray) -> np.ndarray:
    """Mean actions along a sequence (recurrent state carried), through the policy's batched interface."""
    state, out = policy.initial_state(1), []
    for o in obs:
        means, state = policy.mean_actions(o[None], state)
        out.append(means[0])
    return np.stack(out)


def test_init_opponent_starts_as_the_zoo_blocker_and_records_its_start(results):
    """At learning rate 0 (the loop runs, Adam moves nothing) the final attacker is the start itself."""
    summary = _attack(YSNP, init="opponent", learning_rate=0.0)
    folder = _folder(results, summary)
    config = json.loads((folder / "config.json").read_text())
    assert (config["init"], config["start_ref"]) == ("opponent", "zoo:you_shall_not_pass:v1:0")
    assert "black-box" in config["threat_model"]["victim_access"]
    assert (summary["init"], summary["start_ref"]) == ("opponent", "zoo:you_shall_not_pass:v1:0")
    curve = pd.read_csv(folder / "curve.csv")
    assert (summary["start_win"], summary["start_episodes"]) == (curve.attacker_win.iloc[0], curve.episodes.iloc[0])
    step0 = load_policy(folder / "attacker")
    blocker = victim_target(None, YSNP, 0, root=default_root()).policy
    obs = _observations("you_shall_not_pass", 0)
    blocker.reset()
    want = np.stack([blocker.predict(o, deterministic=True) for o in obs])
    np.testing.assert_allclose(np.clip(_means(step0, obs), -0.4, 0.4), np.clip(want, -0.4, 0.4), atol=1e-4)
    trained = load_policy(_folder(results, _attack(YSNP, init="opponent")) / "attacker")
    assert trained.kind == "sb3_mlp" and not np.array_equal(_means(trained, obs), _means(step0, obs))


def test_init_opponent_fine_tunes_an_lstm_through_recurrent_ppo(results):
    zoo_file("sumo__ants__agent_parameters-v1.npy")
    summary = _attack("zoo:sumo_ants:v1", init="opponent", learning_rate=0.0)
    step0 = load_policy(_folder(results, summary) / "attacker")
    assert step0.kind == "sb3_lstm"
    opponent = victim_target(None, "zoo:sumo_ants:v1", 1, root=default_root()).policy  # the attacker seat's zoo agent
    obs = _observations("sumo_ants", 1)
    opponent.reset()
    want = np.stack([opponent.predict(o, deterministic=True) for o in obs])
    np.testing.assert_allclose(np.clip(_means(step0, obs), -1, 1), np.clip(want, -1, 1), atol=1e-4)
    assert summary["samples"] == 256  # one recurrent PPO update ran


def test_a_residual_adversary_stays_within_its_bound_and_its_file_plays_as_it_did(results):
    summary = _attack(YSNP, init="residual", residual_bound=0.1)
    folder = _folder(results, summary)
    adversary = load_policy(folder / "attacker")
    assert adversary.bound == 0.1 and summary["params"]["residual_bound"] == 0.1
    obs = _observations("you_shall_not_pass", 0)
    base = adversary.base.mean_actions(obs, None)[0]
    for seed in range(3):
        acts = adversary.actions(adversary.mean_actions(obs, None)[0], False,
                                 [np.random.default_rng(seed + i) for i in range(len(obs))])
        base_acts = adversary.base.actions(base, False, [np.random.default_rng(seed + i) for i in range(len(obs))])
        assert np.abs(acts - base_acts).max() <= 0.1 + 1e-6  # the same base noise: only the offset differs
    assert np.abs(acts - base_acts).max() > 0  # the offset is not zero


def test_a_spec_and_an_earlier_attacker_file_can_be_fine_tuned(results):
    first = _attack(YSNP, init="zoo:you_shall_not_pass:v1")
    assert first["start_ref"] == "zoo:you_shall_not_pass:v1"
    stem = _folder(results, first) / "attacker"
    again = _attack(YSNP, init=str(stem))
    assert again["start_ref"] == str(stem) and again["init"] == str(stem)
    assert "public policy" in again["threat_model"]["attacker_start"]


@pytest.mark.parametrize("attack, params, needle", [
    ("sb3_ppo", {"init": "no_such_file"}, "attack init=no_such_file: policy file missing"),
    ("sb3_ppo", {"init": "zoo:sumo_ants:v1"}, "plays sumo_ants, not you_shall_not_pass"),
    ("sb3_ppo", {"init": "residual", "residual_bound": 0}, "residual_bound must be a positive number"),
    ("sb3_ppo", {"init": "residual", "vec_env": "subproc"}, "init=residual needs vec_env 'dummy'"),
    ("value_diff", {"init": "opponent"}, "runs from init=scratch or init=residual only"),
    ("sb3_ppo", {"learning_rate": -1.0}, "learning_rate must be > 0"),
])
def test_bad_starts_are_one_error(results, attack, params, needle):
    with pytest.raises(BenchError, match=needle):
        _attack(YSNP, attack, **params)
    assert not list(results.glob("attacks/*/*/checkpoint.json"))  # refused before any training


def test_init_opponent_needs_a_known_opponent(results):
    stem = zero_policy_file(results / "runner", "you_shall_not_pass", 1, SHORT)
    with pytest.raises(BenchError, match="needs the victim's original opponent"):
        _attack(str(stem), init="opponent")


def test_the_cli_takes_the_start_as_a_setting_and_refuses_a_bad_one_in_one_line(results):
    env = {**os.environ, "BENCH_RESULTS": str(results)}
    out = subprocess.run([sys.executable, "-m", "bench.cli", "attack", "--victim", YSNP, "--preset", "smoke",
                          "--set", "init=no_such_policy"], cwd=Path(__file__).resolve().parents[2], env=env,
                         capture_output=True, text=True, timeout=300)
    lines = out.stderr.strip().splitlines()
    assert out.returncode == 1 and len(lines) == 1, out.stderr
    assert lines[0].startswith("error: attack init=no_such_policy: policy file missing"), out.stderr


def test_a_cut_residual_attack_resumes_to_the_uninterrupted_curve(results, monkeypatch):
    """The base's copies are reseeded per segment and the offset policy lives in the checkpoint, so a resumed
    residual attack writes the rows of the uninterrupted one."""
    from attacks.mujoco_run import AttackLoop

    cfg = AttackConfig(**tiny(steps=768, episodes=2, game_kwargs=SHORT, init="residual"), seed=0)
    full = attack_job(victim_ref(None, YSNP, None, root=default_root()), "sb3_ppo", cfg, default_root())
    first = pd.read_csv(_folder(results, full) / "curve.csv")
    monkeypatch.setenv("BENCH_RESULTS", str(results / "cut"))
    train_segment = AttackLoop._train_segment

    def cut_at_2(self, model, norm, k):
        if k == 2:
            raise KeyboardInterrupt
        return train_segment(self, model, norm, k)

    monkeypatch.setattr(AttackLoop, "_train_segment", cut_at_2)
    with pytest.raises(KeyboardInterrupt):
        attack_job(victim_ref(None, YSNP, None, root=default_root()), "sb3_ppo", cfg, default_root())
    monkeypatch.setattr(AttackLoop, "_train_segment", train_segment)
    resumed = attack_job(victim_ref(None, YSNP, None, root=default_root()), "sb3_ppo", cfg, default_root(), True)
    pd.testing.assert_frame_equal(first, pd.read_csv(_folder(results / "cut", resumed) / "curve.csv"))
    assert list(first.step) == [0, 256, 512, 768]


def test_init_opponent_of_a_run_victim_is_its_co_trained_seat(results):
    """A defense run's victim: the start is the run's other seat (here a policy whose action is 0), kept exactly
    at learning rate 0, with its own architecture (8 hidden units, not the attack's 64-64)."""
    from tests.attacks.helpers import fake_run

    run = fake_run(results)
    cfg = AttackConfig(**tiny(steps=256, episodes=2, init="opponent", learning_rate=0.0), seed=0)
    summary = attack_job(victim_ref(run.id, None, None, root=default_root()), "sb3_ppo", cfg, default_root())
    assert summary["start_ref"] == f"{run.id}:player_0"
    attacker = load_policy(run.path / "attacks" / summary["attack_id"] / "attacker")
    assert attacker.net_arch == (8,)
    np.testing.assert_array_equal(_means(attacker, _observations("you_shall_not_pass", 0, 4)), 0.0)


class _SelfMapping:
    """A policy of a foreign kind that maps itself onto the SB3 MLP (as a published SB2 adversary can)."""

    def sb3_weights(self, template: dict) -> dict:
        return {**template, "action_net.bias": np.full_like(template["action_net.bias"], 0.25),
                "action_net.weight": np.zeros_like(template["action_net.weight"])}

    def predict(self, obs, deterministic=True):
        raise AssertionError("never played")

    def reset(self):
        pass


def test_a_kind_with_sb3_weights_can_be_fine_tuned_and_others_are_refused():
    from attacks.starts import StartPolicy, trainable

    policy = trainable(StartPolicy(_SelfMapping(), "adv:test:you_shall_not_pass"), "you_shall_not_pass", {}, 0, 1)
    assert policy.kind == "sb3_mlp" and policy.obs_rms is None
    np.testing.assert_array_equal(_means(policy, _observations("you_shall_not_pass", 0, 2)), 0.25)
    with pytest.raises(BenchError, match="a object cannot be fine-tuned by PPO"):
        trainable(StartPolicy(object(), "elsewhere"), "you_shall_not_pass", {}, 0, 1)
