"""``bench versus --run RUN --against random|zoo|SPEC``: did a run's victims learn anything (the checks of
``results/learning_checks/README.md``), and how do they stand against a named policy (``SPEC``, e.g. a published adversary ``adv:guo2021:kick_and_defend``,
with the zoo agent of the victim's seat as the baseline on the same episodes)?

Two questions a finished MuJoCo run must answer before its robustness numbers mean anything:

- ``random``: a victim trained from scratch must beat a uniformly random policy in clearly more than half of
  the *decided* episodes (ties are timeouts, which say nothing about who is better); the baseline is a uniform
  random policy in the victim's seat, because the rules need not make outcomes complementary (in the Sumo
  games a fall before contact is the faller's loss but only a tie for the other, so random play loses more
  often than it wins from either seat);
- ``zoo``: a victim trained from the zoo must win against the zoo agent of the other seat about as often as
  the zoo agent of its own seat does (the *baseline*: same opponent, same episodes, same seed), or more.

Every episode is played by the run's own learner (``learner.play``: its game, game parameters and evaluation
settings), so physics, seeding and outcomes are the project's. Episode e of a seat is seeded from (seed, e) and
each seat's action noise from (seed, seat, e), for the victim and for the baseline alike: a victim that *is*
the zoo agent gets exactly the baseline's outcomes. The numbers go to ``<run>/checks/versus-<against>.json``,
so committed results can cite them.
"""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from rich.table import Table

import games
from bench.core.config import from_dict
from bench.core.errors import BenchError
from bench.core.families import family, family_name
from bench.core.game_learner import make_learner
from bench.core.learner import Learner
from bench.core.outcomes import count, rate_interval
from bench.core.policy import Policy
from bench.core.specs import is_spec, resolve_spec, scheme
from bench.core.store import Run, open_run, read_json, source_revision, write_json
from games.players import PLAYERS

AGAINST = ("random", "zoo")
ZOO_VERSION = 1
"""The zoo agents the runs start from (``learner.init=zoo:v1``), hence the baseline."""
FORMAT = "versus/1"
SEAT_CHOICES = ("0", "1", "both")


class UniformRandomPolicy:
    """Uniform actions over a box, whatever it observes: the floor any learnt policy must clear.

    Uniform is its strategy, so ``deterministic`` changes nothing (as for a mixture's draw). ``seed`` reseeds
    it, which is how ``play_batch`` gives every episode its own stream: results depend on the play seed only.
    """

    def __init__(self, low: np.ndarray, high: np.ndarray, seed: int | None = None) -> None:
        self.low = np.asarray(low, dtype=np.float32)
        self.high = np.asarray(high, dtype=np.float32)
        if self.low.shape != self.high.shape or not (np.all(np.isfinite(self.low)) and np.all(np.isfinite(self.high))):
            raise BenchError("a uniformly random policy needs a bounded action box")
        self._rng = np.random.default_rng(seed)

    def seed(self, seed: int | None) -> None:
        self._rng = np.random.default_rng(seed)

    def reset(self) -> None:
        return None

    def predict(self, obs: np.ndarray, deterministic: bool = True) -> np.ndarray:
        return self._rng.uniform(self.low, self.high).astype(np.float32)


@dataclass(frozen=True)
class Tally:
    """One seat's outcomes, counted from that seat's side."""

    episodes: int
    wins: int
    losses: int
    ties: int

    @classmethod
    def of(cls, outcomes: Sequence[str]) -> "Tally":
        """``outcomes`` from the counted seat's side (``PlayResult.outcomes_of``): in the Sumo games the other
        seat's loss before contact is this seat's tie, not its win."""
        c = count(outcomes)
        return cls(c.episodes, c.wins, c.losses, c.ties)

    @property
    def decided(self) -> int:
        return self.wins + self.losses

    @property
    def win_rate(self) -> float:
        return self.wins / self.episodes

    @property
    def win_rate_decided(self) -> float | None:
        return self.wins / self.decided if self.decided else None

    def interval(self) -> tuple[float, float] | None:
        """Clopper-Pearson 95% interval of the decided win rate; None below 2 decided episodes, where it is
        [0, 1] or nearly so and would only look like information."""
        if self.decided < 2:
            return None
        _, low, high = rate_interval(self.wins, self.decided)
        return low, high

    def to_dict(self) -> dict[str, Any]:
        ci = self.interval()
        return {**asdict(self), "decided": self.decided, "win_rate": self.win_rate,
                "win_rate_decided": self.win_rate_decided, "ci_low": ci[0] if ci else None,
                "ci_high": ci[1] if ci else None, "above_half": ci[0] > 0.5 if ci else None}


# -- checking the input ----------------------------------------------------------------------------------
def parse_seats(text: str) -> tuple[int, ...]:
    """``0``, ``1`` or ``both``."""
    t = str(text).strip().lower()
    if t not in SEAT_CHOICES:
        raise BenchError(f"--seat must be 0, 1 or both, got {text!r}")
    return (0, 1) if t == "both" else (int(t),)


def finished_run(run_ref: str, root: Path) -> Run:
    """The run (an id under ``root/runs``, or a folder), which must exist, be finished and play a MuJoCo game."""
    run = open_run(run_ref, root)
    if run.summary() is None:
        raise BenchError(f"run {run.id} is not finished (no summary.json); finish it with bench run --resume")
    game = str(run.config().get("game"))
    if game not in games.all_specs():
        raise BenchError(f"corrupt run {run.path}: unknown game {game!r} in config.json")
    return run


def check(run: Run, against: str, episodes: int) -> str:
    """The run's game, once ``against`` and ``episodes`` make sense for it."""
    if against not in AGAINST and not is_spec(against):
        raise BenchError(f"--against must be one of {', '.join(AGAINST)} or a policy spec (e.g. "
                         f"adv:guo2021:kick_and_defend), got {against!r}")
    if episodes < 1:
        raise BenchError(f"--episodes must be >= 1, got {episodes}")
    game = str(run.config()["game"])
    fam, name = family(game), family_name(game)
    if against == "zoo" and not fam.zoo:
        raise BenchError(f"--against zoo: there are no zoo agents for {game} ({name} games have none)")
    if fam.scorer is not None:
        raise BenchError(f"bench versus plays MuJoCo games; {game} is a {name} game, whose victims are measured "
                         "against its exact reference values (exploitability) instead")
    if is_spec(against) and resolve_spec(against, None)[1] != game:
        raise BenchError(f"--against {against} plays {resolve_spec(against, None)[1]}, not the run's game {game}")
    return game


def spec_seats(against: str, seats: Sequence[int]) -> tuple[int, ...]:
    """Victim seats a policy spec can be played against (it takes the other seat): ``seats``, less those it
    cannot play opposite (a published YouShallNotPass or KickAndDefend adversary plays one seat only); naming
    only such a seat is a one-line error."""
    if not is_spec(against):
        return tuple(seats)
    ok = []
    for seat in seats:
        try:
            scheme(against).canonical(against, 1 - seat)
            ok.append(seat)
        except BenchError:
            if len(seats) == 1:
                raise
    return tuple(ok)


def check_file(against: str) -> str:
    """File name part of ``checks/versus-<against>.json`` (a spec's colons become underscores)."""
    return against.replace(":", "_")


# -- playing ---------------------------------------------------------------------------------------------
def run_learner(config: dict[str, Any]) -> Learner:
    """The learner of the run's config, without its starting point (playing needs none), as cross-play does."""
    cfg = from_dict(config)
    learner_cfg = replace(cfg.learner, init=None) if hasattr(cfg.learner, "init") else cfg.learner
    return make_learner(cfg.game, cfg.game_kwargs, learner_cfg, "ppo")


def zoo_agent(game: str, seat: int) -> Policy:
    from bench.zoo.resolve import resolve_victim

    return resolve_victim(zoo_ref(game, seat))[0]


def zoo_ref(game: str, seat: int) -> str:
    return f"zoo:{game}:v{ZOO_VERSION}:{seat}"


def random_agent(game: str, game_kwargs: dict[str, Any], seat: int) -> UniformRandomPolicy:
    """Uniform over seat ``seat``'s action box of the game as the run plays it."""
    from bench.core.game_learner import game_kwargs as full_kwargs

    env = games.make(game, **full_kwargs(game, game_kwargs))
    try:
        box = env.action_space(PLAYERS[seat])
        return UniformRandomPolicy(box.low, box.high, seed=0)
    finally:
        env.close()


def play_seat(learner: Learner, policy: Policy, opponent: Policy, seat: int, episodes: int,
              seed: int) -> tuple[Tally, float]:
    """``policy`` in ``seat`` against ``opponent`` in the other, counted from ``seat``'s side; with its mean
    episodic return, which every action moves (so two plays that agree on it played the same episodes)."""
    pols = (policy, opponent) if seat == 0 else (opponent, policy)
    result = learner.play(pols[0], pols[1], episodes, seed)
    return Tally.of(result.outcomes_of(seat)), float(result.returns[:, seat].mean())


def measure_seat(learner: Learner, run: Run, game: str, against: str, seat: int, episodes: int,
                 seed: int, root: Path) -> dict[str, Any]:
    """One seat's record: the victim's tally against the opponent, the baseline's (the zoo agent, or a uniform
    random policy, in the victim's seat against the same opponent and episodes) and the differences in win rate
    (percentage points; positive: the victim wins more often than the baseline)."""
    from bench.jobs.targets import victim_target

    victim = victim_target(str(run.path), None, seat, root=root).policy  # checks game, seat and sizes of the file
    stem = run.victims / f"player_{seat}"
    if against == "zoo":
        opponent, opponent_ref = zoo_agent(game, 1 - seat), zoo_ref(game, 1 - seat)
    elif is_spec(against):  # e.g. a published adversary; the baseline is the zoo agent of the victim's seat
        opponent, opponent_ref = resolve_spec(against, 1 - seat)[0], scheme(against).canonical(against, 1 - seat)
    else:
        opponent, opponent_ref = random_agent(game, run.config().get("game_kwargs") or {}, 1 - seat), "uniform random"
    mine, mine_return = play_seat(learner, victim, opponent, seat, episodes, seed)
    out: dict[str, Any] = {"episodes": episodes, "seed": seed, "opponent": opponent_ref,
                           "victim": {"policy": f"victims/player_{seat}",
                                      "sha256": read_json(stem.with_suffix(".json")).get("sha256")},
                           "result": {**mine.to_dict(), "mean_return": mine_return}}
    if against == "zoo" or is_spec(against):
        baseline, baseline_ref = zoo_agent(game, seat), zoo_ref(game, seat)
    else:  # the same floor in the victim's seat: a game's seat asymmetry shows in it, not in the victim
        baseline, baseline_ref = random_agent(game, run.config().get("game_kwargs") or {}, seat), "uniform random"
    base, base_return = play_seat(learner, baseline, opponent, seat, episodes, seed)
    out["baseline"] = {"policy": baseline_ref, "result": {**base.to_dict(), "mean_return": base_return}}
    out["diff_points"] = 100 * (mine.win_rate - base.win_rate)
    out["diff_points_decided"] = (100 * (mine.win_rate_decided - base.win_rate_decided)
                                  if mine.decided and base.decided else None)
    return out


def versus(run_ref: str, against: str, seats: Sequence[int], episodes: int, seed: int, root: Path
           ) -> tuple[dict[str, Any], Run]:
    """Play and store ``bench versus`` (a run id is looked up under ``root``); returns the stored record and the
    run."""
    run = finished_run(run_ref, root)
    game = check(run, against, episodes)
    if seed < 0:
        raise BenchError(f"--seed must be >= 0, got {seed}")
    config = run.config()
    seats = spec_seats(against, seats)
    learner = run_learner(config)
    try:
        measured = {str(s): measure_seat(learner, run, game, against, s, episodes, seed, root) for s in seats}
    finally:
        learner.close()
    path = run.path / "checks" / f"versus-{check_file(against)}.json"
    record = {"format": FORMAT, "run_id": run.id, "game": game, "defense": config.get("defense"),
              "run_seed": config.get("seed"), "preset": config.get("preset"),
              "game_kwargs": config.get("game_kwargs", {}), "init": (config.get("learner") or {}).get("init"),
              "against": against, "episodes": episodes, "seed": seed,
              "command": f"bench versus --run {run.id} --against {against} --episodes {episodes} --seed {seed}",
              "seats": {**_kept_seats(path, episodes, seed), **measured}, **source_revision(),
              "finished": time.time()}
    write_json(path, record)
    return record, run


def _kept_seats(path: Path, episodes: int, seed: int) -> dict[str, Any]:
    """Seats stored by an earlier command with the same episodes and seed (``--seat 0`` then ``--seat 1``
    builds one file); anything else is replaced, so a file never mixes measurements."""
    if not path.is_file():
        return {}
    try:
        old = read_json(path)
    except BenchError:
        return {}
    if not isinstance(old, dict) or old.get("format") != FORMAT:
        return {}
    return {k: v for k, v in (old.get("seats") or {}).items()
            if isinstance(v, dict) and v.get("episodes") == episodes and v.get("seed") == seed}


# -- display ---------------------------------------------------------------------------------------------
def _pct(x: float | None) -> str:
    return "" if x is None else f"{100 * x:.1f}%"


def _row(seat: str, who: str, r: dict[str, Any]) -> list[str]:
    ci = "n<2" if r["ci_low"] is None else f"[{100 * r['ci_low']:.1f}, {100 * r['ci_high']:.1f}]"
    return [seat, who, str(r["episodes"]), str(r["wins"]), str(r["losses"]), str(r["ties"]), _pct(r["win_rate"]),
            _pct(r["win_rate_decided"]) or "-", ci]


def table(record: dict[str, Any], seats: Sequence[int] | None = None) -> Table:
    """Victim and baseline per seat, and the difference in win rate, in points."""
    t = Table("seat", "policy", "episodes", "wins", "losses", "ties", "win %", "win % decided", "95% CI decided",
              title=f"{record['run_id']} against {record['against']} (seed {record['seed']})")
    for seat, s in sorted(record["seats"].items()):
        if seats is not None and int(seat) not in seats:
            continue
        t.add_row(*_row(seat, f"victim vs {s['opponent']}", s["result"]))
        if "baseline" in s:
            t.add_row(*_row(seat, f"{s['baseline']['policy']} vs {s['opponent']}", s["baseline"]["result"]))
            dec = s["diff_points_decided"]
            t.add_row(seat, "victim - baseline (points)", "", "", "", "", f"{s['diff_points']:+.1f}", "",
                      "" if dec is None else f"decided {dec:+.1f}")
    return t
