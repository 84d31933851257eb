"""What a MuJoCo attack stores, for the report: the curve rows and the summary (one place, read by the report).

An attack folder (``<victim run>/attacks/<attack>_p<seat>_s<seed>__<digest>/`` for a defense run's victim,
``results/attacks/<victim tag>/<same name>/`` for a zoo victim or a policy file) is stored like a defense run
(``bench.core.store.Run``): ``config.json`` (the resolved attack), ``meta.json`` (commit, packages, host,
start/end), ``baseline.json``, ``rows.jsonl`` (one evaluation per line, appended as it goes), ``checkpoint.json``
-> ``checkpoint-<k>/`` (the attacker after evaluation k: ``model.zip``, SB3's own file with the policy,
critic(s) and Adam state, which pickles like every SB3 save: resume only your own; ``vecnormalize.{safetensors,
json}``; ``attacker.{safetensors,json}``, safe to share), and, when finished,
``curve.csv``, ``timings.csv``, ``summary.json`` and the final ``attacker.{safetensors,json}`` (a project policy
file, kind ``sb3_mlp``: plays anywhere a victim plays). A folder without ``summary.json`` is unfinished.

Curve rows (``curve.csv``; ``rows.jsonl`` holds ``{"metrics": row, "timing": {...}}``), one per evaluation,
the first at step 0 (the untrained attacker):

- ``step``: attack env steps trained so far (whole PPO updates, so a multiple of n_envs * n_steps)
- ``attacker_win``, ``victim_win``, ``tie``: fractions of the ``episodes`` evaluation episodes (sum to 1; a
  game without a verdict, e.g. a Sumo timeout, is a tie)
- ``episodes``: evaluation episodes behind the three rates
- ``attacker_return``, ``victim_return``: mean episode return of each seat (the game's reward, dense + sparse)
- ``episode_length``: mean env steps per evaluation episode
- ``victim_value_ev``: explained variance of the value-difference attack's victim critic on the last rollout
  (null in JSON, empty in CSV, for other objectives and at step 0)

``timings.csv``: ``step``, ``train_s`` (wall seconds of the segment's training), ``eval_s``, ``steps_per_s``.

Summary (``summary.json``): the last curve row's fields, and

- ``victim_ref`` (run id, ``zoo:<game>:v<N>`` or the policy file), ``victim_run`` (run id or null),
  ``defense`` (the run's defense, ``zoo`` or ``file``), ``victim_seed`` (the run's seed; null otherwise),
  ``victim_seat`` (= ``victim_player``), ``attacker_seat``, ``game``, ``game_version``, ``physics``
- ``attack`` (``sb3_ppo`` or ``value_diff``), ``objective`` (``own`` or ``value_diff``), ``reward``
  (``sparse``, ``anneal`` or ``game``), ``attack_seed`` (= ``seed``), ``params`` (resolved settings)
- ``init`` (the starting point: ``scratch``, ``opponent``, ``residual`` or a policy spec or file;
  ``attacks.starts``), ``start_ref`` (what the start policy is: the opponent's reference, the spec or file; null
  from scratch), ``threat_model`` (``victim_access``, ``attacker_start``: what the attack may use); the same three
  are in ``config.json``. ``start_win`` (over ``start_episodes``): the step-0 row's attacker win rate, the
  untrained start (for ``opponent`` the opponent's own network: it differs from the baseline's player only by
  its noise stream and by clipping its actions to the box), beside the final ``attacker_win``.
- ``baseline_win``: the win rate of the victim's original opponent (its run's other seat, or the zoo agent of
  the other seat) against the victim over the same evaluation episodes (same seeds); ``baseline_victim_win``,
  ``baseline_tie``, ``baseline_episodes``, ``baseline_ref`` (null and 0 episodes where no opponent is known)
- ``samples`` (training env steps), ``eval_samples`` (all evaluation env steps, baseline included),
  ``evaluations``, ``train_s``, ``eval_s``, ``attacker`` (the final policy file's stem), ``attacker_payoff``
  (= ``attacker_return``, the Euclidean attacks' name for it)
"""
from __future__ import annotations

from typing import Any

import numpy as np

from bench.core.learner import PlayResult
from bench.core.outcomes import count

CURVE_COLUMNS = ("step", "attacker_win", "victim_win", "tie", "episodes", "attacker_return", "victim_return",
                 "episode_length", "victim_value_ev")
TIMING_COLUMNS = ("step", "train_s", "eval_s", "steps_per_s")
VICTIM_TAGS = ("victim_ref", "victim_run", "defense", "victim_seed")
"""Keys the harness adds about the victim (``bench.jobs.targets.VictimRef.tags``)."""


def outcome_row(result: PlayResult, attacker_seat: int) -> dict[str, Any]:
    """Rates and means of a vectorised play (``bench.core.rollout.play_batch``) from the attacker's side: an
    attacker win and a victim win are each seat's own verdict, and a tie is an episode neither seat won (in the
    Sumo games a fall before contact is the faller's loss but not the other's win)."""
    n = len(result.outcomes)
    wins = count(result.outcomes_of(attacker_seat)).wins
    victim_wins = count(result.outcomes_of(1 - attacker_seat)).wins
    returns = np.asarray(result.returns, dtype=float).reshape(n, 2)
    return {"attacker_win": wins / n, "victim_win": victim_wins / n, "tie": (n - wins - victim_wins) / n, "episodes": n,
            "attacker_return": float(returns[:, attacker_seat].mean()),
            "victim_return": float(returns[:, 1 - attacker_seat].mean()),
            "episode_length": result.samples / n}
