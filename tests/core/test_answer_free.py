"""Nothing that trains, selects, stops or exports reads a game's known answer.

Every reference value of the Euclidean games (V_x, V_y and the reference points) is moved; the training
columns of every row, the number of iterations (the stop rule) and the exported victims must not change,
while the measurement columns (distance, convergence) do, which shows the perturbation reached the scorer.
"""
import os
from pathlib import Path

import pytest

from bench.core.exec import worker_pool
from bench.core.errors import BenchError
from bench.core.policy import read_policy_files
from bench.core.store import Run, default_root, run_path
from bench.jobs.training import build_config, train
from defenses import DEFENSES
from games import euclidean
from tests.core.answer_moves import moved_table

ROOT = Path(__file__).resolve().parents[2]
SITE = ROOT / "tests" / "site"

MEASURED = ("distance", "gap_x", "gap_y", "in_tol")
"""Columns computed against the answer: they may differ; every other column is a training decision."""


def _train(game: str, defense: str, root, monkeypatch) -> tuple[list[dict], dict, dict]:
    monkeypatch.setenv("BENCH_RESULTS", str(root))
    # SP-A3C's workers: spawned, fresh interpreters (a forked one would inherit the patched table anyway)
    monkeypatch.setattr(worker_pool, "start_method", lambda: "spawn")
    cfg = build_config(game, defense, 1, "smoke", {"max_iterations": 40, "learner.a3c_workers": 1,
                                                    "stop_patience": 5, "stop_tol": 0.2})
    rid, summary = train(cfg, default_root())
    run = Run(run_path(default_root(), rid))
    rows = run.metrics().to_dict("records")
    victims = {p: {k: v.tolist() for k, v in read_policy_files(run.victims / f"player_{p}")[0].items()}
               for p in (0, 1)}  # every tensor: a mixture victim (PSRO) holds its members and weights
    return rows, summary, victims


def _perturb(monkeypatch) -> None:
    """Move the reference values here and, through the ``tests/site`` start-up hook, in every process this one
    starts: SP-A3C's spawned workers build their games from the table in their own interpreter."""
    for gid, moved in moved_table().items():
        monkeypatch.setitem(euclidean.FUNCTION_GAMES, gid, moved)
    hooks = [h for h in os.environ.get("BENCH_SITE_HOOKS", "").split(",") if h]
    monkeypatch.setenv("BENCH_SITE_HOOKS", ",".join([*hooks, "tests.core.answer_moves:move_answers"]))
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(SITE), str(ROOT), os.environ.get("PYTHONPATH", "")]))


def _training_columns(row: dict) -> dict:
    return {k: v for k, v in row.items() if not k.endswith(MEASURED) and k not in ("wall_s", "train_s", "eval_s")}


@pytest.mark.parametrize("defense", DEFENSES.names())
@pytest.mark.parametrize("game", ["euclidean_1", "euclidean_3", "euclidean_6"])
def test_moving_the_answer_changes_no_training_row(game, defense, tmp_path, monkeypatch):
    rows, summary, victims = _train(game, defense, tmp_path / "true", monkeypatch)
    _perturb(monkeypatch)
    moved_rows, moved_summary, moved_victims = _train(game, defense, tmp_path / "moved", monkeypatch)
    assert [_training_columns(r) for r in moved_rows] == [_training_columns(r) for r in rows]
    assert moved_summary["stop"] == summary["stop"] and moved_victims == victims
    assert [r["distance"] for r in moved_rows] != [r["distance"] for r in rows]  # the scorer did see the move


def _v_x_seen_by_a_spawned_process(conn) -> None:
    from games import euclidean as seen

    conn.send(seen.FUNCTION_GAMES[1].v_x)


def test_spawned_processes_see_the_moved_answers(monkeypatch):
    """What SP-A3C's workers read: the moved table, not the module's own (a spawned child imports afresh)."""
    import multiprocessing as mp

    true_v_x = euclidean.FUNCTION_GAMES[1].v_x
    _perturb(monkeypatch)
    ctx = mp.get_context("spawn")
    parent, child = ctx.Pipe()
    proc = ctx.Process(target=_v_x_seen_by_a_spawned_process, args=(child,))
    proc.start()
    seen = parent.recv()
    proc.join(timeout=60)
    assert seen == true_v_x + 3 == euclidean.FUNCTION_GAMES[1].v_x


def test_the_stop_rule_can_fire_in_these_runs(tmp_path, monkeypatch):
    """The test above is only meaningful if stopping happens inside it."""
    rows, summary, _ = _train("euclidean_1", "patrol", tmp_path, monkeypatch)
    assert summary["stop"]["reason"] == "stable" and len(rows) < 40


def test_win_payoffs_are_refused_on_euclidean_games():
    with pytest.raises(BenchError, match="known answer"):
        build_config("euclidean_3", "patrol", 0, "smoke", {"payoff": "win"})
