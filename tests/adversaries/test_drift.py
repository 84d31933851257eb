"""``bench adversaries drift``: the port's observations against an adversary's stored training statistics.

Known answers on synthetic data for the arithmetic, then a real Sumo adversary in its trained seat and in the
other seat: the other seat (a deliberately wrong layout) must show the large drift a seat error would give."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from bench.adversaries.drift import measure, stats
from bench.zoo.fidelity import block_of
from tests.adversaries import convert_shared


def test_stats_are_zero_for_the_stored_distribution_and_see_a_shifted_block() -> None:
    rng = np.random.default_rng(0)
    d = 137
    mean, var = rng.normal(size=d), rng.uniform(0.5, 2.0, size=d)
    port = mean + rng.standard_normal((4000, d)) * np.sqrt(var)
    port = (port - port.mean(0)) + mean  # exactly the stored means
    row = stats("sumo_ants", port, mean, var)
    assert row["max_abs_dz"] < 1e-9
    shifted = port.copy()
    rel = np.array(block_of("sumo_ants")) == "opp_rel_xy"
    shifted[:, rel] += 2 * np.sqrt(var[rel])  # the block moved by 2 stored stds
    row = stats("sumo_ants", shifted, mean, var)
    assert row["dz[opp_rel_xy]"] == pytest.approx(2.0, rel=1e-6) and row["dz[qpos]"] < 1e-9
    assert "opp_rel_xy" in row["worst"]


def test_elapsed_is_read_from_the_steps_left_feature() -> None:
    mean, var = np.zeros(137), np.ones(137)
    mean[-1], var[-1] = 456.0, 45.0 ** 2
    port = np.zeros((3, 137))
    port[:, -1] = [490.0, 480.0, 470.0]  # elapsed 10, 20, 30
    row = stats("sumo_ants", port, mean, var)
    assert row["elapsed_train"] == "44.0 ± 45.0" and row["elapsed_port"].startswith("20.0 ± 8.2")


def test_the_wrong_seat_drifts_and_the_trained_seat_does_not(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("BENCH_ADV_DIR", str(convert_shared(tmp_path / "adv", [("guo2021", "sumo_ants")])))
    df = measure(["sumo_ants"], ["guo2021"], 2, 0).set_index("control")
    assert df.loc[True, "dz[opp_rel_xy]"] > 1.5 > df.loc[False, "dz[opp_rel_xy]"]
    assert set(df.loc[False, ["win_share", "tie_share", "loss_share"]].round(6)) <= {0.0, 0.5, 1.0}


def test_the_command_writes_both_files_and_refuses_bad_input(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                             capsys: pytest.CaptureFixture[str]) -> None:
    from bench.cli.app import app, main

    monkeypatch.setenv("BENCH_ADV_DIR", str(convert_shared(tmp_path / "adv", [("guo2021", "sumo_ants")])))
    runner = CliRunner()
    ok = runner.invoke(app, ["adversaries", "drift", "--episodes", "1", "--games", "sumo_ants", "--sources",
                             "guo2021", "--out", str(tmp_path / "o")])
    assert ok.exit_code == 0, ok.output
    assert "guo2021 | sumo_ants | 1 |" in (tmp_path / "o" / "drift.md").read_text()
    monkeypatch.setattr(sys, "argv", ["bench", "adversaries", "drift", "--games", "chess", "--out", str(tmp_path / "b")])
    with pytest.raises(SystemExit) as ex:
        main()
    err = capsys.readouterr().err
    assert ex.value.code == 1 and err.count("\n") == 1 and "no published adversaries" in err, err
    assert not (tmp_path / "b").exists()
