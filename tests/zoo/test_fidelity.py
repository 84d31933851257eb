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


def test_stored_masses_diagnostic_sets_the_trained_masses() -> None:
    import games
    from bench.zoo.fidelity import apply_stored_masses, stored_stats

    require_game("you_shall_not_pass")
    zoo_file("you-shall-not-pass__agent1_parameters-v1.npy")
    env = games.make("you_shall_not_pass")
    apply_stored_masses(env, "you_shall_not_pass", 1)
    names = feature_names("you_shall_not_pass")
    idx = [i for i, n in enumerate(names) if n.startswith("cinert[") and n.endswith(".9]")]
    for seat in (0, 1):
        stored = stored_stats("you_shall_not_pass", seat, 1)[0][idx]
        assert np.allclose(env.model.body_mass[env.ix[seat].bodies], stored)
        obs, _ = env.reset(seed=0)
        assert np.allclose(obs[f"player_{seat}"][idx], stored, atol=1e-6)
