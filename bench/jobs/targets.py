"""Victim targets: the victim an attack is aimed at, named by a run, a policy file or a policy spec.

It is resolved once, where the command reads it (``victim_ref``), into a ``VictimRef``: small, frozen and
picklable, checked from metadata alone (the run and its exported files exist, the catalog entry and its file
exist, game, seat and sizes agree), so a bad name is one line before any work and no policy is loaded. The
job that plays the victim loads it (``load_target``), wherever it runs.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import games
from bench.core.errors import BenchError
from bench.core.policy import Policy, load_policy_with_meta, read_policy_meta
from bench.core.specs import is_spec, locate_spec, resolve_spec, scheme
from bench.core.store import open_run

RUN, SPEC, FILE = "run", "spec", "file"


@dataclass(frozen=True)
class VictimRef:
    """A victim as named once: what it is (``kind``: a run, a policy spec or a policy file, and ``ref``, its
    id, spec or path), where it plays, its original opponent (Figure 1's baseline) by name, and the tags every
    attack summary carries. Nothing is loaded; the job that attacks it loads it (``load_target``)."""

    kind: str
    ref: str
    game: str
    seat: int
    game_kwargs: dict[str, Any] = field(default_factory=dict)
    tags: dict[str, Any] = field(default_factory=dict)
    """``victim_ref``, ``victim_run``, ``defense``, ``victim_seed`` (``attacks.schema``)."""
    opponent: str | None = None
    """The opponent the user named (a policy file or spec), else None: the victim's own (``opponent_ref``)."""
    opponent_ref: str | None = None
    """What names the baseline opponent: ``opponent``, the run's other seat (``<run>:player_<p>``), the spec's
    own; None where there is none (a loose file without ``opponent``)."""

    def attacks_dir(self, root: Path) -> Path:
        """The folder its attacks go to: the run's ``attacks/``, else ``root/attacks/<spec or file stem>``."""
        if self.kind == RUN:
            return open_run(self.ref, root).path / "attacks"
        name = self.ref.replace(":", "_") if self.kind == SPEC else Path(self.ref).stem
        return Path(root) / "attacks" / name


@dataclass(frozen=True)
class Target:
    """A victim as an attack plays it: its reference, its policy and its original opponent's (None where
    unknown)."""

    victim: VictimRef
    policy: Policy
    opponent: Policy | None = None


def default_seat(game: str, player: int | None) -> int:
    """``player``, checked, or the game's default victim seat (``GameSpec.victim_seat``)."""
    if player is None:
        seat = games.spec(game).victim_seat if game in games.all_specs() else None
        if seat is None:
            raise BenchError(f"give --player (0 or 1): {game} has no default victim seat")
        return seat
    if player not in (0, 1):
        raise BenchError(f"player must be 0 or 1, got {player}")
    return player


def _check_meta(meta: dict[str, Any], game: str, seat: int, what: str) -> None:
    """A policy file must say it plays ``game``, in ``seat`` where it names one, with that seat's sizes."""
    if meta.get("game") != game:
        raise BenchError(f"{what} plays {meta.get('game')!r}, not {game}")
    if meta.get("player") is not None and int(meta["player"]) != seat:
        raise BenchError(f"{what} plays seat {meta['player']}, not seat {seat}")
    if meta.get("obs_size") is not None:  # files that record their observation size (MuJoCo policies)
        want = games.spec(game).obs_sizes[seat]
        if int(meta["obs_size"]) != want:
            raise BenchError(f"{what} observes {meta['obs_size']} values; seat {seat} of {game} observes {want}")


def _check_opponent(name: str, game: str, seat: int) -> None:
    """The opponent a user names (a policy file or spec) must play ``game`` in ``seat``; nothing loaded."""
    if is_spec(name):
        opp_game, _ = locate_spec(name, seat)
        if opp_game != game:
            raise BenchError(f"opponent {name} plays {opp_game}, not {game}")
        return
    _check_meta(read_policy_meta(Path(name)), game, seat, f"opponent {name}")


def victim_ref(run_ref: str | None, victim: str | None, player: int | None, opponent: str | None = None, *,
               root: Path) -> VictimRef:
    """The victim named by a run under ``root`` (its exported ``victims/player_<p>``), a policy file or a policy
    spec (``zoo:<game>:v<N>``, ``adv:<source>:<game>``; ``bench.core.specs``); ``player`` None picks the game's
    default victim seat (a published adversary: its own seat). The original opponent is the run's other seat,
    the spec's own (the zoo agent of the other seat, an adversary's zoo victim), or ``opponent`` (a policy file
    or spec; required for a loose victim file to have one)."""
    if run_ref and victim:
        raise BenchError("give --run RUN or --victim, not both")
    if run_ref:
        ref = _run_ref(run_ref, player, root)
    elif is_spec(victim):
        ref = _spec_ref(str(victim), player)
    elif victim:
        ref = _file_ref(victim, player)
    else:
        raise BenchError("give --run RUN or --victim (a policy file, zoo:<game>:v<N> or adv:<source>:<game>)")
    if opponent:
        _check_opponent(opponent, ref.game, 1 - ref.seat)
        return VictimRef(**{**ref.__dict__, "opponent": opponent, "opponent_ref": opponent})
    return ref


def _run_ref(run_ref: str, player: int | None, root: Path) -> VictimRef:
    run = open_run(run_ref, root)
    cfg = run.config()
    game = str(cfg.get("game"))
    if game not in games.all_specs():
        raise BenchError(f"corrupt run {run.path}: unknown game {game!r} in config.json")
    seat = default_seat(game, player)
    stem = run.victims / f"player_{seat}"
    _check_meta(read_policy_meta(stem), game, seat, f"victim {stem}")
    other = run.victims / f"player_{1 - seat}"
    opp_ref = None
    if other.with_suffix(".json").is_file():
        _check_meta(read_policy_meta(other), game, 1 - seat, f"opponent {other}")
        opp_ref = f"{run.id}:player_{1 - seat}"
    tags = {"victim_ref": run.id, "victim_run": run.id, "defense": cfg.get("defense"), "victim_seed": cfg.get("seed")}
    return VictimRef(RUN, run_ref, game, seat, cfg.get("game_kwargs", {}), tags, None, opp_ref)


def _spec_ref(spec: str, player: int | None) -> VictimRef:
    name = spec.partition(":")[0]
    parts = spec.split(":")
    if name == "zoo" and player is None and len(parts) == 3 and parts[1] in games.all_specs():
        player = default_seat(parts[1], None)
    elif player is not None:
        default_seat("", player)  # a seat out of range is one clear line
    sch = scheme(spec)
    game, seat = sch.locate(spec, player)
    opp_ref = sch.opponent_ref(spec, game, seat)
    locate_spec(opp_ref)  # the baseline opponent must exist too
    tags = {"victim_ref": sch.canonical(spec, seat), "victim_run": None, "defense": name, "victim_seed": None}
    # the games' default physics is MuJoCo 1.31's, the zoo agents' and the published adversaries' own
    return VictimRef(SPEC, spec, game, seat, {}, tags, None, opp_ref)


def _file_ref(path: str, player: int | None) -> VictimRef:
    meta = read_policy_meta(Path(path))
    game = meta.get("game")
    if game not in games.all_specs():
        raise BenchError(f"policy {path} does not say which game it plays" if game is None else
                         f"policy {path} plays {game!r}, which is not a game of this suite")
    seat = default_seat(game, player if player is not None else meta.get("player"))
    _check_meta(meta, game, seat, f"victim {path}")
    tags = {"victim_ref": str(path), "victim_run": None, "defense": "file", "victim_seed": None}
    return VictimRef(FILE, path, game, seat, meta.get("game_kwargs", {}), tags)


def _load_checked(stem: Path, game: str, seat: int, what: str) -> Policy:
    policy, meta = load_policy_with_meta(stem)
    _check_meta(meta, game, seat, what)
    return policy


def _load_named(name: str, game: str, seat: int, what: str) -> Policy:
    """A policy named by a spec or a file, checked to play ``game`` in ``seat``."""
    if is_spec(name):
        policy, other_game, _ = resolve_spec(name, seat)
        if other_game != game:
            raise BenchError(f"{what} {name} plays {other_game}, not {game}")
        return policy
    return _load_checked(Path(name), game, seat, f"{what} {name}")


def load_target(victim: VictimRef, root: Path) -> Target:
    """Load the victim's policy and its original opponent's (a run is looked up under ``root``)."""
    game, seat = victim.game, victim.seat
    if victim.kind == RUN:
        run = open_run(victim.ref, root)
        policy = _load_checked(run.victims / f"player_{seat}", game, seat, f"victim {run.victims / f'player_{seat}'}")
    else:
        policy = _load_named(victim.ref, game, seat, "victim")
    opponent = None
    if victim.opponent:
        opponent = _load_named(victim.opponent, game, 1 - seat, "opponent")
    elif victim.kind == RUN and victim.opponent_ref:
        other = run.victims / f"player_{1 - seat}"
        opponent = _load_checked(other, game, 1 - seat, f"opponent {other}")
    elif victim.opponent_ref:
        opponent = _load_named(victim.opponent_ref, game, 1 - seat, "opponent")
    return Target(victim, policy, opponent)


def victim_target(run_ref: str | None, victim: str | None, player: int | None, opponent: str | None = None, *,
                  root: Path) -> Target:
    """Name and load a victim in one step, for code that plays it right where it names it (``bench versus``,
    transfer, a starting policy); commands that hand a victim to jobs pass its ``VictimRef``."""
    return load_target(victim_ref(run_ref, victim, player, opponent, root=root), root)
