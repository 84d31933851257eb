"""``bench perf --defense-costs``: what a defense pays around the physics, as ratios measured in one run.

1. Raw ``env.step`` of the game with pre-drawn uniform random actions (``bench.perf.env``), in the run config's game
   kwargs: the physics baseline of rows 2 and 3. Random actions are cheap physics: the agents rarely meet, while
   policies push each other, so a payoff cell's own actions run slower than this on the bare env (row 4 exists
   for that reason; figures in ``results/perf/README.md``).
2. Training: env steps/s of one pool-member update through the learner (the frozen-opponent wrapper, SB3's
   rollout and its PPO epochs), against row 1. No target: the gradient steps are part of the price.
3. Payoff estimation: env steps/s of ``learner.play`` (one payoff cell), against row 1. No target: the ratio
   mixes the machinery's cost with the cost of different physics.
4. Payoff estimation against bare ``env.step`` replaying the same episodes (target >= 0.8): the episodes of the
   timed ``play`` call are recorded (``ActionRecorder``: the actions passed to each env's ``step``, per reset
   seed) and stepped again, episode by episode, on one env of the same game kwargs. Both sides simulate the same
   trajectories, so the ratio is the machinery alone: policy forward passes, batching, bookkeeping and ``play``'s
   env construction. The target applies here, because only this ratio says what the machinery costs.
5. Evaluation samples of an MM-FATROL minimax iteration against a full one, read from a short run's
   ``metrics.csv`` (target about 2/K; the loop re-estimates one row and one column, so 1/K for fixed-length
   episodes).
6. A PATROL iteration with the process executor (``WORKERS`` = 2) against serial (target >= 1.6 on 2 cores): after one
   untimed iteration 0 on the process executor (the workers' imports, the first payoff matrix), iterations
   1..``EXECUTOR_ROUNDS`` each run twice from the same state, serially and then on the process executor
   (``patrol_rounds``). Executors give identical results for the same seeds, so both runs of a round do the
   same work, and the timed span is the defense loop's (``Defense.iteration``: training and payoff estimation).

Each learner call is made once untimed first (imports, torch's first graph, the zoo start's files), and the
replay makes one untimed pass. Play and replay are timed alternately, ``PLAY_ROUNDS`` rounds each, and so are
serial and process iterations, ``EXECUTOR_ROUNDS`` rounds each; rows 3-4 and 6 report medians (the ratios: the
median of the rounds' ratios), because a shared machine's neighbours come and go within a run (with one
iteration per side, row 6 moved across its target between two quiet runs: ``results/perf/README.md``). Every
run writes to an empty store in a temporary folder. The machine's load average is printed beside the ratios. A
benchmark, not a test.
"""
from __future__ import annotations

import copy
import os
import statistics
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

import games as game_registry
from bench.core.config import RunConfig
from bench.core.errors import BenchError
from bench.core.families import family_name, games_of
from bench.core.schedule import FULL, MINIMAX, update_kind
from bench.core.store import Run, run_path
from bench.perf.env import _actions, _time_env

if TYPE_CHECKING:
    from bench.core.learner import PlayResult
    from bench.core.policy import Policy
    from bench.core.sb3.learner import SB3Learner

DEFAULT_GAME = "sumo_ants"
TARGETS = {"payoff": 0.8, "executor": 1.6}
MINIMAX_RUN = {"defense.window": 2, "defense.acceleration": 1, "max_iterations": 4, "stop_rule": "budget"}
"""Windows of c = 2 with a = 1: iterations 0-2 are full updates and iteration 3 a minimax one (window 0 is
pure PATROL, and c = 1 would make every iteration full), so 4 iterations hold both kinds past iteration 0."""
PLAY_ROUNDS = 3
"""Timed play / replay pairs; the medians ride out a neighbour's burst in one round."""
EXECUTOR_ROUNDS = 3
"""Timed serial / process pairs of PATROL iterations (row 6), for the same reason."""
WORKERS = 2
"""Processes of row 6's process executor (the target is for 2 cores)."""
WARMUP_SEED, PLAY_SEED = 1, 2
"""Seeds of the untimed first ``play`` call and of the timed (and recorded) one."""

Actions = dict[str, np.ndarray]
Episodes = dict[int, list[Actions]]
"""Recorded episodes: reset seed -> the action dicts passed to ``step``, in order."""


def _check_game(game: str) -> None:
    """A MuJoCo game, or a one-line BenchError naming the valid ones."""
    valid = games_of("mujoco")
    if game not in valid:
        raise BenchError(f"--defense-costs measures MuJoCo games; {game!r} is {family_name(game)}; "
                         f"valid: {', '.join(valid)}")


def raw_steps_per_s(cfg: RunConfig, steps: int) -> float:
    """Env steps/s of bare ``env.step`` in the run's game kwargs with uniform random actions (cheaper physics
    than policies' play: the physics baseline, not the machinery one)."""
    env = game_registry.make(cfg.game, **cfg.game_kwargs)
    try:
        actions = _actions(env, steps, cfg.seed)
        _time_env(env, actions[: min(50, steps)], cfg.seed)  # warm-up, as bench.perf
        elapsed, _ = _time_env(env, actions, cfg.seed)
    finally:
        env.close()
    return steps / elapsed


class ActionRecorder:
    """A game env that stores, per episode, the action dicts passed to ``step`` (copies: a batch's rows may be
    views of a reused array); every other attribute is the wrapped env's. Episodes are keyed by their reset
    seed, which ``play_batch`` always passes and which makes a replay start from the same state."""

    def __init__(self, env: Any, episodes: Episodes) -> None:
        self._env = env
        self._episodes = episodes
        self._current: list[Actions] | None = None

    def reset(self, seed: int | None = None, **kwargs: Any) -> Any:
        if seed is None or seed in self._episodes:
            raise RuntimeError(f"a recorded episode needs a fresh reset seed, got {seed!r}")
        self._current = self._episodes[seed] = []
        return self._env.reset(seed=seed, **kwargs)

    def step(self, actions: Actions) -> Any:
        if self._current is None:
            raise RuntimeError("step before reset")
        self._current.append({p: np.array(a, copy=True) for p, a in actions.items()})
        return self._env.step(actions)

    def __getattr__(self, name: str) -> Any:
        if name == "_env":  # not set yet (e.g. a copy being built): no recursion
            raise AttributeError(name)
        return getattr(self._env, name)


def record_play(learner: SB3Learner, pols: tuple[Policy, Policy], episodes: int, seed: int
                ) -> tuple[PlayResult, Episodes]:
    """The episodes ``learner.play`` plays, through ``play_batch`` (same policies, episodes, seed, deterministic
    flag, one torch thread) with every env in an ``ActionRecorder``; with ``vec_env=batch`` the learner plays
    them on ``play_twin``, which seeds them alike and steps the same physics, so the replay is of the same
    episodes (``play_and_replay`` checks their sample count)."""
    from bench.core.rollout import play_batch
    from bench.core.sb3.learner import single_thread

    recorded: Episodes = {}

    def make_env() -> ActionRecorder:
        return ActionRecorder(game_registry.make(learner.game, **learner.game_kwargs), recorded)

    with single_thread():
        res = play_batch(make_env, pols, episodes, seed, learner.cfg.eval_deterministic)
    return res, recorded


def replay_s(env: Any, episodes: Episodes) -> float:
    """Seconds of bare ``env.step`` replaying ``episodes``, each from ``env.reset(seed=its seed)``. Resets are
    timed because ``play`` times them too (one per episode, the same seeds), so the gap to ``play`` holds only
    its machinery. Raises if an episode does not end exactly at its last recorded action (not the same one)."""
    elapsed = 0.0
    for seed, actions in episodes.items():
        tic = time.perf_counter()
        env.reset(seed=seed)
        for a in actions:
            env.step(a)
        elapsed += time.perf_counter() - tic
        if env.agents or env.steps != len(actions):
            raise RuntimeError(f"the replay of episode (seed {seed}) left the recorded one at step {env.steps}")
    return elapsed


@dataclass
class PairedRounds:
    """Two measurements taken back to back, round by round (play / replay rates, or serial / process seconds):
    each round's ratio ``top / bottom`` compares the pair under about the same load."""

    top: list[float]
    bottom: list[float]

    @property
    def ratios(self) -> list[float]:
        return [t / b for t, b in zip(self.top, self.bottom)]

    @property
    def median_top(self) -> float:
        return statistics.median(self.top)

    @property
    def median_bottom(self) -> float:
        return statistics.median(self.bottom)

    @property
    def median_ratio(self) -> float:
        """The median of the rounds' ratios (a neighbour's burst in one round moves it little)."""
        return statistics.median(self.ratios)


def play_and_replay(learner: SB3Learner, pols: tuple[Policy, Policy], episodes: int,
                    rounds: int = PLAY_ROUNDS) -> PairedRounds:
    """``rounds`` alternating timings of ``learner.play`` (seed ``PLAY_SEED``) and of bare ``env.step``
    replaying the same episodes (``replay_s``), after one untimed call of each: top play, bottom replay."""
    learner.play(*pols, episodes, WARMUP_SEED)
    recorded_res, recorded = record_play(learner, pols, episodes, PLAY_SEED)
    steps = sum(len(a) for a in recorded.values())
    env = game_registry.make(learner.game, **learner.game_kwargs)
    rates = PairedRounds([], [])
    try:
        replay_s(env, recorded)
        for _ in range(rounds):
            tic = time.perf_counter()
            res = learner.play(*pols, episodes, PLAY_SEED)
            rates.top.append(res.samples / (time.perf_counter() - tic))
            if res.samples != recorded_res.samples:
                raise RuntimeError(f"the recorded play took {recorded_res.samples} samples, the timed one "
                                   f"{res.samples}: not the same episodes")
            rates.bottom.append(steps / replay_s(env, recorded))
    finally:
        env.close()
    return rates


def patrol_rounds(game: str, preset: str, rounds: int = EXECUTOR_ROUNDS) -> PairedRounds:
    """PATROL iterations 1..``rounds`` on ``game``, each timed serially and then on the process executor
    (``WORKERS``), each executor continuing from its own copy of the state after one untimed iteration
    0 on the process executor. The defense loop's own steps, without its store: nothing is written."""
    from bench.core.exec.executors import make_executor
    from bench.core.game_learner import make_learner
    from bench.jobs.training import build_config
    from defenses import DEFENSES

    cfg = build_config(game, "patrol", 0, preset, {"stop_rule": "budget"})
    defense = DEFENSES.load(cfg.defense)(cfg)
    learner = make_learner(cfg.game, cfg.game_kwargs, cfg.learner, defense.algo)
    serial, process = make_executor("serial"), make_executor("process", WORKERS)
    times = PairedRounds([], [])  # top serial, bottom process: above 1 is faster
    try:
        on_process = defense.fresh_state(learner)
        defense.iteration(0, on_process, learner, process)
        on_serial = copy.deepcopy(on_process)
        for t in range(1, rounds + 1):
            for executor, state, seconds in ((serial, on_serial, times.top), (process, on_process, times.bottom)):
                tic = time.perf_counter()
                defense.iteration(t, state, learner, executor)
                seconds.append(time.perf_counter() - tic)
    finally:
        process.close()
        learner.close()
    return times


def learner_steps_per_s(cfg: RunConfig) -> tuple[float, PairedRounds]:
    """Env steps/s of one ``train`` call (player 0's member against a fresh player-1 member, the run's budget
    per update, called once untimed first) and the play / replay rates of one payoff cell (``play_and_replay``,
    the run's episodes per cell)."""
    from bench.core.game_learner import make_learner

    learner = make_learner(cfg.game, cfg.game_kwargs, cfg.learner)
    try:
        p0, p1 = learner.new_policy(0, 11), learner.new_policy(1, 12)
        budget = cfg.defense_cfg.updates_per_iteration
        learner.train(p0, p1, 0, budget, 1)
        tic = time.perf_counter()
        _, stats = learner.train(p0, p1, 0, budget, 2)
        train = stats.samples / (time.perf_counter() - tic)
        plays = play_and_replay(learner, (p0, p1), cfg.eval_episodes)
    finally:
        learner.close()
    return train, plays


def per_iteration_eval_samples(metrics: Any) -> dict[str, float]:
    """Mean eval samples of one iteration per update kind; ``eval_samples`` is cumulative, and iteration 0
    (which also estimates the initial matrix) is left out."""
    spent = np.diff(metrics["eval_samples"].to_numpy(), prepend=0)
    later = metrics["iteration"].to_numpy() > 0
    kinds = metrics["kind"].to_numpy()
    return {kind: float(spent[later & (kinds == kind)].mean()) for kind in (FULL, MINIMAX)
            if (later & (kinds == kind)).any()}


def minimax_eval_samples(game: str, preset: str, root: Path) -> tuple[dict[str, float], int]:
    """Per-kind eval samples of a short MM-FATROL run (``MINIMAX_RUN``) and its pool size K."""
    from bench.jobs.training import build_config, train

    cfg = build_config(game, "mmfatrol", 0, preset, MINIMAX_RUN)
    d = cfg.defense_cfg
    kinds = {update_kind(t, d.window, d.acceleration, d.speed_limit) for t in range(1, cfg.max_iterations)}
    if kinds != {FULL, MINIMAX}:  # a schedule change must not silently leave a kind out
        raise RuntimeError(f"the minimax-cost run has update kinds {sorted(kinds)} after iteration 0")
    rid, _ = train(cfg, root)
    means = per_iteration_eval_samples(Run(run_path(root, rid)).metrics())
    return means, d.pool_size


def perf_defense(game: str | None, quick: bool, console: Any) -> list[dict[str, Any]]:
    """Measure the six rows (five of them ratios) and print them; returns the rows."""
    from rich.table import Table

    from bench.jobs.training import build_config

    game = game or DEFAULT_GAME
    _check_game(game)
    preset = "smoke" if quick else "small"
    cfg = build_config(game, "patrol", 0, preset, {})
    cpus = os.cpu_count()
    load_before = os.getloadavg()
    raw = raw_steps_per_s(cfg, 300 if quick else 2000)
    train_rate, plays = learner_steps_per_s(cfg)
    play_rate = plays.median_top
    with tempfile.TemporaryDirectory(prefix="bench-perf-defense-") as tmp:
        root = Path(tmp)
        means, k = minimax_eval_samples(game, preset, root / "mmfatrol")
    iterations = patrol_rounds(game, preset)
    rows: list[dict[str, Any]] = [
        {"measurement": "raw env.step, random actions (physics baseline)", "value": raw, "unit": "steps/s",
         "baseline": None, "ratio": None, "target": ""},
        {"measurement": "training (learner.train)", "value": train_rate, "unit": "steps/s", "baseline": raw,
         "ratio": train_rate / raw, "target": "none (PPO epochs included)"},
        {"measurement": "payoff estimation (learner.play)", "value": play_rate, "unit": "steps/s", "baseline": raw,
         "ratio": play_rate / raw, "target": "none (other physics, see below)"},
        {"measurement": "payoff estimation vs bare env.step of the same episodes", "value": play_rate,
         "unit": "steps/s", "baseline": plays.median_bottom, "ratio": plays.median_ratio,
         "target": f">= {TARGETS['payoff']:.2f}"},
        {"measurement": "eval samples, minimax / full iteration", "value": means[MINIMAX], "unit": "samples",
         "baseline": means[FULL], "ratio": means[MINIMAX] / means[FULL],
         "target": f"~ 2/K = {2 / k:.2f} (loop: 1/K = {1 / k:.2f})"},
        {"measurement": f"PATROL iteration, process ({WORKERS}) / serial", "value": iterations.median_bottom,
         "unit": "s", "baseline": iterations.median_top, "ratio": iterations.median_ratio,
         "target": f">= {TARGETS['executor']:.2f}"},
    ]
    table = Table("measurement", "value", "baseline", "ratio", "target",
                  title=f"Defense costs on {game} at the {preset} preset (K = {k})")
    for row in rows:
        table.add_row(row["measurement"], _fmt(row["value"], row["unit"]), _fmt(row["baseline"], row["unit"]),
                      "" if row["ratio"] is None else f"{row['ratio']:.2f}", row["target"])
    console.print(table)
    console.print("Eval samples: a minimax iteration re-estimates one row after player 0's update and one column "
                  "after player 1's (2K cells), a full one two K x K matrices (2K^2 cells): 1/K in samples for "
                  "fixed-length episodes; MuJoCo episodes end early, so the measured ratio is near 1/K, not exactly. "
                  "Ratios of rows 2-4 are rate / baseline rate, row 6 serial s / process s (above 1: faster).")
    console.print(f"Payoff estimation: medians of {len(plays.top)} alternating play / replay rounds (round ratios "
                  f"{', '.join(f'{r:.2f}' for r in plays.ratios)}; row 4's ratio is their median). The payoff "
                  f"target applies to row 4: its baseline replays the very episodes play plays, so the ratio is "
                  f"the machinery alone; row 3's random-action baseline simulates cheaper physics (the ants rarely "
                  f"touch), so its ratio also counts the contacts policies make.")
    console.print(f"PATROL iteration: medians of {len(iterations.top)} rounds, each the same iteration run serially "
                  f"and then on the process executor (round ratios {', '.join(f'{r:.2f}' for r in iterations.ratios)}; "
                  f"row 6's ratio is their median).")
    console.print(f"{cpus} CPUs; load average {load_before[0]:.2f} before, {os.getloadavg()[0]:.2f} after "
                  "(other processes on the machine slow either side)" + ("; --quick: smoke budgets" if quick else ""))
    return rows


def _fmt(value: float | None, unit: str) -> str:
    if value is None:
        return ""
    if unit == "s":
        return f"{value:.2f} s"
    return f"{value:,.0f} {unit}"
