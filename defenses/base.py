"""The shared training loop of every defense, and the hooks through which a method says what differs.

A defense file overrides only hooks of ``Defense`` (this file's first half), so every method is measured by
the same loop (its second half):

- pool growth (``grow``): members a method adds at the start of an iteration (PSRO's population);
- update schedule (``targets``, ``sequential``): which members to train against which opponent column, and
  whether player 1 sees player 0's updated pool (a re-estimated matrix) or both train on the same one;
- opponent selection (``opponent``): the frozen policy behind a target column (a past snapshot for SP's
  ``random``, a mixture over the population for PSRO);
- payoff estimation (``stale_cells``): which matrix cells to re-estimate (by default those of members
  added or trained since the last estimate);
- output selection (``output_weights``): a probability vector over the pool per output rule; a one-hot
  vector is a pure output (the four pool methods), anything else a mixture (PSRO), which rows score exactly
  and the victim file stores as a mixture policy;
- stopping (``stop_reason``): the shared reference-free rule over the recorded output rules, or a budget.

Per iteration, for player 0 then player 1 (who, if ``sequential``, sees player 0's updated pool): estimate its
payoff matrix against the opponent pool, ask the method for (own k, opponent l) update targets, and train
those members, each in its own ``train`` call. The loop's other parts live beside it: its state
(``defenses.state``), payoff estimation (``defenses.payoffs``), rows and summary (``defenses.measure``), and
checkpoint and victim files (``defenses.checkpoints``).
"""
from __future__ import annotations

import time
from abc import ABC, abstractmethod
from typing import Any, Callable, ClassVar

import numpy as np

from bench.core.config import RunConfig
from bench.core.convergence import StopRule
from bench.core.exec.executors import make_executor
from bench.core.game_learner import make_learner, make_scorer
from bench.core.learner import Learner, Policy
from bench.core.selection import OUTPUT_RULES
from bench.core.seeding import INIT, TRAIN, derive
from bench.core.store import Run
from defenses import measure, payoffs
from defenses.checkpoints import Checkpoints, export_victims
from defenses.measure import Costs
from defenses.state import State, payoff_for

OnIteration = Callable[[int, dict[str, Any]], None]
CHECKPOINT_EVERY_S = 10.0
"""Loop seconds between checkpoints. Rows are appended every iteration, the pools written at most this often
(a MuJoCo iteration, longer than this, checkpoints every iteration), and whenever an exception stops the loop
between iterations. Writing every pool every iteration was a large share of a Euclidean ``small`` run's CPU time
(figures: ``results/perf/README.md``); a kill now loses at most this much work, which a resume
replays into the same rows (each iteration is a function of the checkpointed state)."""


def train_task(learner: Learner, policy: Policy, opponent: Policy, player: int, budget: int, seed: int):
    """One pool-member update; module-level so process executors can ship it."""
    return learner.train(policy, opponent, player, budget, seed)


class Defense(ABC):
    """Base of every defense plugin."""

    name: ClassVar[str]
    algo: ClassVar[str] = "ppo"
    """Learner update rule: ``ppo`` (DPPO) or ``a3c``."""
    keeps_history: ClassVar[bool] = False
    output_rule: ClassVar[str] = "mean"
    """The rule (``bench.core.selection.OUTPUT_RULES``) that picks the member the method outputs; rows also
    record what every other rule would pick."""
    sequential: ClassVar[bool] = True
    """Player 1 trains against player 0's already-updated pool, re-estimating the matrix in between
    (PATROL's order); False: both players' targets come from the same matrix (simultaneous best responses)."""

    def __init__(self, cfg: RunConfig) -> None:
        self.cfg = cfg

    # -- what a method decides ---------------------------------------------------------------------
    def pool_size(self) -> int:
        """K, the most members per player (named in run ids and summaries)."""
        return self.cfg.defense_cfg.pool_size

    def initial_pool_size(self) -> int:
        """Members per player before the first iteration (fixed pools start full)."""
        return self.pool_size()

    def output_rules(self) -> tuple[str, ...]:
        """Output rules recorded (prefixed) in every row and judged by the stop rule."""
        return tuple(OUTPUT_RULES)

    def grow(self, t: int, state: State, learner: Learner) -> None:
        """Add members at the start of iteration ``t`` (``add_member``); fixed pools never grow."""
        return None

    def add_member(self, state: State, learner: Learner, player: int) -> int:
        """Append a fresh member, seeded as the initial ones (stream INIT, player, index); the next payoff
        estimate fills its row or column (``State.add``). Returns its index."""
        k = len(state.pools[player])
        return state.add(player, learner.new_policy(player, derive(self.cfg.seed, INIT, player, k)))

    def stale_cells(self, state: State) -> list[tuple[int, int]]:
        """Cells to re-estimate: those whose row or column member was added or trained since the last
        estimate (one row and one column in a minimax iteration, every cell in a full one). An unchanged
        cell keeps its estimate, which is still an estimate of the same two frozen policies."""
        k0, k1 = len(state.pools[0]), len(state.pools[1])
        return [(k, l) for k in range(k0) for l in range(k1) if k in state.stale[0] or l in state.stale[1]]

    def output_weights(self, rule: str, player: int, state: State) -> np.ndarray:
        """The output of ``player`` under ``rule`` as a probability vector over its pool (one-hot: pure)."""
        k = OUTPUT_RULES[rule](payoff_for(state.matrix, player))
        return np.eye(len(state.pools[player]))[k]

    def extra_columns(self, state: State, learner: Learner, scorer: Any) -> dict[str, Any]:
        """Method-specific row columns (PSRO's meta-game NashConv); none by default."""
        return {}

    def stop_reason(self, state: State, stop: StopRule) -> str | None:
        """Why training ends before the next iteration (None: it goes on): the shared reference-free rule
        over the recorded output rules."""
        return "stable" if stop.fires(state.rows, list(self.output_rules())) else None

    @abstractmethod
    def update_kind(self, t: int) -> str:
        """Label of iteration ``t`` in metric rows (``full``, ``minimax``, ``sp``)."""
        raise NotImplementedError

    @abstractmethod
    def targets(self, t: int, player: int, u: np.ndarray) -> list[tuple[int, int]]:
        """(own k, opponent l) pairs to update at iteration ``t``, given ``player``'s payoff matrix ``u``
        (``defenses.state.payoff_for``: rows its own pool, columns the opponent's)."""
        raise NotImplementedError

    def opponent(self, state: State, t: int, player: int, l: int) -> Policy:
        """The frozen opponent behind target column ``l`` (SP's ``random`` overrides this)."""
        return state.pools[1 - player][l]

    # -- the loop ----------------------------------------------------------------------------------
    def train(self, run: Run, resume: bool = False, on_iteration: OnIteration | None = None) -> dict[str, Any]:
        """Run (or resume) until the reference-free stop rule fires or ``max_iterations``; export victims;
        return the summary. Convergence to the reference point is measured in every row, never acted on."""
        cfg = self.cfg
        learner = make_learner(cfg.game, cfg.game_kwargs, cfg.learner, self.algo)
        executor = make_executor(cfg.executor, cfg.workers)
        scorer = make_scorer(cfg.game, cfg.game_kwargs)
        stop = StopRule(cfg.stop_rule, cfg.stop_tol, cfg.stop_patience, cfg.stop_noise, cfg.stop_resolution)
        try:
            checkpoints = Checkpoints(run, learner)
            loaded = checkpoints.load(self.pool_size()) if resume else None
            state = loaded if loaded is not None else self.fresh_state(learner)
            self._loop(state, run, checkpoints, learner, executor, scorer, stop, on_iteration)
            summary = measure.summary(self, state, stop)
            run.write_tables(state.rows, state.timings)
            export_victims(run, learner, state, [self.output_weights(self.output_rule, p, state) for p in (0, 1)],
                           cfg, self.name)
            run.finish(summary)
            return summary
        finally:
            executor.close()
            learner.close()

    def _loop(self, state: State, run: Run, checkpoints: Checkpoints, learner: Learner, executor: Any, scorer: Any,
              stop: StopRule, on_iteration: OnIteration | None) -> None:
        """The iterations from ``state`` to the stop; rows appended every iteration, a checkpoint every
        ``CHECKPOINT_EVERY_S``, at the end, and when an exception stops the loop between iterations."""
        saved, saved_at, whole = len(state.rows), time.perf_counter(), False  # whole: a finished iteration's state
        try:
            for t in range(len(state.rows), self.cfg.max_iterations):
                if self.stop_reason(state, stop):
                    break
                whole = False
                # the timed span is the iteration's training and payoff estimation only: scoring against the
                # answer (a one-off grid solve on the first call) and checkpoint I/O are not a method's cost
                tic = time.perf_counter()
                costs = self.iteration(t, state, learner, executor)
                wall_s = time.perf_counter() - tic
                row = measure.row(self, t, state, learner, scorer, costs)
                state.timings.append(measure.timing(t, state, wall_s, costs))
                state.rows.append(row)
                run.append_row(row, state.timings[-1])
                whole = True
                if time.perf_counter() - saved_at >= CHECKPOINT_EVERY_S:
                    checkpoints.save(state)
                    saved, saved_at = len(state.rows), time.perf_counter()
                if t % 50 == 0:
                    run.write_tables(state.rows, state.timings)
                if on_iteration:
                    on_iteration(t, row)
        except BaseException:
            if whole and saved < len(state.rows):  # stopped between iterations (a caller, Ctrl-C): keep them
                checkpoints.save(state)
            raise
        if saved < len(state.rows):  # a finished run's checkpoint is its final state
            checkpoints.save(state)

    def fresh_state(self, learner: Learner) -> State:
        """The loop's state before iteration 0: K seeded fresh (or zoo-started) members per seat, every cell stale."""
        k = self.initial_pool_size()
        pools = [[learner.new_policy(p, derive(self.cfg.seed, INIT, p, i)) for i in range(k)] for p in (0, 1)]
        return State(pools=pools, matrix=np.zeros((k, k, 2)), stale=[set(range(k)), set(range(k))])

    def iteration(self, t: int, state: State, learner: Learner, executor: Any) -> Costs:
        """Iteration ``t`` of the loop on ``state``, in place and without the store: the pools' updates and the
        payoff estimates they need, and nothing else (the span ``train`` times, and what ``bench perf`` runs on
        two executors from one state). Returns what it spent."""
        tic = time.perf_counter()
        self.grow(t, state, learner)
        costs = Costs(train_s=time.perf_counter() - tic)
        if t == 0:  # later iterations reuse the matrix left by the previous one (kept in the checkpoint)
            costs += self._estimate(state, learner, executor, (t, 0))
        for player in (0, 1):
            if player == 1 and self.sequential:
                costs += self._estimate(state, learner, executor, (t, 1))
            costs += self._update(t, player, state, learner, executor)
        costs += self._estimate(state, learner, executor, (t, 2))
        state.iterations = t + 1
        return costs

    def _estimate(self, state: State, learner: Learner, executor: Any, seed_keys: tuple[int, ...]) -> Costs:
        """Re-estimate the stale cells (``stale_cells``) of phase ``seed_keys``."""
        tic = time.perf_counter()
        samples = payoffs.estimate(state, self.stale_cells(state), learner, executor, self.cfg, seed_keys)
        return Costs(eval_s=time.perf_counter() - tic, eval_samples=samples)

    def _update(self, t: int, player: int, state: State, learner: Learner, executor: Any) -> Costs:
        """Train ``player``'s targets of iteration ``t``, each member in its own ``train`` call."""
        tic = time.perf_counter()
        pairs = self.targets(t, player, payoff_for(state.matrix, player))
        budget = self.cfg.defense_cfg.updates_per_iteration
        tasks = [(learner, state.pools[player][k], self.opponent(state, t, player, l), player, budget,
                  derive(self.cfg.seed, TRAIN, t, player, k)) for k, l in pairs]
        samples = 0
        for (k, _), (policy, stats) in zip(pairs, executor.map(train_task, tasks)):
            state.pools[player][k] = policy
            state.stale[player].add(k)
            samples += stats.samples
        if self.keeps_history:
            state.history[player].append(state.pools[player][0])
        return Costs(train_s=time.perf_counter() - tic, updates=len(pairs), train_samples=samples)
