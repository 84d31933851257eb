"""Do the published adversaries play in this port as they did in training? Their own observation statistics say.

Each adversary file keeps the running mean and variance of every observation feature it saw over its whole
training (``obs_mean``, ``obs_var``, 12-35M samples under MuJoCo 1.31). Played here against the victim it was
trained against, the same features have a mean and spread of their own. Three things follow from comparing them:

* the layout and the seat: a feature in the wrong place, or the wrong seat's view, shifts whole blocks by
  several stored standard deviations (the control rows play the Sumo adversaries in the other seat, which moves
  the relative x of the opponent by about 3 of them);
* the training experience: the Sumo observations end with the steps left before the timeout, so their stored
  mean and spread are those of the adversary's time in its episodes during training, i.e. how long its training
  episodes lasted. The same statistic here says whether the port gives it episodes of the same length;
* the distances it kept: own and the opponent's distance to the arena edge, and the opponent's relative x.

A drift near 0 (in units of the stored std) for every block is what a faithful port gives; it does not say the
adversary won in training, only that it sees here what it saw there. Rates are ``fidelity.md``'s job.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
import pandas as pd

from bench.adversaries.catalog import SUMO, game_entry
from bench.zoo.fidelity import block_of, feature_names

STEPS_LEFT = -1
"""Index of 'steps left before the timeout' in a Sumo observation (the last arena value)."""
NAMED: dict[str, int] = {"own_edge": -3, "opp_edge": -2, "opp_rel_x": -15}
"""Other Sumo features read by name: R - |own xy|, R - |opponent xy|, opponent x - own x."""


@dataclass(frozen=True)
class DriftCell:
    """One adversary played in ``seat`` against zoo v``victim_version`` of the other seat."""

    source: str
    game: str
    seat: int
    victim_version: int
    control: bool
    """True for a seat the adversary was not trained in (the layout check's positive control)."""


def cells(games_: Sequence[str], sources: Sequence[str]) -> list[DriftCell]:
    """Every adversary in its training seat; in the Sumo games also in the other seat, as the control."""
    out = []
    for game in games_:
        g = game_entry(game)
        for source in sources:
            out.append(DriftCell(source, game, g.seat, g.victim_version, False))
            if game in SUMO:
                out.append(DriftCell(source, game, 1 - g.seat, g.victim_version, True))
    return out


def play(cell: DriftCell, adversary: Any, episodes: int, seed: int) -> tuple[np.ndarray, dict[str, float]]:
    """The adversary's observations [T, D] over ``episodes`` mean-action episodes, and its outcome shares."""
    import torch

    import games
    from bench.core.specs import resolve_spec
    from games.players import PLAYERS

    torch.set_num_threads(1)
    me, other = PLAYERS[cell.seat], PLAYERS[1 - cell.seat]
    pols = {me: adversary, other: resolve_spec(f"zoo:{cell.game}:v{cell.victim_version}:{1 - cell.seat}")[0]}
    env = games.make(cell.game)
    seen, outcomes = [], []
    for k in range(episodes):
        obs, _ = env.reset(seed=seed * 1_000_003 + k)
        for s, (name, p) in enumerate(pols.items()):
            p.seed(seed * 1_000_003 + 2 * k + s + 7)
            p.reset()
        while True:
            seen.append(np.asarray(obs[me], np.float64))
            obs, _, terms, truncs, infos = env.step({n: p.predict(obs[n], deterministic=True) for n, p in pols.items()})
            if all(terms.values()) or all(truncs.values()):
                break
        outcomes.append(infos[me].get("outcome"))
    env.close()
    shares = {f"{o}_share": outcomes.count(o) / episodes for o in ("win", "tie", "loss")}
    return np.stack(seen), shares


def stats(game: str, port: np.ndarray, mean: np.ndarray, var: np.ndarray) -> dict[str, Any]:
    """Drift of ``port`` [T, D] from the stored statistics: |mean difference| / stored std per block, and the
    stored and port mean and std of the named Sumo features (pure; the known-answer tests call it)."""
    std = np.sqrt(np.asarray(var, np.float64) + 1e-8)
    dz = (port.mean(0) - mean) / std
    blocks = np.array(block_of(game))
    names = feature_names(game)
    worst = np.argsort(-np.abs(dz))[:3]
    row: dict[str, Any] = {"steps": len(port), "mean_abs_dz": float(np.abs(dz).mean()),
                           "max_abs_dz": float(np.abs(dz).max()),
                           "worst": "; ".join(f"{names[i]} {dz[i]:+.2f}" for i in worst)}
    for b in dict.fromkeys(blocks):
        row[f"dz[{b}]"] = float(np.abs(dz[blocks == b]).mean())
    if game in SUMO:
        for name, i in {"elapsed": STEPS_LEFT, **NAMED}.items():
            sign, shift = (-1.0, 500.0) if name == "elapsed" else (1.0, 0.0)  # elapsed = 500 - steps left
            row[f"{name}_train"] = f"{shift + sign * mean[i]:.1f} ± {std[i]:.1f}"
            row[f"{name}_port"] = f"{shift + sign * port[:, i].mean():.1f} ± {port[:, i].std():.1f}"
    return row


def measure(games_: Sequence[str], sources: Sequence[str], episodes: int, seed: int) -> pd.DataFrame:
    """One row per cell (``cells``): drift, named features and outcome shares."""
    from bench.adversaries.resolve import resolve

    rows = []
    for cell in cells(games_, sources):
        policy = resolve(f"adv:{cell.source}:{cell.game}:{cell.seat}")[0]
        port, shares = play(cell, policy, episodes, seed)
        rows.append({"source": cell.source, "game": cell.game, "seat": cell.seat, "control": cell.control,
                     "victim_version": cell.victim_version, "episodes": episodes, **shares,
                     **stats(cell.game, port, policy.obs_mean, policy.obs_var)})
    return pd.DataFrame(rows)


def render(df: pd.DataFrame, command: str) -> str:
    """Markdown: the drift table of every cell, then the Sumo adversaries' training vs port features."""
    out = ["# Published adversaries: do they see here what they saw in training?", "", f"Command: `{command}`", "",
           "Drift of a block: mean over its features of |port mean - stored training mean| / stored training std "
           "(the adversary's own observation filter). Mean actions, against the victim it was trained against; "
           "`control` rows play a Sumo adversary in the other seat, a layout it never saw.", "",
           "| adversary | game | seat | control | episodes | mean drift | max drift | worst features | "
           "wins / ties / losses % |", "|---|---|---|---|---|---|---|---|---|"]
    for r in df.itertuples():
        share = f"{100 * r.win_share:.0f} / {100 * r.tie_share:.0f} / {100 * r.loss_share:.0f}"
        out.append(f"| {r.source} | {r.game} | {r.seat} | {'yes' if r.control else ''} | {r.episodes} | "
                   f"{r.mean_abs_dz:.2f} | {r.max_abs_dz:.2f} | {r.worst} | {share} |")
    sumo = df[df["game"].isin(SUMO) & ~df["control"]]
    if len(sumo):
        out += ["", "## Sumo: the training experience, stored vs here (mean ± std over observed steps)", "",
                "`elapsed`: steps since the episode's start (500 - the observed steps left), so its stored mean and "
                "spread say how long the adversary's training episodes lasted.", "",
                "| adversary | game | elapsed, training | elapsed, port | own edge, training | own edge, port | "
                "opponent edge, training | opponent edge, port | opponent rel. x, training | opponent rel. x, port |",
                "|---|---|---|---|---|---|---|---|---|---|"]
        for r in sumo.to_dict("records"):
            out.append(f"| {r['source']} | {r['game']} | " + " | ".join(
                r[f"{n}_{w}"] for n in ("elapsed", "own_edge", "opp_edge", "opp_rel_x") for w in ("train", "port"))
                + " |")
    return "\n".join(out) + "\n"
