"""A tiny fidelity run: every number is produced, files are written, seeding is worker-independent."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from bench.core.errors import BenchError
from bench.cli.zoo import zoo_app
from bench.zoo.fidelity import OBS_BLOCKS, Job, feature_names, measure, plan, run_game
from tests.zoo import SPEC_SIZES, require_game, zoo_file


def test_block_tables_match_spec_sizes() -> None:
    for game, (d, _) in SPEC_SIZES.items():
        assert sum(n for _, n in OBS_BLOCKS[game]) == d == len(feature_names(game))


def test_tiny_fidelity_cli(tmp_path: Path) -> None:
    for g in ("sumo_humans", "you_shall_not_pass"):
        require_game(g)
    zoo_file("sumo__humans__agent_parameters-v1.npy")
    result = CliRunner().invoke(zoo_app, ["fidelity", "--episodes", "2", "--other-episodes", "1", "--games",
                                          "sumo_humans", "--games", "you_shall_not_pass", "--max-cycles", "15",
                                          "--versions", "1,2", "--workers", "1", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    df = pd.read_csv(tmp_path / "fidelity.csv")
    # sumo_humans v1, v1 swapped, v2, v2 swapped; you_shall_not_pass has v1 only; two seats each
    assert len(df) == 10 and set(df.game) == {"sumo_humans", "you_shall_not_pass"}
    assert set(df.physics) == {"mujoco131"}
    assert ((df.win + df.loss + df.tie).round(9) == 1).all() and (df.mean_length <= 15).all()
    assert ((df.win_lo <= df.win) & (df.win <= df.win_hi)).all()
    humans = df[df.game == "sumo_humans"]
    assert humans.value_pre_contact.notna().all() and set(humans.episodes) == {1, 2}
    swapped = humans[humans.swap_sides]
    assert set(zip(swapped.seat, swapped.start_side)) == {(0, "+x"), (1, "-x")}
    plain = df[~df.swap_sides]
    assert plain.obs_max_dz.notna().all() and (plain.obs_max_dz >= plain.obs_mean_dz).all()
    md = (tmp_path / "fidelity.md").read_text()
    assert "## sumo_humans" in md and "seat asymmetry" in md and "bench zoo fidelity" in md and "seed 0" in md


def test_results_do_not_depend_on_worker_count() -> None:
    require_game("sumo_ants")
    zoo_file("sumo__ants__agent_parameters-v1.npy")
    one = run_game("sumo_ants", 2, seed=1, game_kwargs={"max_cycles": 10}, workers=1)
    two = run_game("sumo_ants", 2, seed=1, game_kwargs={"max_cycles": 10}, workers=2)
    assert one.episodes == two.episodes
    assert np.allclose(one.obs_sum, two.obs_sum, rtol=1e-12)  # summation order differs


def test_plan_covers_every_version_and_swaps_only_sumo_humans() -> None:
    jobs = plan(["sumo_ants", "sumo_humans", "kick_and_defend"], 500, 200, None, ("mujoco131",), True)
    assert [(j.game, j.version, j.swap_sides) for j in jobs if j.episodes == 500] == [
        ("sumo_ants", 1, False), ("sumo_humans", 1, False), ("sumo_humans", 1, True), ("kick_and_defend", 1, False)]
    assert len(jobs) == 4 + 3 + 2 * 2 + 2 and all(j.physics == "mujoco131" for j in jobs)


def test_bad_input_is_one_line() -> None:
    with pytest.raises(BenchError, match="no zoo agents"):
        measure(["chess"], 2)
    with pytest.raises(BenchError, match="--physics"):
        plan(["sumo_ants"], 1, 1, None, ("mujoco2",), False)
    result = CliRunner().invoke(zoo_app, ["fidelity", "--versions", "one"])
    assert result.exit_code != 0 and "--versions must be" in str(result.exception)


def test_job_labels_say_the_physics_and_sides() -> None:
    assert Job("sumo_humans", 2, 5, "mujoco4", True).label == "sumo_humans v2 vs v2 (mujoco4, sides swapped)"
