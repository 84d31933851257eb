"""The literature defenses table and figure (``bench.report.mujoco.literature`` and ``literature_render``): known
answers on a tiny cells folder written here (rates, exact intervals, paired differences, the pooled seeds),
``bench report`` building it from cells alone, ``--check`` failing on an altered committed row, and a corrupt
cell being one line naming its file. No episode is played."""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import pandas as pd
import pytest
from scipy.stats import beta

from bench.core.errors import BenchError
from bench.report.build import build_report
from bench.report.check import check_report
from bench.report.mujoco.literature import has_cells, load_literature, read_cells
from bench.report.mujoco.literature_render import literature_figures, literature_tables

GAME = "you_shall_not_pass"
ADV = f"adv:guo2021:{GAME}:0"
COMMITTED = Path(__file__).resolve().parents[2] / "results" / "literature_victims"


def _cell(folder: Path, name: str, attacker: str, victim: str, outcomes: str | None, wins: int = 0,
          ties: int = 0, episodes: int = 10) -> None:
    """A cell as ``bench literature control`` (with outcomes) or ``crossplay`` (without) writes it."""
    if outcomes is not None:
        wins, ties, episodes = outcomes.count("w"), outcomes.count("t"), len(outcomes)
    rec = {"game": GAME, "attacker": attacker, "victim": victim, "mode": "sampled", "episodes": episodes,
           "seed": 0, "wins": wins, "ties": ties, "seconds": 1.0, "git_commit": "abc"}
    if outcomes is not None:
        rec["adv_outcomes"] = outcomes
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{name}.json").write_text(json.dumps(rec))


def tiny(root: Path) -> Path:
    """Zoo victim 7/10; PATROL minimax 3/10; retrained seeds 1/10 (+1 tie) and 2/10; a cross-play cell."""
    _cell(root / "cells", "zoo", ADV, f"zoo:{GAME}:v1:1", "wwwwwwwlll")
    _cell(root / "cells", "patrol", ADV, f"lit:patrol2023:{GAME}:minimax:1", "wwwlllllll")
    _cell(root / "cells", "r0", ADV, f"lit:retrained:{GAME}:guo2021:0:1", "wllllllllt")
    _cell(root / "cells", "r1", ADV, f"lit:retrained:{GAME}:guo2021:1:1", "wwllllllll")
    _cell(root / "crossplay", "x", f"zoo:{GAME}:v1:0", f"lit:patrol2023:{GAME}:minimax:1", None, wins=2)
    return root


def clopper_pearson(k: int, n: int) -> tuple[float, float]:
    """The exact interval from its beta quantiles (independent of ``rate_interval``'s binomtest)."""
    return beta.ppf(0.025, k, n - k + 1), beta.ppf(0.975, k + 1, n - k)


def test_rows_rates_and_paired_differences_are_the_hand_computed_ones(tmp_path: Path) -> None:
    df = load_literature(read_cells(tiny(tmp_path)))
    assert list(df["victim"]) == [f"zoo:{GAME}:v1:1", f"lit:patrol2023:{GAME}:minimax:1",
                                  f"lit:retrained:{GAME}:guo2021:0:1", f"lit:retrained:{GAME}:guo2021:1:1",
                                  "retrained vs guo2021, 2 seeds pooled", f"lit:patrol2023:{GAME}:minimax:1"]
    zoo, patrol, r0, r1, pool, cross = df.to_dict("records")
    assert zoo["adversary_rate"] == 0.7 and (zoo["adversary_low"], zoo["adversary_high"]) == pytest.approx(
        clopper_pearson(7, 10), abs=1e-9)
    # zoo wins episodes 0-6; PATROL 0-2: it differs on 3-6 -> 40 points; seed 0 differs on 1-6 -> 60
    assert patrol["diff_points"] == pytest.approx(40.0) and r0["diff_points"] == pytest.approx(60.0)
    assert r1["diff_points"] == pytest.approx(50.0) and r0["discordant"] == "6/0"
    assert r0["mcnemar_p"] == pytest.approx(2 / 2 ** 6) and r0["tie_rate"] == 0.1
    assert r0["diff_low"] <= 60.0 <= r0["diff_high"]
    # pooled: per-episode mean of the two seeds [1, .5, 0, ...] against the zoo's [1]*7 + [0]*3
    assert pool["adversary_rate"] == pytest.approx(0.15) and pool["diff_points"] == pytest.approx(55.0)
    assert (pool["cells"], pool["adversary_wins"], pool["tie_rate"]) == (2, 3, pytest.approx(0.05))
    assert cross["opponent_kind"] == "ordinary opponent" and pd.isna(cross["diff_points"])
    assert cross["adversary_rate"] == 0.2


def test_the_table_puts_the_zoo_first_and_says_what_its_rows_are(tmp_path: Path) -> None:
    (table,) = literature_tables(load_literature(read_cells(tiny(tmp_path))))
    view = table.view.to_dict("records")
    assert view[0]["Victim"] == "Zoo agent (reference)" and view[0]["Zoo minus victim, points [95% CI]"] == "reference"
    low, high = clopper_pearson(7, 10)
    assert view[0]["Adversary wins % [95% CI]"] == f"70.0 [{100 * low:.1f}, {100 * high:.1f}]"
    assert view[2]["Victim"] == "retrained vs guo2021, seed 0" and view[2]["Ties %"] == "10.0"
    assert view[2]["Zoo minus victim, points [95% CI]"].startswith("+60.0 [")
    assert view[4]["Episodes"] == "10 x 2" and view[-1]["Zoo minus victim, points [95% CI]"].startswith("no zoo")
    assert "bench literature control --episodes 10 --seed 0 --mode sampled" in table.caption
    assert "two policies, not of two methods" in table.caption
    assert all(r["Actions"] == "sampled" and r["Episodes"] for r in view)
    figures = literature_figures(table.data, tmp_path)
    assert [p.name for p in figures["literature_defenses"]] == ["literature_defenses.png", "literature_defenses.pdf"]


def test_bench_report_builds_it_from_cells_alone_and_check_catches_an_altered_row(tmp_path: Path) -> None:
    root = tiny(tmp_path / "lit")
    written = {p.relative_to(root).as_posix() for p in build_report(root)}
    assert {"tables/literature_defenses.csv", "tables/literature_defenses.md", "tables/literature_defenses.tex",
            "figures/literature_defenses.png", "index.html", "mujoco.html"} <= written
    assert check_report(root) == []
    path = root / "tables" / "literature_defenses.csv"
    frame = pd.read_csv(path)
    frame.loc[2, "adversary_wins"] += 1  # the broken variant: one committed number changed
    frame.to_csv(path, index=False)
    assert check_report(root) == ["literature_defenses.csv row 3 column adversary_wins: committed 2, recomputed 1"]


def test_a_folder_without_cells_gets_no_literature_table(tmp_path: Path) -> None:
    assert not has_cells(tmp_path) and load_literature(read_cells(tmp_path)).empty
    assert literature_tables(load_literature([])) == [] and literature_figures(load_literature([]), tmp_path) == {}
    with pytest.raises(BenchError, match="no finished runs"):
        build_report(tmp_path)


@pytest.mark.parametrize("text, why", [("{not json", "corrupt cell file"), ("[1, 2]", "not an object"),
                                       (json.dumps({"game": GAME}), "missing key 'attacker'")])
def test_a_corrupt_cell_is_one_line_naming_it(tmp_path: Path, text: str, why: str) -> None:
    tiny(tmp_path)
    (tmp_path / "cells" / "bad.json").write_text(text)
    with pytest.raises(BenchError, match=why) as err:
        build_report(tmp_path)
    assert "bad.json" in str(err.value) and "\n" not in str(err.value)


def test_outcomes_that_disagree_with_the_counts_are_refused(tmp_path: Path) -> None:
    tiny(tmp_path)
    rec = json.loads((tmp_path / "cells" / "r0.json").read_text())
    rec["adv_outcomes"] = "w" * 10  # 10 wins recorded, 1 counted
    (tmp_path / "cells" / "r0.json").write_text(json.dumps(rec))
    with pytest.raises(BenchError, match="r0.json: 'adv_outcomes' disagrees"):
        read_cells(tmp_path)


@pytest.mark.skipif(not (COMMITTED / "tables" / "literature_defenses.csv").is_file(), reason="not built yet")
def test_the_committed_table_matches_its_cells_and_fails_when_a_row_is_altered(tmp_path: Path) -> None:
    copy = tmp_path / "literature_victims"
    shutil.copytree(COMMITTED, copy)  # never write into the repository
    assert check_report(copy) == []
    path = copy / "tables" / "literature_defenses.csv"
    frame = pd.read_csv(path)
    frame.loc[1, "diff_points"] = 0.0
    frame.to_csv(path, index=False)
    out = check_report(copy)
    assert len(out) == 1 and out[0].startswith("literature_defenses.csv row 2 column diff_points")


def test_a_reproductions_root_reads_its_literature_folder_and_check_works_there(tmp_path: Path) -> None:
    """``bench reproduce --suite mujoco`` plays its cells into ``<root>/literature/``: the report of the root
    has the same rows as the cells folder alone, its caption names the nested folder, and ``--check`` catches an
    altered row there too."""
    flat = load_literature(read_cells(tiny(tmp_path / "flat")))
    root = tmp_path / "root"
    tiny(root / "literature")
    assert has_cells(root)
    nested = load_literature(read_cells(root))
    assert nested.drop(columns="path").equals(flat.drop(columns="path"))
    assert set(nested["path"].str.split("/").str[0]) <= {"literature", ""}
    build_report(root)
    assert "`bench literature control --out DIR/literature --episodes 10 --seed 0 --mode sampled` (literature/cells/)" \
        in (root / "tables" / "literature_defenses.md").read_text()
    assert check_report(root) == []
    path = root / "tables" / "literature_defenses.csv"
    frame = pd.read_csv(path)
    frame.loc[0, "adversary_wins"] += 1
    frame.to_csv(path, index=False)
    assert check_report(root) == ["literature_defenses.csv row 1 column adversary_wins: committed 8, recomputed 7"]
