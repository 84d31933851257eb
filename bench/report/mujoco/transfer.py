"""The load step of the transfer robustness table: the published adversaries against every run's exported
victim (``<run>/transfer/<source>.<mode>.json``, written by ``bench.adversaries.transfer``).

One row per run (defense x victim seed), adversary and action mode (``action_mode``: sampled or mean
actions, from the file or its run's evaluation mode), never pooled over seeds and never ranked: the
adversary's win rate against the victim and, on the same episode seeds, the victim's original opponent's (the
run's other exported victim), each with its exact Clopper-Pearson 95% interval over episodes, and the difference
in points. The zoo victim the adversary was trained against gets its own reference row (``zoo``), played by the
same learner settings and seeds. Where any episode was a draw (Sumo, KickAndDefend), the non-loss rates (wins +
ties) and their difference are added: there an adversary that plays for the timeout denies the victim its win
without winning itself (``results/adversaries/README.md``). Games without draws keep the win columns only. Reads files only; computes no new play. Rates per defense over its victim
seeds, with ranks where separated, are the companion of the robustness table (``bench.report.mujoco.published``);
the table itself is drawn by ``bench.report.mujoco.published_render.transfer_tables``.
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

import pandas as pd

from bench.core.outcomes import rate_interval

COLUMNS = ["game", "adversary", "defense", "victim_id", "victim_seed", "victim_seat", "action_mode", "episodes", "seed",
           "adversary_wins", "adversary_rate", "adversary_low", "adversary_high", "opponent", "opponent_wins", "opponent_rate",
           "opponent_low", "opponent_high", "diff_points", "victim_digest"]
NONLOSS = ["adversary_ties", "adversary_nonloss", "adversary_nonloss_low", "adversary_nonloss_high", "opponent_ties",
           "opponent_nonloss", "opponent_nonloss_low", "opponent_nonloss_high", "nonloss_diff_points"]
"""Columns added where a draw occurred."""


SAMPLED, MEAN = "sampled", "mean"
"""The two action modes a game can be played in: actions drawn from the policy, or its mean action."""


def victim_digest(run: Path, seat: int) -> str:
    """SHA-256 of a run's exported victim of ``seat``: of ``victims/player_<seat>.safetensors`` where the
    weights are committed, else the one its ``.json`` recorded when the weights were written
    (``bench.core.policy``); "" where neither exists. Equal digests: byte-identical victims."""
    stem = run / "victims" / f"player_{int(seat)}"
    weights, meta = stem.with_suffix(".safetensors"), stem.with_suffix(".json")
    if weights.is_file():
        return hashlib.sha256(weights.read_bytes()).hexdigest()
    try:
        recorded = json.loads(meta.read_text()).get("sha256") if meta.is_file() else None
    except (OSError, json.JSONDecodeError):
        recorded = None
    return str(recorded) if isinstance(recorded, str) else ""


def action_mode(rec: dict[str, Any], run: Path) -> str:
    """Which actions the transfer played: the file's own ``deterministic`` where it records one, else its
    run's evaluation mode (``config.json``'s ``learner.eval_deterministic``: transfer plays with the run's
    learner)."""
    flag = rec.get("deterministic")
    if flag is None:
        try:
            learner = json.loads((run / "config.json").read_text()).get("learner")
        except (OSError, json.JSONDecodeError):
            learner = None
        flag = learner.get("eval_deterministic") if isinstance(learner, dict) else None
    return "not recorded" if flag is None else (MEAN if flag else SAMPLED)


def _row(rec: dict[str, Any], defense: str, victim_seed: Any, adv: dict[str, int], opp: dict[str, int],
         opponent: str, mode: str, digest: str) -> dict[str, Any]:
    n = int(rec["episodes"])
    a, al, ah = rate_interval(int(adv["wins"]), n)
    o, ol, oh = rate_interval(int(opp["wins"]), n)
    victim_id = str(rec.get("run_id")) if defense != "zoo" else str(rec["zoo_victim"].get("policy", "zoo"))
    at, ot = int(adv.get("ties", 0)), int(opp.get("ties", 0))
    an, anl, anh = rate_interval(int(adv["wins"]) + at, n)
    on, onl, onh = rate_interval(int(opp["wins"]) + ot, n)
    return {"game": rec["game"], "adversary": rec["adversary"], "defense": defense, "victim_id": victim_id,
            "victim_seed": victim_seed, "victim_seat": rec["victim_seat"], "action_mode": mode, "episodes": n, "seed": rec["seed"],
            "adversary_wins": adv["wins"], "adversary_rate": a, "adversary_low": al, "adversary_high": ah,
            "opponent": opponent,
            "opponent_wins": opp["wins"], "opponent_rate": o, "opponent_low": ol, "opponent_high": oh,
            "diff_points": 100 * (a - o), "adversary_ties": at, "adversary_nonloss": an, "adversary_nonloss_low": anl,
            "adversary_nonloss_high": anh, "opponent_ties": ot, "opponent_nonloss": on, "opponent_nonloss_low": onl,
            "opponent_nonloss_high": onh, "nonloss_diff_points": 100 * (an - on), "victim_digest": digest}


def load_transfer(root: Path) -> pd.DataFrame:
    """Every run's transfer files as rows, plus one zoo reference row per (adversary, settings)."""
    rows, refs = [], {}
    for path in sorted((root / "runs").glob("*/transfer/*.json")):
        try:
            rec = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError):
            continue
        if not isinstance(rec, dict) or rec.get("format") != "transfer/1":
            continue
        run = path.parent.parent
        mode = action_mode(rec, run)
        rows.append(_row(rec, str(rec.get("defense")), rec.get("run_seed"), rec["adversary_result"],
                         rec["original_opponent"]["result"], "run's other victim", mode,
                         victim_digest(run, rec["victim_seat"])))
        key = (rec["adversary"], rec["episodes"], rec["seed"], mode,
               json.dumps(rec.get("game_kwargs"), sort_keys=True))
        zoo = rec["zoo_victim"]
        refs.setdefault(key, _row(rec, "zoo", "", zoo["adversary_result"], zoo["zoo_opponent_result"],
                                  "zoo agent", mode, ""))
    frame = pd.DataFrame(rows + list(refs.values()), columns=COLUMNS + NONLOSS)
    draws = frame[["adversary_ties", "opponent_ties"]].to_numpy().sum() > 0
    return frame if draws else frame[COLUMNS]
