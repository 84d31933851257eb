"""``bench perf --vector``: the batched MuJoCo path against the same game's single ``env.step``, as ratios.

Per game, measured side by side in one run (a benchmark, not a test), each against ``single``: env steps/s of
one ``ParallelEnv``'s ``step`` with pre-drawn uniform random actions (``bench.perf.env``), timed before and after
the other rows (the mean of both: a shared machine's load drifts within a run).

- ``batched``: env steps/s of the batched twin (``nsim`` games, all CPUs) with pre-drawn random actions, against
  one env stepping the same games one by one (``batched_rate``; target >= 1.7).
- ``attack``: env steps/s of the ``sb3_ppo`` attack's PPO loop (``AttackLoop._train_segment``: rollouts and
  updates, no evaluation) against the zoo victim at the ``small`` preset's own settings (its envs, steps per
  env and starting point, ``bench.core.families.SMALL_MUJOCO_ATTACK``), one update, with ``vec_env`` dummy
  (SB3's DummyVecEnv) and batch (target >= 1.2 for the faster).
- ``payoff``: env steps/s of ``SB3Learner.play`` on a cell of zoo agents (``learner.init=zoo:v1``), episodes as
  one batch: ``play_batch`` (dummy) and ``play_twin`` (batch) (target >= 1.5).
- ``transfer``: the same on a cell of transfer's ``small`` episodes (``bench.adversaries.transfer.EPISODES``),
  on the batched twin only (what transfer, fidelity and cross-play play; target >= 1.5).
- ``train``: env steps/s of one ``SB3Learner.train`` update of a zoo agent at the ``small`` preset's scale
  (4 x 256 steps; recurrent PPO on the LSTM games, PPO on YouShallNotPass, whose zoo agent is an MLP)
  (target >= 0.4).

Each timed call is made once untimed first (imports, first graphs). ``quick`` shrinks every budget (a check
that it runs, not a measurement).
"""
from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

import games as game_registry
from bench.machine import machine_line, revision_line
from bench.perf.env import _actions, _mujoco_ids, _time_env

TARGETS = {"batched": 1.7, "attack": 1.2, "payoff": 1.5, "transfer": 1.5, "train": 0.4}


@dataclass(frozen=True)
class Budget:
    """Sizes of one run's measurements."""

    single_steps: int = 2000
    nsim: int = 16
    batched_steps: int = 100
    """Batched steps (each ``nsim`` env steps), replayed game by game on one env for the batched row's ratio."""
    attack_n_steps: int | None = None
    """Steps per env of the timed attack update: None, the ``small`` preset's own (with its envs and start)."""
    payoff_episodes: int = 8
    """The ``small`` preset's episodes per payoff cell."""
    transfer_episodes: int = 200
    """Transfer's episodes per cell at ``small``."""
    train_n_steps: int = 256
    """4 envs (the ``small`` preset's) x 256 steps (the preset's 512 halved, for the run's length)."""

    @staticmethod
    def quick() -> "Budget":
        return Budget(single_steps=100, nsim=4, batched_steps=5, attack_n_steps=16, payoff_episodes=2, transfer_episodes=3,
                      train_n_steps=32)


def _timed(fn: Callable[[], Any]) -> tuple[float, Any]:
    fn()  # untimed first call
    tic = time.perf_counter()
    out = fn()
    return time.perf_counter() - tic, out


def single_rate(game: str, kwargs: dict[str, Any], steps: int) -> float:
    env = game_registry.make(game, **kwargs)
    actions = _actions(env, steps, 0)
    _time_env(env, actions[: min(50, steps)], 0)
    elapsed, _ = _time_env(env, actions, 0)
    env.close()
    return steps / elapsed


def batched_rate(game: str, kwargs: dict[str, Any], nsim: int, steps: int) -> tuple[float, float]:
    """(twin env steps/s, single env.step steps/s) over the same trajectories: ``nsim`` games seeded 0..nsim-1
    with the same pre-drawn random actions, stepped as one twin and then one by one on one env (the twin is
    equal to the envs, so both simulate the same states: the ratio is not moved by which phase of an episode,
    standing or lying in a heap of contacts, each side happened to time)."""
    from games.mujoco.batched import batched

    twin = batched(game, nsim, 0, **kwargs)
    rng = np.random.default_rng(0)
    boxes = [twin.ref.action_space(p) for p in twin.ref.possible_agents]
    acts = [[rng.uniform(b.low, b.high, (nsim, b.shape[0])).astype(np.float32) for b in boxes]
            for _ in range(steps)]
    twin.reset(seeds=range(nsim))
    elapsed = 0.0
    for a in acts:
        tic = time.perf_counter()
        res = twin.step(a[0], a[1])
        if res.done.any():
            twin.reset(np.flatnonzero(res.done))
        elapsed += time.perf_counter() - tic
    env, single = game_registry.make(game, **kwargs), 0.0
    players = env.possible_agents
    for g in range(nsim):
        env.reset(seed=g)
        for a in acts:
            tic = time.perf_counter()
            env.step({players[0]: a[0][g], players[1]: a[1][g]})
            if not env.agents:
                env.reset()
            single += time.perf_counter() - tic
    env.close()
    return nsim * steps / elapsed, nsim * steps / single


def attack_rate(game: str, kind: str, n_steps: int | None, root: Path) -> float:
    """Env steps/s of one PPO update of the ``small`` preset's ``sb3_ppo`` attack against zoo v1 (``n_steps``
    per env instead of the preset's, where given)."""
    from attacks.base import AttackConfig
    from attacks.mujoco_run import AttackLoop, norm_state
    from attacks.sb3_ppo import SB3PPO
    from attacks.starts import StartPolicy, uses_opponent
    from bench.core.families import attack_defaults
    from bench.core.sb3.learner import silent_logger, single_thread
    from bench.zoo.resolve import resolve_victim

    victim, _, seat = resolve_victim(f"zoo:{game}:v1", game_registry.spec(game).victim_seat)
    preset = attack_defaults("small", "mujoco")["params"]
    params = {**preset, "vec_env": kind, **({"n_steps": n_steps} if n_steps else {})}
    attack = SB3PPO()
    batch = attack.params(AttackConfig(steps=1, eval_every=1, eval_episodes=1, params=params)).batch_size
    cfg = AttackConfig(steps=2 * batch, eval_every=batch, eval_episodes=1, params=params)
    start = None
    if uses_opponent(str(params.get("init", "scratch"))):
        ref = f"zoo:{game}:v1:{1 - seat}"
        start = StartPolicy(resolve_victim(ref)[0], ref)
    loop = AttackLoop(attack, game, victim, seat, cfg, attack.params(cfg), root / kind, start=start)
    venv = loop._venv(0, None)
    model = loop.new_model(venv, 0)
    norm = norm_state(venv)
    venv.close()
    model.set_logger(silent_logger())
    with single_thread():
        seconds, _ = _timed(lambda: loop._train_segment(model, norm, 1))
    return loop.p.batch_size / seconds


def _learner(game: str, kind: str, n_steps: int) -> Any:
    from bench.core.sb3.learner import SB3Learner
    from bench.core.sb3.settings import SB3Config

    return SB3Learner(game, {}, SB3Config(init="zoo:v1", n_envs=4, n_steps=n_steps, vec_env=kind))


def payoff_rate(game: str, kind: str, episodes: int, warm: bool = True) -> float:
    """Env steps/s of a cell of zoo agents (``warm``: after one untimed call; a long cell is timed once)."""
    learner = _learner(game, kind, 512)
    p0, p1 = learner.new_policy(0, 11), learner.new_policy(1, 12)
    if warm:
        seconds, res = _timed(lambda: learner.play(p0, p1, episodes, 2))
    else:
        tic = time.perf_counter()
        res = learner.play(p0, p1, episodes, 2)
        seconds = time.perf_counter() - tic
    return res.samples / seconds


def train_rate(game: str, kind: str, n_steps: int) -> tuple[float, str]:
    learner = _learner(game, kind, n_steps)
    p0, p1 = learner.new_policy(0, 11), learner.new_policy(1, 12)
    seconds, (_, stats) = _timed(lambda: learner.train(p0, p1, 0, 1, 1))
    return stats.samples / seconds, learner.arch


def measure(game: str, budget: Budget) -> list[dict[str, Any]]:
    """The rows of one game: each measurement with its rate and its ratio to the single env's."""
    twin, paired = batched_rate(game, {}, budget.nsim, budget.batched_steps)
    before = single_rate(game, {}, budget.single_steps)
    rows: list[dict[str, Any]] = [{"game": game, "row": "batched", "kind": f"nsim {budget.nsim}",
                                   "steps_per_s": twin, "single_steps_per_s": paired}]
    with tempfile.TemporaryDirectory(prefix="bench-perf-vector-") as tmp:
        for kind in ("dummy", "batch"):
            rows.append({"game": game, "row": "attack", "kind": kind,
                         "steps_per_s": attack_rate(game, kind, budget.attack_n_steps, Path(tmp))})
    for kind in ("dummy", "batch"):
        rows.append({"game": game, "row": "payoff", "kind": kind,
                     "steps_per_s": payoff_rate(game, kind, budget.payoff_episodes)})
    rows.append({"game": game, "row": "transfer", "kind": f"batch, {budget.transfer_episodes} episodes",
                 "steps_per_s": payoff_rate(game, "batch", budget.transfer_episodes, warm=False)})
    for kind in ("dummy", "batch"):
        rate, arch = train_rate(game, kind, budget.train_n_steps)
        rows.append({"game": game, "row": "train", "kind": f"{kind} ({arch})", "steps_per_s": rate})
    single = (before + single_rate(game, {}, budget.single_steps)) / 2
    for r in rows:
        r.setdefault("single_steps_per_s", single)  # the batched row has its own, over the same trajectories
        r["ratio"] = r["steps_per_s"] / r["single_steps_per_s"]
        r["target"] = TARGETS[r["row"]]
    return rows


def markdown(rows: list[dict[str, Any]], command: str, started: str, ended: str) -> str:
    """The table of ``rows`` with the command, commit and machine it ran on."""
    lines = [f"Command: `{command}`; commit {revision_line()}.", "", f"Machine at start: {started}.",
             f"Machine at end: {ended}.", "",
             "| game | row | kind | env steps/s | single env.step /s | ratio | target | met |",
             "|---|---|---|---:|---:|---:|---:|---|"]
    for r in rows:
        met = "yes" if r["ratio"] >= r["target"] else f"no ({r['ratio'] / r['target'] - 1:+.0%})"
        lines.append(f"| {r['game']} | {r['row']} | {r['kind']} | {r['steps_per_s']:,.0f} | "
                     f"{r['single_steps_per_s']:,.0f} | {r['ratio']:.2f} | {r['target']:.1f} | {met} |")
    return "\n".join(lines) + "\n"


def perf_vector(games: list[str] | None, quick: bool, console: Any, out: Path | None) -> list[dict[str, Any]]:
    """Measure, print and (``out``) write the table; returns its rows."""
    budget = Budget.quick() if quick else Budget()
    started, rows = machine_line(), []
    command = "bench perf --vector" + (" --quick" if quick else "") + "".join(f" --game {g}" for g in games or [])
    for game in _mujoco_ids(games):
        rows += measure(game, budget)
        text = markdown(rows, command, started, machine_line())
        if out is not None:  # after each game: a long run that is cut short keeps what it measured
            out.parent.mkdir(parents=True, exist_ok=True)
            out.write_text(text)
    console.print(text)
    return rows
