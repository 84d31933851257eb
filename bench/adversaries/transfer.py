"""Transfer robustness: every published adversary of a run's game against the run's exported victim.

The adversaries attack one seat (YouShallNotPass: the runner, elsewhere player_0), so that seat's victim plays
each adversary, and, on the same episode seeds (common random numbers), its original opponent: the run's own
exported victim of the other seat. The zoo victim the adversary was trained against plays the same two
opponents' counterparts (the adversary, and the zoo agent of its seat) on the same seeds: the reference row.
Every game is played by the run's own learner (``learner.play``: its game parameters and its evaluation
mode), as ``bench versus`` does, or in the action mode asked for (``mode``: sampled or mean actions). One file per
adversary and mode: ``<run>/transfer/<source>.<mode>.json``, which records the mode it played; a file with the
same episodes, seed and mode is kept (rerunning does nothing), so ``bench reproduce`` can call it on every run.
A file named ``<source>.json`` (written before the mode was part of the name) counts as the mode its run
evaluates in.

The zoo victim's rows do not depend on the run, only on the game as the run plays it: they are played once per
game, parameters, policy files, episodes, seed, mode and code, and read back by every other run
(``bench.core.play_cache``, under the results root). A transfer job (``TransferJob``) declares the files it
ships to a worker without the driver's: its run folder and that cache.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from bench.adversaries.catalog import SOURCES, game_entry
from bench.adversaries.resolve import find
from bench.core.errors import BenchError
from bench.core.exec.sandbox import SANDBOX_ROOT, InSandbox, real_root
from bench.core.learner import PlayResult
from bench.core.outcomes import count
from bench.core.play_cache import CACHE, cached, play_key
from bench.core.specs import resolve_spec, spec_files
from bench.core.store import Run, open_run, read_json, source_revision, write_json
from bench.jobs.mapping import Shipping
from bench.report.mujoco.transfer import MEAN, SAMPLED, action_mode

FORMAT = "transfer/1"
EPISODES = {"smoke": 2, "small": 200, "paper": 1000}
"""Episodes per adversary and victim in ``bench reproduce --suite mujoco``, per preset."""
MODES = (SAMPLED, MEAN)
"""The action modes ``bench reproduce --suite mujoco`` plays every transfer in."""


def _counts(result: PlayResult, adv_seat: int) -> dict[str, Any]:
    """The attacker's outcomes, and the victim's wins."""
    mine = count(result.outcomes_of(adv_seat))
    return {"wins": mine.wins, "losses": mine.losses, "ties": mine.ties,
            "victim_wins": count(result.outcomes_of(1 - adv_seat)).wins}


def _play(learner: Any, attacker: Any, victim: Any, adv_seat: int, episodes: int, seed: int) -> dict[str, Any]:
    """``attacker`` in ``adv_seat`` against ``victim``."""
    pols = (attacker, victim) if adv_seat == 0 else (victim, attacker)
    return _counts(learner.play(pols[0], pols[1], episodes, seed), adv_seat)


def reference_play(learner: Any, attacker: str, victim: str, adv_seat: int, episodes: int, seed: int,
                   root: Path) -> dict[str, Any]:
    """``_play`` of two named policies that are no run's (the zoo victim against an adversary or the zoo
    opponent), stored under ``root`` and read back by every run that plays the same (``play_cache``)."""
    specs = (attacker, victim) if adv_seat == 0 else (victim, attacker)
    pols = tuple(resolve_spec(s)[0] for s in specs)
    cfg = learner.cfg
    key = play_key(learner.game, learner.game_kwargs, specs, (spec_files(specs[0]), spec_files(specs[1])),
                   episodes, seed, bool(cfg.eval_deterministic), str(cfg.vec_env),
                   [type(learner).__module__, *(type(p).__module__ for p in pols)])
    return _counts(cached(root, key, lambda: learner.play(pols[0], pols[1], episodes, seed)), adv_seat)


def available_sources(game: str) -> list[str]:
    """Sources whose adversary of ``game`` is imported (``find`` succeeds)."""
    out = []
    for source in SOURCES:
        try:
            find(source, game)
            out.append(source)
        except BenchError:
            continue
    return out


def _fresh(run: Run, source: str, mode: str, episodes: int, seed: int) -> bool:
    """Whether a stored file of ``source`` already holds this mode, episode count and seed."""
    for path in (run.path / "transfer" / f"{source}.{mode}.json", run.path / "transfer" / f"{source}.json"):
        try:
            old = read_json(path) if path.is_file() else None
        except BenchError:
            continue
        if isinstance(old, dict) and old.get("format") == FORMAT and (old.get("episodes"), old.get("seed")) == \
                (episodes, seed) and action_mode(old, run.path) == mode:
            return True
    return False


def check_mode(mode: str | None) -> None:
    """A one-line error for an action mode that is neither of ``MODES``."""
    if mode is not None and mode not in MODES:
        raise BenchError(f"unknown action mode {mode!r}: choose {' or '.join(MODES)}")


def transfer(run_ref: str, episodes: int, seed: int, root: Path, mode: str | None = None) -> dict[str, Any]:
    """Play and store every available adversary of the run's game in ``mode`` (None: the run's evaluation
    mode); a summary of what was written or kept."""
    from bench.evaluate.versus import finished_run

    if episodes < 1 or seed < 0:
        raise BenchError(f"transfer needs episodes >= 1 and seed >= 0, got {episodes} and {seed}")
    check_mode(mode)
    run = finished_run(run_ref, root)
    config = _in_mode(run.config(), mode)
    mode = MEAN if config["learner"].get("eval_deterministic") else SAMPLED
    game = str(config["game"])
    g = game_entry(game)
    sources = available_sources(game)
    if not sources:
        find(next(iter(SOURCES)), game)  # the one-line error saying how to import
    todo = [s for s in sources if not _fresh(run, s, mode, episodes, seed)]
    if todo:
        _write(run, config, g, todo, episodes, seed, root, mode)
    return {"run_id": run.id, "game": game, "mode": mode, "written": todo,
            "kept": [s for s in sources if s not in todo]}


def _in_mode(config: dict[str, Any], mode: str | None) -> dict[str, Any]:
    """The run's config with its learner evaluating in ``mode`` (unchanged for None)."""
    learner = dict(config.get("learner") or {})
    if mode is not None:
        learner["eval_deterministic"] = mode == MEAN
    return {**config, "learner": learner}


def _write(run: Run, config: dict[str, Any], g: Any, sources: list[str], episodes: int, seed: int,
           root: Path, mode: str) -> None:
    from bench.jobs.targets import victim_target
    from bench.evaluate.versus import run_learner

    victim_seat, adv_seat = 1 - g.seat, g.seat
    victim = victim_target(str(run.path), None, victim_seat, root=root).policy
    opponent = victim_target(str(run.path), None, adv_seat, root=root).policy
    zoo_victim = f"zoo:{g.game}:v{g.victim_version}:{victim_seat}"
    zoo_opponent = f"zoo:{g.game}:v{g.victim_version}:{adv_seat}"
    learner = run_learner(config)
    try:
        start = time.perf_counter()
        original = _play(learner, opponent, victim, adv_seat, episodes, seed)
        zoo_original = reference_play(learner, zoo_opponent, zoo_victim, adv_seat, episodes, seed, root)
        for source in sources:
            adversary_spec = f"adv:{source}:{g.game}:{adv_seat}"
            adversary = resolve_spec(adversary_spec)[0]
            record = {
                "format": FORMAT, "run_id": run.id, "game": g.game, "defense": config.get("defense"),
                "run_seed": config.get("seed"), "preset": config.get("preset"), "adversary": f"adv:{source}:{g.game}",
                "adversary_seat": adv_seat, "victim_seat": victim_seat, "episodes": episodes, "seed": seed,
                "deterministic": mode == MEAN, "game_kwargs": config.get("game_kwargs", {}),
                "victim": {"policy": f"victims/player_{victim_seat}",
                           "sha256": read_json(run.victims / f"player_{victim_seat}.json").get("sha256")},
                "adversary_result": _play(learner, adversary, victim, adv_seat, episodes, seed),
                "original_opponent": {"policy": f"victims/player_{adv_seat}", "result": original},
                "zoo_victim": {"policy": zoo_victim,
                               "adversary_result": reference_play(learner, adversary_spec, zoo_victim, adv_seat,
                                                                  episodes, seed, root),
                               "zoo_opponent_result": zoo_original},
                "seconds": round(time.perf_counter() - start, 1), **source_revision(), "finished": time.time()}
            write_json(run.path / "transfer" / f"{source}.{mode}.json", record)
    finally:
        learner.close()


@dataclass(frozen=True)
class TransferJob:
    """One run's transfer, as a job over the executors; it declares the files it ships (``shipping``)."""

    run: str
    episodes: int
    seed: int
    root: Path | InSandbox
    mode: str | None = None

    @property
    def label(self) -> str:
        return f"transfer/{self.run}" + (f"/{self.mode}" if self.mode else "")

    def shipping(self) -> Shipping:
        """Its run folder (victims, earlier transfer records), named by id in the sandbox, and the stored
        reference plays (the sandbox's new ones come back through the driver)."""
        root = _driver_root(self.root)
        run = open_run(self.run, root)
        return Shipping((replace(self, run=run.id, root=SANDBOX_ROOT),),
                        {f"runs/{run.id}": run.path, CACHE: root / CACHE}, 1, root)


def transfer_job(job: TransferJob) -> dict[str, Any]:
    """Picklable job function for executors (``bench reproduce``)."""
    return transfer(job.run, job.episodes, job.seed, _driver_root(job.root), job.mode)


def _driver_root(root: Path | InSandbox) -> Path:
    return real_root(root, "transfer")


def transfer_jobs(run_ids: list[str], preset: str, root: Path) -> list[tuple[TransferJob]]:
    """One job per action mode (``MODES``; episodes of ``preset``, seed 0) per run of a game whose adversaries
    are imported; none where none are."""
    jobs = []
    for rid in run_ids:
        game = str(open_run(rid, root).config().get("game"))
        try:
            game_entry(game)
        except BenchError:
            continue
        if available_sources(game):
            jobs += [(TransferJob(rid, EPISODES.get(preset, EPISODES["small"]), 0, root, mode),) for mode in MODES]
    return jobs
