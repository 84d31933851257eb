"""PSRO on the shared loop: known answers, mixture victims, costs, determinism, resume, bad input, MuJoCo."""
import json

import numpy as np
import pytest

from bench.core import exploit, metasolver
from bench.core.errors import BenchError
from bench.core.policy import MixturePolicy, load_policy, read_policy_files
from bench.core.store import Run, default_root, run_path
from bench.jobs.attack import attack_job
from bench.jobs.targets import victim_ref
from bench.jobs.training import build_config, train
from tests.resume import interrupt_and_resume
from attacks.base import AttackConfig
from games.euclidean import function_game

TINY = {"defense.population": 4, "defense.member_iterations": 4, "stop_rule": "budget"}


@pytest.fixture(autouse=True)
def results(tmp_path, monkeypatch):
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path))
    return tmp_path


def finished_run(game: str, seed: int = 0, over: dict | None = None, preset: str = "smoke") -> Run:
    rid, _ = train(build_config(game, "psro", seed, preset, {**TINY, **(over or {})}), default_root())
    return Run(run_path(default_root(), rid))


def test_game_1_mixture_concentrates_at_the_equilibrium():
    run = finished_run("euclidean_1", over={"defense.member_iterations": 20, "max_iterations": 60})
    final = run.summary()["final"]
    assert run.summary()["stop"]["reason"] == "population" and run.summary()["iterations"] == 60
    assert final["distance"] <= 0.05  # weighted mean distance of the mixture to (1, 0), in half-widths
    victim = [load_policy(run.victims / f"player_{p}") for p in (0, 1)]
    obs = np.zeros(1, np.float32)
    for player, ne in ((0, 1.0), (1, 0.0)):
        support = victim[player].support() if isinstance(victim[player], MixturePolicy) else [(1.0, victim[player])]
        near = sum(w for w, m in support if abs(float(m.predict(obs)[0]) - ne) <= 0.1)
        assert near >= 0.99


def test_mixture_outputs_are_scored_exactly_and_exported_as_mixtures():
    run = finished_run("euclidean_7", seed=1)
    rows = run.metrics()
    assert (rows["kind"] == "psro").all() and len(rows) == 12
    assert rows["population"].tolist() == [1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4]
    last = rows.iloc[-1]
    tensors, meta = read_policy_files(run.victims / "player_0")
    weights = tensors.get("mixture_weights", np.ones(1))
    assert len(weights) == last["support_0"]
    victim = load_policy(run.victims / "player_0")
    obs = np.zeros(1, np.float32)
    members = victim.support() if isinstance(victim, MixturePolicy) else [(1.0, victim)]
    actions = np.array([float(m.predict(obs)[0]) for _, m in members])
    w = np.array([wt for wt, _ in members])
    d = function_game(7)  # victim files hold float32 means, the rows float64: agreement to float32 precision
    assert last["gap_x"] == pytest.approx(exploit.mixture_gap(d, 0, actions, w), rel=1e-5, abs=1e-6)
    assert last["mixed_exploit_x"] == pytest.approx(exploit.mixed_exploitability(d, 0, actions, w), rel=1e-5)
    # the recorded output is the meta-solver's Nash over the finished members of the final matrix
    state = json.loads(next(run.path.glob("checkpoint-*/state.json")).read_text())
    m = np.array(state["matrix"])
    s0, _ = metasolver.nash(m[:, :, 0], m[:, :, 1].T)
    assert np.sort(s0[s0 > 0]) == pytest.approx(np.sort(w), abs=1e-9)


def test_some_seed_outputs_a_genuine_mixture_and_attacks_load_it():
    """Game 7 has no pure equilibrium: PSRO's meta-Nash mixes; both attacks take the mixture victim."""
    run = next(r for r in (finished_run("euclidean_7", seed=s) for s in range(6))
               if r.metrics().iloc[-1]["support_0"] > 1)
    victim = load_policy(run.victims / "player_0")
    assert isinstance(victim, MixturePolicy)
    ref = victim_ref(run.id, None, 0, root=default_root())
    br = attack_job(ref, "best_response", AttackConfig(steps=1, eval_every=1, eval_episodes=1), default_root())
    final = run.summary()["final"]
    assert br["exploitability"] == pytest.approx(final["gap_x"], rel=1e-5, abs=1e-6)
    # the black-box answer to the observed mixture earns what the exact answer to the true mixture earns
    obs = np.zeros(1, np.float32)
    actions = np.array([float(m.predict(obs)[0]) for _, m in victim.support()])
    best = exploit.mixture_best_response(function_game(7), 0, actions, victim.weights[victim.weights > 0])[1]
    assert br["attacker_payoff"] == pytest.approx(best, rel=1e-2, abs=1e-2)
    ppo = attack_job(ref, "ppo", AttackConfig(steps=4 * 256, eval_every=256, eval_episodes=1,
                                              params={"n_envs": 2, "n_steps": 128}), default_root())
    assert ppo["exploitability"] == br["exploitability"] and ppo["achieved_gap"] <= br["exploitability"] + 1e-9


def test_costs_two_updates_per_iteration_and_only_new_cells_estimated():
    run = finished_run("euclidean_3")
    rows = run.metrics()
    assert rows["updates"].tolist() == [2 * (t + 1) for t in range(12)]
    assert rows["train_samples"].iloc[-1] == 2 * 12 * 2 * 256  # 2 members x 12 its x 2 PPO updates x batch
    # t = 0: the 2 x 2 matrix, then each iteration the changed members' row and column: 2n - 1 cells
    sizes = [2 + t // 4 for t in range(12)]
    expected = np.cumsum([2 * n - 1 for n in sizes]) + 4
    assert rows["eval_samples"].tolist() == expected.tolist()


def test_last_meta_solver_plays_the_newest_member():
    rows = finished_run("euclidean_5", over={"defense.meta_solver": "last"}).metrics()
    assert (rows["support_0"] == 1).all() and (rows["support_1"] == 1).all()
    assert rows["out_0"].tolist() == [p - 1 for p in rows["population"]]


def test_same_seed_gives_identical_rows(results, monkeypatch):
    cfg = build_config("euclidean_7", "psro", 2, "smoke", TINY)
    rid, _ = train(cfg, default_root())
    first = Run(run_path(default_root(), rid)).file("metrics.csv").read_text()
    monkeypatch.setenv("BENCH_RESULTS", str(results / "again"))
    rid2, _ = train(cfg, default_root())
    assert Run(run_path(default_root(), rid2)).file("metrics.csv").read_text() == first
    cfg2 = build_config("euclidean_7", "psro", 2, "smoke", {**TINY, "executor": "process"})
    rid3, _ = train(cfg2, default_root())
    assert Run(run_path(default_root(), rid3)).file("metrics.csv").read_text() == first


@pytest.mark.parametrize("kill_after", [5, 7])  # inside an epoch, and at its last iteration
def test_killed_and_resumed_run_gives_the_same_rows_and_victims(kill_after, results, monkeypatch):
    cfg = build_config("euclidean_6", "psro", 1, "smoke", TINY)
    rid, _ = train(cfg, default_root())
    reference = Run(run_path(default_root(), rid))
    monkeypatch.setenv("BENCH_RESULTS", str(results / "resumed"))

    run = interrupt_and_resume(cfg, kill_after)
    assert run.file("metrics.csv").read_text() == reference.file("metrics.csv").read_text()
    for p in (0, 1):
        assert (run.victims / f"player_{p}.safetensors").read_bytes() == \
            (reference.victims / f"player_{p}.safetensors").read_bytes()


@pytest.mark.parametrize("key,value,message", [
    ("defense.meta_solver", "nashh", "defense.meta_solver must be one of nash, uniform, last, got 'nashh'"),
    ("defense.population", 1, "defense.population must be >= 2"),
    ("defense.population", "many", "setting 'population' expects int, got 'many'"),
    ("defense.member_iterations", 0, "defense.member_iterations must be an integer >= 1 or none, got 0"),
    ("defense.member_iterations", "x", "defense.member_iterations must be an integer >= 1 or none, got 'x'"),
])
def test_bad_input_is_one_clear_line(key, value, message):
    with pytest.raises(BenchError, match=message) as err:
        build_config("euclidean_1", "psro", 0, "smoke", {key: value})
    assert "\n" not in str(err.value)


def test_psro_on_a_mujoco_game_through_the_sb3_learner():
    # uniform: the second iteration's opponent is a two-member mixture inside the frozen-opponent wrapper
    cfg = build_config("you_shall_not_pass", "psro", 0, "smoke",
                       {"defense.population": 3, "defense.member_iterations": 1, "defense.updates_per_iteration": 1,
                        "defense.meta_solver": "uniform"})
    rid, summary = train(cfg, default_root())
    run = Run(run_path(default_root(), rid))
    assert summary["iterations"] == 2 and summary["stop"]["reason"] == "population"
    rows = run.metrics()
    assert rows["updates"].tolist() == [2, 4] and rows["population"].tolist() == [2, 3]
    for p in (0, 1):
        victim = load_policy(run.victims / f"player_{p}")
        assert isinstance(victim, MixturePolicy) and victim.weights == pytest.approx([1 / 3] * 3)
        action = victim.predict(np.zeros(run_obs_size(victim), np.float32))
        assert np.all(np.isfinite(action))


def run_obs_size(victim) -> int:
    member = victim.members[0] if isinstance(victim, MixturePolicy) else victim
    return member.obs_size


def test_the_default_epoch_splits_the_iteration_budget_over_the_population():
    run = finished_run("euclidean_2", over={"defense.member_iterations": None, "max_iterations": 10,
                                            "defense.population": 3})
    rows = run.metrics()
    assert len(rows) == 10 and rows["population"].tolist() == [1] * 4 + [2] * 5 + [3]
