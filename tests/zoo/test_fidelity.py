"""A tiny fidelity run: every number is produced, files are written, seeding is worker-independent."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from typer.testing import CliRunner

from bench.zoo.cli import zoo_app
from bench.zoo.fidelity import OBS_BLOCKS, feature_names, measure, run_game
from tests.zoo import SPEC_SIZES, require_game, zoo_file


def test_block_tables_match_spec_sizes() -> None:
    for game, (d, _) in SPEC_SIZES.items():
        assert sum(n for _, n in OBS_BLOCKS[game]) == d == len(feature_names(game))


def test_tiny_fidelity_cli(tmp_path: Path) -> None:
    for g in ("sumo_ants", "you_shall_not_pass"):
        require_game(g)
    zoo_file("sumo__ants__agent_parameters-v1.npy")
    result = CliRunner().invoke(zoo_app, ["fidelity", "--episodes", "2", "--games", "sumo_ants",
                                          "--games", "you_shall_not_pass", "--max-cycles", "15",
                                          "--workers", "1", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    df = pd.read_csv(tmp_path / "fidelity.csv")
    assert len(df) == 4 and set(df.game) == {"sumo_ants", "you_shall_not_pass"}
    assert ((df.win + df.loss + df.tie).round(9) == 1).all() and (df.mean_length <= 15).all()
    assert df.obs_max_dz.notna().all() and (df.obs_max_dz >= df.obs_mean_dz).all()
    md = (tmp_path / "fidelity.md").read_text()
    assert "## sumo_ants" in md and "Worst features" in md and "bench zoo fidelity" in md


def test_results_do_not_depend_on_worker_count() -> None:
    require_game("sumo_ants")
    zoo_file("sumo__ants__agent_parameters-v1.npy")
    one = run_game("sumo_ants", 2, seed=1, game_kwargs={"max_cycles": 10}, workers=1)
    two = run_game("sumo_ants", 2, seed=1, game_kwargs={"max_cycles": 10}, workers=2)
    assert one.episodes == two.episodes
    assert np.allclose(one.obs_sum, two.obs_sum, rtol=1e-12)  # summation order differs


def test_measure_rejects_unknown_game() -> None:
    import pytest

    from bench.core.errors import BenchError

    with pytest.raises(BenchError, match="no zoo agents"):
        measure(["chess"], 2)


def test_legacy_mass_option_runs_the_games_with_the_trained_masses(tmp_path: Path) -> None:
    require_game("you_shall_not_pass")
    zoo_file("you-shall-not-pass__agent1_parameters-v1.npy")
    result = CliRunner().invoke(zoo_app, ["fidelity", "--episodes", "1", "--games", "you_shall_not_pass",
                                          "--max-cycles", "5", "--workers", "1", "--legacy-mass",
                                          "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    df = pd.read_csv(tmp_path / "fidelity.csv")
    assert len(df) == 2 and set(df.masses) == {"legacy"}
    md = (tmp_path / "fidelity.md").read_text()
    assert "## you_shall_not_pass (legacy_mass=True" in md
    # cinert entry 9 is the body mass: with legacy masses the port's equals the stored one
    pairs = [p.split("->") for line in md.splitlines() if line.startswith("Body masses")
             for p in line.split(": ", 1)[1].rstrip(".").split(", ")]
    assert len(pairs) == 26 and all(a == b for a, b in pairs)


def test_measure_rejects_unknown_mass_mode() -> None:
    import pytest

    from bench.core.errors import BenchError

    with pytest.raises(BenchError, match="--masses"):
        measure(["sumo_ants"], 1, masses=("stored",))
