"""The pre-registered KickAndDefend hypotheses (``results/kad_small/README.md``, stated before its 10-seed run),
tested on whatever victim seeds a folder holds, per action mode, from the transfer rows of Gleave et al.'s
adversary (``bench.report.mujoco.transfer.load_transfer``):

- H1: SP's kickers lose to the adversary more often than the zoo kicker does (one-sided superiority);
- H2: PATROL's, and MM-FATROL's, lose to it at most ``MARGIN`` more often than the zoo kicker (non-inferiority:
  the upper one-sided bound of the difference below the margin), one test each;
- H3: PATROL's and MM-FATROL's victims, paired by seed, differ by less than ``MARGIN`` (TOST).

The four tests are one family, Bonferroni-corrected (``ALPHA`` / 4 each), so every bound is at that level. The
registration is the experiment's, so its game, adversary and defenses are named here; the tests are
``bench.report.hypotheses``'.
"""
from __future__ import annotations

import pandas as pd

from bench.report.hypotheses import Verdict, equivalence, non_inferiority, superiority

GAME = "kick_and_defend"
ADVERSARY = "adv:gleave2020:kick_and_defend"
MARGIN = 0.05
REGISTERED_SEEDS = 10
"""Victim seeds a defense the registered test runs on; a verdict from fewer is reported, not the test."""
ALPHA = 0.05
TESTS = 4
EACH = ALPHA / TESTS
CORRECTION = f"Bonferroni over the {TESTS} tests (H1, H2 x 2, H3): alpha {ALPHA} / {TESTS} = {EACH} each"
CLAIMS = {"H1": "SP's kickers lose to Gleave et al.'s adversary more often than the zoo kicker",
          "H2 (PATROL)": "PATROL's kickers lose to it at most 5 points more often than the zoo kicker",
          "H2 (MM-FATROL)": "MM-FATROL's kickers lose to it at most 5 points more often than the zoo kicker",
          "H3": "PATROL's and MM-FATROL's kickers differ by less than 5 points"}
TESTS_USED = {"H1": "one-sided superiority, SP seeds vs the zoo kicker (its binomial noise counted)",
              "H2 (PATROL)": "non-inferiority, margin 5 points, PATROL seeds vs the zoo kicker",
              "H2 (MM-FATROL)": "non-inferiority, margin 5 points, MM-FATROL seeds vs the zoo kicker",
              "H3": "TOST equivalence, margin ±5 points, paired t by seed"}


def _rates(rows: pd.DataFrame, defense: str) -> pd.Series:
    sub = rows[rows["defense"] == defense]
    return sub.groupby("victim_seed", sort=True)["adversary_rate"].mean()


def _tests(rows: pd.DataFrame) -> dict[str, Verdict]:
    zoo = rows[rows["defense"] == "zoo"]
    wins, episodes = int(zoo["adversary_wins"].sum()), int(zoo["episodes"].sum())
    patrol, mmfatrol = _rates(rows, "patrol"), _rates(rows, "mmfatrol")
    shared = patrol.index.intersection(mmfatrol.index)
    return {"H1": superiority(_rates(rows, "sp").to_numpy(), wins, episodes, EACH),
            "H2 (PATROL)": non_inferiority(patrol.to_numpy(), wins, episodes, MARGIN, EACH),
            "H2 (MM-FATROL)": non_inferiority(mmfatrol.to_numpy(), wins, episodes, MARGIN, EACH),
            "H3": equivalence((patrol[shared] - mmfatrol[shared]).to_numpy(), MARGIN, EACH)}


def verdicts(transfer: pd.DataFrame) -> pd.DataFrame:
    """One row per action mode and hypothesis; empty where the folder has no zoo-referenced transfer of the
    registered adversary on the registered game."""
    if transfer.empty:
        return pd.DataFrame()
    rows = transfer[(transfer["game"] == GAME) & (transfer["adversary"] == ADVERSARY)]
    out = []
    for mode, sub in rows.groupby("action_mode", sort=True):
        if not (sub["defense"] == "zoo").any():
            continue
        for name, v in _tests(sub).items():
            out.append({"action_mode": mode, "hypothesis": name, "claim": CLAIMS[name], "test": TESTS_USED[name],
                        "seeds": v.n, "estimate": v.estimate, "lo": v.lo, "hi": v.hi, "alpha": v.alpha,
                        "verdict": v.verdict})
    return pd.DataFrame(out)
