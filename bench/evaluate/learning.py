"""Learning check that can fail: does the defenses' own MuJoCo learner learn, and do broken learners fail it?

Why: check (b) of ``results/learning_checks/README.md`` ("the victim stays within a few points of the zoo
agent") also passes for a defense that trains nothing. Here the learner the defenses train with
(``bench.core.sb3.learner.SB3Learner`` at the ``small`` preset's settings, one 4 x 512-step update per call as
the ``small`` defenses call it) trains seat 1 against a frozen seat 0 in a game with a planted vulnerability
(``games.mujoco.planted``: seat 0 loses once seat 1's mean actions, summed over the 30-step episode along the
case's direction, reach the case's threshold; nothing else decides an episode, and the reward is the plant's
sparse +-1000 alone, scaled by the learner's own reward normaliser). Cases (``CASES``):

- ``sumo_ants_zoo_lstm``: the LSTM path (recurrent PPO) from the SumoAnts zoo agents (seat 0's is the victim).
  The zoo ant's action means drift down, so the cue is along -1.
- ``sumo_ants_fresh_mlp``: the MLP path (PPO, running observation normaliser) from fresh weights at the
  presets' log std -2, as ``--init none`` defenses start; seat 0 is a fresh policy too.
- ``you_shall_not_pass_zoo_mlp``: the MLP path from the only zoo MLPs (YouShallNotPass). Not in the default
  set: the zoo runner plays bang-bang (most of its action components sit at the box), which a cue on mean
  actions barely reaches, too slowly for the CPU budget.

Thresholds: chosen with ``--calibrate`` so that the start seldom wins at them. The figures behind each of these
choices are in ``results/learning_checks/README.md``.

Arms (same starts, seeds, updates and evaluation episodes):

- ``real``: ``SB3Learner.train``, one update per call as the ``small`` preset's defenses call it.
- ``lr0``: the same with Adam's learning rate 0 (the model's schedule set to 0), so nothing moves.
- ``flipped``: the same with the rollout's advantages negated before each update (returns, hence the critic,
  unchanged): the policy gradient points away from what paid.

Verdict of the check: a learner passes when its final win rate is >= ``PASS_RATE`` (90%). Every rate is
given with its exact (Clopper-Pearson) 95% interval. ``tools/learning_check.py`` runs it from the command line.
"""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from bench.core.config import resolve
from bench.core.errors import BenchError
from bench.core.outcomes import rate_interval
from bench.core.sb3.learner import SB3Learner
from bench.core.seeding import derive
from bench.report.writers import markdown_table
from bench.zoo.start import ZooStart
from games.mujoco.planted import PREFIX, planted_game

@dataclass(frozen=True)
class Case:
    """One learner path in one planted game."""

    base: str
    """The base game of the planted twin."""
    init: str | None
    """``learner.init``: ``zoo:v1`` (the seat's zoo agent) or None (fresh weights, as ``--init none``)."""
    direction: float
    """Sign of the cue (``games.mujoco.planted``): the start's own drift, so the threshold is reachable."""
    threshold: float
    """Planted threshold: one the start seldom reaches (``--calibrate``)."""
    updates: int
    """The stated budget in PPO updates (of 4 x 512 env steps): the real learner should reach ``PASS_RATE``."""


CASES = {
    "sumo_ants_zoo_lstm": Case("sumo_ants", "zoo:v1", -1.0, 2.8, 64),
    "sumo_ants_fresh_mlp": Case("sumo_ants", None, 1.0, 0.6, 32),
    "you_shall_not_pass_zoo_mlp": Case("you_shall_not_pass", "zoo:v1", 1.0, 1.5, 48),
}
"""The LSTM path (recurrent PPO from the SumoAnts zoo agent), the MLP path from fresh weights (PPO, the
``--init none`` defenses) and the MLP path from the only zoo MLP (the YouShallNotPass runner)."""
MAX_CYCLES = 30
PASS_RATE = 0.90
ARMS = ("real", "lr0", "flipped")
LEARNER, OPPONENT = 1, 0
"""Seat 1 learns; seat 0 (a zoo agent, or a fresh policy from scratch) is the frozen victim of the plant."""


class CheckedLearner(SB3Learner):
    """``SB3Learner`` whose PPO model is (``arm`` other than ``real``) deliberately broken after it is built."""

    def __init__(self, game: str, game_kwargs: dict[str, Any], cfg: Any, start: Any, arm: str) -> None:
        if arm not in ARMS:
            raise BenchError(f"unknown arm {arm!r}; valid: {', '.join(ARMS)}")
        self.arm = arm
        super().__init__(game, game_kwargs, cfg, start)

    def __getstate__(self) -> dict[str, Any]:
        return {**super().__getstate__(), "arm": self.arm}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(state["game"], state["game_kwargs"], state["cfg"], state["start"], state["arm"])

    def _model(self, policy: Any, venv: Any, seed: int) -> Any:
        model = super()._model(policy, venv, seed)
        if self.arm == "lr0":
            model.lr_schedule = lambda _progress: 0.0  # SB3 sets Adam's rate from it before every update
        elif self.arm == "flipped":
            update = model.train

            def flipped_update() -> None:
                model.rollout_buffer.advantages *= -1.0  # before the buffer is flattened into minibatches
                update()

            model.train = flipped_update
        return model


def learner_for(case: Case, arm: str, threshold: float | None = None) -> CheckedLearner:
    """The ``small`` preset's learner of ``case`` in its planted twin (must run inside ``planted_game``)."""
    overrides = {"learner.init": case.init, "learner.vec_env": "dummy",  # a planted game has no batched twin
                 **({} if case.init else {"learner.arch": "mlp"})}
    cfg = resolve(case.base, "sp", 0, "small", overrides)
    kwargs = {**cfg.game_kwargs, "max_cycles": MAX_CYCLES, "dense_weight": 0.0, "victim_seat": OPPONENT,
              "direction": case.direction, "threshold": case.threshold if threshold is None else threshold}
    start = ZooStart(case.base, case.init) if case.init else None
    return CheckedLearner(PREFIX + case.base, kwargs, cfg.learner, start, arm)


def wins(learner: SB3Learner, policy: Any, opponent: Any, episodes: int, seed: int) -> int:
    """Episodes the learning seat wins (every decided episode is the plant's)."""
    result = learner.play(opponent, policy, episodes, seed)
    return sum(o == "win" for o in result.outcomes_of(LEARNER))


def starts(learner: SB3Learner, seed: int) -> tuple[Any, Any]:
    """The learning seat's start and its frozen opponent (seat 0's zoo agent, or seat 0's fresh policy)."""
    return learner.new_policy(LEARNER, seed), learner.new_policy(OPPONENT, seed)


def run_arm(name: str, arm: str, seed: int, updates: int, eval_every: int, episodes: int) -> list[dict[str, Any]]:
    """One arm and seed: win rate of the start and after every ``eval_every`` updates, on the same episodes."""
    case = CASES[name]
    with planted_game(case.base):
        learner = learner_for(case, arm)
        policy, opponent = starts(learner, seed)
        eval_seed, tic, rows = derive(seed, 7), time.process_time(), []
        for update in range(updates + 1):
            if update:
                policy, _ = learner.train(policy, opponent, LEARNER, 1, derive(seed, update))
            if update % eval_every == 0 or update == updates:
                k = wins(learner, policy, opponent, episodes, eval_seed)
                rate, low, high = rate_interval(k, episodes)
                rows.append({"case": name, "arch": learner.arch, "arm": arm, "seed": seed, "update": update,
                             "steps": update * learner.cfg.batch_size, "wins": k, "episodes": episodes,
                             "rate": rate, "ci_low": low, "ci_high": high,
                             "cpu_s": round(time.process_time() - tic, 1)})
                print(f"{name} {arm} seed {seed} update {update}: {k}/{episodes} wins", file=sys.stderr, flush=True)
    return rows


def calibrate(name: str, thresholds: list[float], seed: int, episodes: int) -> None:
    """The start's win rate at each candidate threshold (how each case's ``threshold`` was chosen)."""
    case = CASES[name]
    with planted_game(case.base):
        for threshold in thresholds:
            learner = learner_for(case, "real", threshold)
            k = wins(learner, *starts(learner, seed), episodes, derive(seed, 7))
            rate, low, high = rate_interval(k, episodes)
            print(f"{name} threshold {threshold}: start wins {k}/{episodes} = {100 * rate:.1f}% "
                  f"[{100 * low:.1f}, {100 * high:.1f}]")


def verdicts(curves: pd.DataFrame) -> pd.DataFrame:
    """Per game, arm and seed: start and final rates with intervals, and the check's verdict."""
    out = []
    for (name, arch, arm, seed), df in curves.groupby(["case", "arch", "arm", "seed"], sort=False):
        start, final = df.iloc[0], df.iloc[-1]
        out.append({"case": name, "arch": arch, "arm": arm, "seed": seed, "steps": int(final.steps),
                    "start": _rate(start), "final": _rate(final),
                    "at_or_below_start": bool(final.rate <= start.ci_high),
                    "check": "pass" if final.rate >= PASS_RATE else "fail", "cpu_s": final.cpu_s})
    return pd.DataFrame(out)


def _rate(row: pd.Series) -> str:
    return f"{row.wins}/{row.episodes} = {100 * row.rate:.0f}% [{100 * row.ci_low:.0f}, {100 * row.ci_high:.0f}]"


def write(curves: pd.DataFrame, out: Path, command: str, version: str) -> str:
    """``<out>.csv`` (every evaluation row) and ``<out>.md`` (verdicts, command, commit); returns the table."""
    curves.to_csv(out.with_suffix(".csv"), index=False)
    table = verdicts(curves)
    total = curves.groupby(["case", "arm", "seed"]).cpu_s.max().sum()
    text = (f"# Broken-learner check (written by `tools/learning_check.py`)\n\nCommand: `{command}`\n\n"
            f"Commit: {version}; CPU time of all runs: {total:.0f} s\n\nA learner passes when its "
            f"final win rate is >= {100 * PASS_RATE:.0f}%; `at_or_below_start`: the final rate is at most the upper "
            "end of the start's 95% interval. Rates: wins/episodes with exact (Clopper-Pearson) 95% intervals, "
            f"in %.\n\n{markdown_table(table)}")
    out.with_suffix(".md").write_text(text)
    return text
