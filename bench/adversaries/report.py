"""The fidelity report of the published adversaries: ``fidelity.csv`` rendered as Markdown.

Every adversary cell is paired with the baseline cell on the same episode seeds (the zoo agent of the victim's
version in the adversary's seat); the difference of the two win rates is in points. Rates are over all
episodes, with exact (Clopper-Pearson) 95% intervals; ties and the victim's wins are shown beside them,
because in the Sumo games a fall before contact is the faller's loss but only a tie for the other.

The non-loss rate (wins + ties) is the second criterion. Sumo and KickAndDefend are general-sum with draws: an
adversary that reaches the timeout without being pushed out or falling denies the victim its win, and in this
port the Sumo adversaries do that far more often than they win (``drift.md`` shows they play as they did in
training). So each row gives both rates and both differences from the zoo opponent on the same seeds.
"""
from __future__ import annotations

import datetime as _dt
from pathlib import Path
from typing import Sequence

import pandas as pd

from bench.adversaries.catalog import CITATIONS, game_entry
from bench.adversaries.fidelity import BASELINE, KEY, plan

PAIR = [k for k in KEY if k != "source"]


def paired(df: pd.DataFrame) -> pd.DataFrame:
    """Adversary rows with their baseline's counts beside them (``base_*``) and the difference in points."""
    df = df.assign(machine=machine_keys(df))
    base = df[df["source"] == BASELINE][PAIR + ["wins", "ties", "win_rate", "ci_low", "ci_high", "machine"]]
    adv = df[df["source"] != BASELINE]
    out = adv.merge(base.add_prefix("base_").rename(columns={f"base_{k}": k for k in PAIR}), on=PAIR, how="left")
    out["diff_points"] = 100 * (out["win_rate"] - out["base_win_rate"])
    out["same_machine"] = out["base_machine"].isna() | (out["machine"] == out["base_machine"])
    for prefix in ("", "base_"):
        counts = out[f"{prefix}wins"] + out[f"{prefix}ties"]
        stats = [_interval(c, n) for c, n in zip(counts, out["episodes"])]
        out[[f"{prefix}nonloss", f"{prefix}nonloss_low", f"{prefix}nonloss_high"]] = pd.DataFrame(
            stats, index=out.index, columns=["r", "lo", "hi"])
    out["nonloss_diff_points"] = 100 * (out["nonloss"] - out["base_nonloss"])
    return out


def _interval(successes: float, n: float) -> tuple[float, float, float]:
    """Rate and exact 95% interval; NaN where the cell (or its baseline) is missing."""
    from bench.core.outcomes import rate_interval

    if pd.isna(successes) or pd.isna(n) or n <= 0:
        return float("nan"), float("nan"), float("nan")
    return rate_interval(int(successes), int(n))


def _pct(rate: float, low: float, high: float) -> str:
    if pd.isna(rate):
        return "not run"
    return f"{100 * rate:.1f} [{100 * low:.1f}, {100 * high:.1f}]"


def table(rows: pd.DataFrame) -> list[str]:
    lines = ["| adversary | seat | victim | actions | episodes | adversary wins % [95% CI] | ties % | victim wins % "
             "| zoo opponent wins % [95% CI] (same seeds) | difference (points) | adversary non-loss % [95% CI] "
             "| zoo opponent non-loss % [95% CI] | non-loss difference (points) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows.itertuples():
        trained = " (trained)" if (r.adv_seat == game_entry(r.game).seat
                                   and r.victim_version == game_entry(r.game).victim_version) else ""
        diff = "" if pd.isna(r.diff_points) else f"{r.diff_points:+.1f}"
        nl_diff = "" if pd.isna(r.nonloss_diff_points) else f"{r.nonloss_diff_points:+.1f}"
        lines.append(f"| {r.source} | {r.adv_seat} | zoo v{r.victim_version}{trained} | {r.mode} | {r.episodes} | "
                     f"{_pct(r.win_rate, r.ci_low, r.ci_high)} | {100 * r.ties / r.episodes:.1f} | "
                     f"{100 * r.victim_wins / r.episodes:.1f} | "
                     f"{_pct(r.base_win_rate, r.base_ci_low, r.base_ci_high)}{'' if r.same_machine else ' †'} | "
                     f"{diff} | "
                     f"{_pct(r.nonloss, r.nonloss_low, r.nonloss_high)} | "
                     f"{_pct(r.base_nonloss, r.base_nonloss_low, r.base_nonloss_high)} | {nl_diff} |")
    return lines


def missing(df: pd.DataFrame, games_: Sequence[str], sources: Sequence[str], modes: Sequence[str], episodes: int,
            seed: int) -> list[str]:
    """Planned cells not in ``df``, one line each."""
    done = {tuple(r) for r in df[list(KEY)].itertuples(index=False, name=None)}
    return [f"{c.source} {c.game} seat {c.adv_seat} vs zoo v{c.victim_version} ({c.mode})"
            for c in plan(games_, sources, modes, episodes, seed) if c.key() not in done]


def machine_keys(df: pd.DataFrame) -> pd.Series:
    """Each row's ``<CPU model>, MuJoCo <version>``, or ``not recorded`` for rows from before those columns."""
    cols = [c for c in ("cpu_model", "mujoco") if c in df.columns]
    if len(cols) < 2:
        return pd.Series(["not recorded"] * len(df), index=df.index, dtype=object)
    keys = df["cpu_model"].astype(str) + ", MuJoCo " + df["mujoco"].astype(str)
    return keys.where(df["cpu_model"].notna() & df["mujoco"].notna(), "not recorded")


def machines(df: pd.DataFrame) -> str:
    """Cells per (CPU model, MuJoCo version): floats differ across CPUs, so the reader sees which cell ran where."""
    if not len(df):
        return "none yet"
    return "; ".join(f"{k} ({n} cells)" for k, n in machine_keys(df).value_counts().items())


def render(df: pd.DataFrame, command: str, games_: Sequence[str], sources: Sequence[str], modes: Sequence[str],
           episodes: int, seed: int, literature: Sequence[str] = ()) -> str:
    """The whole Markdown report."""
    commits = ", ".join(sorted(set(df["git_commit"].astype(str)))) if len(df) else "none yet"
    loads = f"{df['load_1min'].min():.1f}-{df['load_1min'].max():.1f}" if len(df) else "n/a"
    out = ["# Published adversaries against the zoo victims in this port", "",
           f"Command: `{command}`  ", f"Code: commit(s) {commits}  ",
           f"Machines: {machines(df)}; 1-minute load average {loads} while the cells ran (seconds per cell in "
           "`fidelity.csv`)  ",
           f"Written: {_dt.datetime.now(_dt.timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}", "",
           "Each row: the adversary in its seat against a zoo victim, beside the victim's ordinary opponent (the zoo "
           "agent of the same version in the adversary's seat) on the same episode seeds (episode e's start from "
           f"(seed {seed}, e), each seat's noise from (seed, seat, e)). `mean`: every seat plays its mean action; "
           "`sampled`: every seat samples its Gaussian. Rates over all episodes, exact Clopper-Pearson 95% "
           "intervals. Sources: " + "; ".join(f"{k}: {v}" for k, v in CITATIONS.items()) + ".", "",
           "† The zoo opponent's cell ran on another machine than the adversary's (or one of them did not record "
           "its machine): the same episode seeds, but floating point rounds differently across CPUs and MuJoCo "
           "versions, so the episodes diverge and the two cells are independent samples rather than common random "
           "numbers (`README.md` of the committed report: one cell rerun on two machines).", ""]
    pairs = paired(df) if len(df) else df
    for game in games_:
        rows = pairs[pairs["game"] == game] if len(pairs) else pairs
        out += [f"## {game}", ""]
        out += table(rows.sort_values(["adv_seat", "victim_version", "mode", "source"])) if len(rows) else \
            ["No cell measured yet."]
        out.append("")
    if literature:
        out += ["## What the papers report", "", *literature, ""]
    gaps = missing(df, games_, sources, modes, episodes, seed) if len(df) else ["every cell"]
    out += ["## Not measured yet", "", f"{len(gaps)} planned cells are missing" + (":" if gaps else "."), ""]
    out += [f"- {g}" for g in gaps]
    return "\n".join(out) + "\n"


def load(csv: Path) -> pd.DataFrame:
    """``fidelity.csv`` with each cell once (two processes sharing a table may both play one; the first counts)."""
    df = pd.read_csv(csv) if csv.is_file() else pd.DataFrame(columns=list(KEY) + ["git_commit", "load_1min"])
    return df.drop_duplicates(subset=list(KEY), keep="first")


def write(csv: Path, md: Path, command: str, games_: Sequence[str], sources: Sequence[str], modes: Sequence[str],
          episodes: int, seed: int, literature: Sequence[str] = ()) -> Path:
    from bench.core.policy import atomic_write_bytes

    df = load(csv)
    atomic_write_bytes(md, render(df, command, games_, sources, modes, episodes, seed, literature).encode())
    return md


