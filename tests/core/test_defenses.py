"""Every defense on every Euclidean game (smoke budget), determinism, resume, and executor equivalence."""
import pytest

import games
from bench.core.policy import read_policy_files
from bench.core.store import Run, default_root, run_path
from bench.jobs.training import build_config, run_id, train
from defenses import DEFENSES
from tests.resume import interrupt_and_resume

EUCLIDEAN = sorted(g for g, s in games.all_specs().items() if s.family == "euclidean")
FAST = {"max_iterations": 12, "learner.a3c_workers": 1}


@pytest.fixture(autouse=True)
def results(tmp_path, monkeypatch):
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path))
    return tmp_path


def _converged_at(metrics, cfg) -> tuple[bool, int | None]:
    """Convergence recounted from the rows' distances: the iteration completing the first streak of
    ``convergence_patience`` rows within ``convergence_tol`` (docs/definitions.md, "Convergence")."""
    streak = 0
    for i, distance in enumerate(metrics["distance"]):
        streak = streak + 1 if distance <= cfg.convergence_tol else 0
        if streak == cfg.convergence_patience:
            return True, i
    return False, None


@pytest.mark.parametrize("defense", DEFENSES.names())
@pytest.mark.parametrize("game", EUCLIDEAN)
def test_every_defense_runs_on_every_game_and_exports_victims(defense, game):
    cfg = build_config(game, defense, 0, "smoke", FAST)
    rid, summary = train(cfg, default_root())
    run = Run(run_path(default_root(), rid))
    assert summary["iterations"] == len(run.metrics()) <= 12
    assert (summary["converged"], summary["converged_at"]) == _converged_at(run.metrics(), cfg)
    for player in (0, 1):
        tensors, meta = read_policy_files(run.victims / f"player_{player}")
        if meta["kind"] == "mixture":  # PSRO's output: members' tensors under member_<i>/, and the weights
            members = len(meta["members"])
            assert tensors["mixture_weights"].shape == (members,) and members >= 2
            assert set(tensors) == {"mixture_weights"} | {f"member_{i}/{k}" for i in range(members)
                                                         for k in ("mean", "log_std")}
        else:
            assert set(tensors) == {"mean", "log_std"} and tensors["mean"].shape == (1,)
        assert (meta["game"], meta["player"], meta["defense"], meta["seed"]) == (game, player, defense, 0)
    metrics = run.metrics()
    assert (metrics["updates"].diff().dropna() > 0).all()
    assert {"distance", "gap_x", "gap_y", "in_tol", "train_samples", "eval_samples"} <= set(metrics.columns)


@pytest.mark.parametrize("defense", DEFENSES.names())
def test_same_seed_gives_identical_rows(defense, results, monkeypatch):
    cfg = build_config("euclidean_5", defense, 3, "smoke", {**FAST, "stop_rule": "budget"})
    rid, _ = train(cfg, default_root())
    first = Run(run_path(default_root(), rid)).file("metrics.csv").read_text()
    monkeypatch.setenv("BENCH_RESULTS", str(results / "again"))
    rid2, _ = train(cfg, default_root())
    assert Run(run_path(default_root(), rid2)).file("metrics.csv").read_text() == first


def test_patrol_and_mmfatrol_costs_follow_the_schedule():
    over = {"max_iterations": 25, "stop_rule": "budget", "defense.window": 5}
    _, patrol = train(build_config("euclidean_1", "patrol", 0, "smoke", over), default_root())
    _, mm = train(build_config("euclidean_1", "mmfatrol", 0, "smoke", over), default_root())
    assert patrol["final"]["updates"] == 25 * 2 * 4
    # windows of 5 with a = 1, no limit: fulls at t = 0..4 | 5, 7, 9 | 10, 13 | 15, 19 | 20 -> 13 full, 12 minimax
    assert mm["final"]["updates"] == 13 * 8 + 12 * 2


@pytest.mark.parametrize("defense", ["mmfatrol", "sp"])
def test_killed_and_resumed_run_gives_the_same_rows(defense, results, monkeypatch):
    over = {"max_iterations": 30, "stop_rule": "budget", "defense.window": 5, "defense.opponent": "random"}
    cfg = build_config("euclidean_2", defense, 1, "smoke", over)
    rid, _ = train(cfg, default_root())
    reference = Run(run_path(default_root(), rid)).file("metrics.csv").read_text()

    monkeypatch.setenv("BENCH_RESULTS", str(results / "resumed"))

    def tear(run: Run) -> None:
        with open(run.file("rows.jsonl"), "a") as fh:
            fh.write('{"torn line')  # a kill in the middle of a write

    run = interrupt_and_resume(cfg, 13, tear)
    assert run.file("metrics.csv").read_text() == reference


def test_process_executor_matches_serial(results, monkeypatch):
    base = {"max_iterations": 8, "stop_rule": "budget"}
    rid, _ = train(build_config("euclidean_3", "patrol", 2, "smoke", base), default_root())
    serial = Run(run_path(default_root(), rid)).file("metrics.csv").read_text()
    cfg = build_config("euclidean_3", "patrol", 2, "smoke", {**base, "executor": "process"})
    rid2, _ = train(cfg, default_root())
    assert rid2 != rid and Run(run_path(default_root(), rid2)).file("metrics.csv").read_text() == serial


def test_run_id_names_game_defense_k_and_seed():
    cfg = build_config("euclidean_1", "sp", 4, "smoke", {})
    assert run_id(cfg).startswith("euclidean_1__sp__K1__s4__")
