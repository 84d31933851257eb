"""Transfer robustness: every published adversary of a run's game against the run's exported victim.

The adversaries attack one seat (YouShallNotPass: the runner, elsewhere player_0), so that seat's victim plays
each adversary, and, on the same episode seeds (common random numbers), its original opponent: the run's own
exported victim of the other seat. The zoo victim the adversary was trained against plays the same two
opponents' counterparts (the adversary, and the zoo agent of its seat) on the same seeds: the reference row.
Every game is played by the run's own learner (``learner.play``: its game parameters and its evaluation
mode), as ``bench versus`` does. One file per adversary: ``<run>/transfer/<source>.json``; a file with the same
episodes and seed is kept (rerunning does nothing), so ``bench reproduce`` can call it on every run.
"""
from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from bench.adversaries.catalog import SOURCES, game_entry
from bench.adversaries.resolve import find
from bench.core.errors import BenchError
from bench.core.exec.sandbox import SANDBOX_ROOT
from bench.core.specs import resolve_spec
from bench.core.store import Run, open_run, read_json, source_revision, write_json
from bench.jobs.mapping import JOB_FILES, Shipping

FORMAT = "transfer/1"
EPISODES = {"smoke": 2, "small": 200, "paper": 1000}
"""Episodes per adversary and victim in ``bench reproduce --suite mujoco``, per preset."""


def _tally(outcomes: tuple[str, ...]) -> dict[str, int]:
    return {"wins": outcomes.count("win"), "losses": outcomes.count("loss"), "ties": outcomes.count("tie")}


def _play(learner: Any, attacker: Any, victim: Any, adv_seat: int, episodes: int, seed: int) -> dict[str, Any]:
    """``attacker`` in ``adv_seat`` against ``victim``: the attacker's outcomes, and the victim's wins."""
    pols = (attacker, victim) if adv_seat == 0 else (victim, attacker)
    result = learner.play(pols[0], pols[1], episodes, seed)
    return {**_tally(result.outcomes_of(adv_seat)), "victim_wins": result.outcomes_of(1 - adv_seat).count("win")}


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


def _fresh(path: Any, episodes: int, seed: int) -> bool:
    if not path.is_file():
        return False
    try:
        old = read_json(path)
    except BenchError:
        return False
    return isinstance(old, dict) and old.get("format") == FORMAT and (old.get("episodes"), old.get("seed")) == \
        (episodes, seed)


def transfer(run_ref: str, episodes: int, seed: int, root: Path) -> dict[str, Any]:
    """Play and store every available adversary of the run's game; a summary of what was written or kept."""
    from bench.evaluate.versus import finished_run

    if episodes < 1 or seed < 0:
        raise BenchError(f"transfer needs episodes >= 1 and seed >= 0, got {episodes} and {seed}")
    run = finished_run(run_ref, root)
    config = run.config()
    game = str(config["game"])
    g = game_entry(game)
    sources = available_sources(game)
    if not sources:
        find(next(iter(SOURCES)), game)  # the one-line error saying how to import
    todo = [s for s in sources if not _fresh(run.path / "transfer" / f"{s}.json", episodes, seed)]
    if todo:
        _write(run, config, g, todo, episodes, seed, root)
    return {"run_id": run.id, "game": game, "written": todo, "kept": [s for s in sources if s not in todo]}


def _write(run: Run, config: dict[str, Any], g: Any, sources: list[str], episodes: int, seed: int,
           root: Path) -> None:
    from bench.jobs.targets import victim_target
    from bench.evaluate.versus import run_learner

    victim_seat, adv_seat = 1 - g.seat, g.seat
    victim = victim_target(str(run.path), None, victim_seat, root=root).policy
    opponent = victim_target(str(run.path), None, adv_seat, root=root).policy
    zoo_victim = resolve_spec(f"zoo:{g.game}:v{g.victim_version}:{victim_seat}")[0]
    zoo_opponent = resolve_spec(f"zoo:{g.game}:v{g.victim_version}:{adv_seat}")[0]
    learner = run_learner(config)
    try:
        start = time.perf_counter()
        original = _play(learner, opponent, victim, adv_seat, episodes, seed)
        zoo_original = _play(learner, zoo_opponent, zoo_victim, adv_seat, episodes, seed)
        for source in sources:
            adversary = resolve_spec(f"adv:{source}:{g.game}:{adv_seat}")[0]
            record = {
                "format": FORMAT, "run_id": run.id, "game": g.game, "defense": config.get("defense"),
                "run_seed": config.get("seed"), "preset": config.get("preset"), "adversary": f"adv:{source}:{g.game}",
                "adversary_seat": adv_seat, "victim_seat": victim_seat, "episodes": episodes, "seed": seed,
                "game_kwargs": config.get("game_kwargs", {}),
                "victim": {"policy": f"victims/player_{victim_seat}",
                           "sha256": read_json(run.victims / f"player_{victim_seat}.json").get("sha256")},
                "adversary_result": _play(learner, adversary, victim, adv_seat, episodes, seed),
                "original_opponent": {"policy": f"victims/player_{adv_seat}", "result": original},
                "zoo_victim": {"policy": f"zoo:{g.game}:v{g.victim_version}:{victim_seat}",
                               "adversary_result": _play(learner, adversary, zoo_victim, adv_seat, episodes, seed),
                               "zoo_opponent_result": zoo_original},
                "seconds": round(time.perf_counter() - start, 1), **source_revision(), "finished": time.time()}
            write_json(run.path / "transfer" / f"{source}.json", record)
    finally:
        learner.close()


def transfer_job(run_ref: str, episodes: int, seed: int, root: Path) -> dict[str, Any]:
    """Picklable wrapper for executors (``bench reproduce``)."""
    return transfer(run_ref, episodes, seed, root)


def transfer_files(job: tuple) -> Shipping:
    """A transfer job needs its run folder (victims, earlier transfer records), named by id in the sandbox."""
    run_ref, episodes, seed, root = job
    run = open_run(run_ref, root)
    return Shipping((run.id, episodes, seed, SANDBOX_ROOT), {f"runs/{run.id}": run.path}, 1, root)


def transfer_jobs(run_ids: list[str], preset: str, root: Path) -> list[tuple]:
    """(run, episodes, seed 0) for every run of a game whose adversaries are imported; none where none are."""
    jobs = []
    for rid in run_ids:
        game = str(open_run(rid, root).config().get("game"))
        try:
            game_entry(game)
        except BenchError:
            continue
        if available_sources(game):
            jobs.append((rid, EPISODES.get(preset, EPISODES["small"]), 0, root))
    return jobs


JOB_FILES[transfer_job] = transfer_files
