"""``bench literature import PATH``: the victims of a clone of ``Henrygwb/rl_robust_minimax`` and/or
``nuwuxian/rl_adv_valuediff`` (or of a folder holding both clones, named as the repositories) converted to
the project's safe policy files under ``lit_dirs()[0]`` (or ``--out``).

Every file is read with ``bench.literature.files`` (restricted unpickler), so a file that names any other
global is refused, one line, before anything in it runs. A retrained victim takes the zoo agent's filters
(and LSTM value tower) from the project's own zoo files (``bench.zoo.resolve``), never from the clone.
"""
from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Callable

from bench.core.errors import BenchError
from bench.core.policy import save_policy
from bench.core.store import default_root
from bench.literature import catalog as cat
from bench.literature.convert import patrol_tensors, retrained_tensors
from bench.literature.files import read_patrol_model, read_retrained, read_rllib_filter
from bench.literature.policy import KIND
from bench.zoo.catalog import entry_for
from bench.zoo.files import zoo_tensors
from bench.zoo.layout import ZooLayout
from bench.zoo.resolve import require_zoo_file

OUT_NAME = "literature_policies"
REPOS = {cat.PATROL: ("rl_robust_minimax", cat.PATROL_DIR), cat.RETRAINED: ("rl_adv_valuediff", cat.RETRAINED_DIR)}
PARAMS_KEPT = ("total_step", "lr", "num_workers", "LOAD_PRETRAINED_MODEL", "env_name")


def lit_dirs() -> list[Path]:
    """Where imported victims are looked up: ``BENCH_LIT_DIR`` if set, else ``<results root>/literature_policies``
    (read where used, like ``BENCH_ADV_DIR``)."""
    env = os.environ.get("BENCH_LIT_DIR")
    return [Path(env).expanduser()] if env else [default_root() / OUT_NAME]


def source_dir(path: Path, source: str) -> Path | None:
    """The victims' folder of ``source`` in a clone, in a folder of clones, or ``path`` itself."""
    repo, sub = REPOS[source]
    for cand in (Path(path).joinpath(*sub), Path(path) / repo / Path(*sub)):
        if cand.is_dir():
            return cand
    return Path(path) if Path(path).name == sub[-1] and Path(path).is_dir() else None


def _only_dir(folder: Path, prefix: str = "") -> Path:
    runs = sorted(p for p in folder.iterdir() if p.is_dir() and p.name.startswith(prefix)) if folder.is_dir() else []
    if len(runs) != 1:
        raise BenchError(f"expected one run folder{f' {prefix}*' if prefix else ''} in {folder}, found {len(runs)}")
    return runs[0]


def victim_game_dir(root: Path, v: cat.LitVictim) -> Path:
    """The folder of ``v``'s game in its source's tree (a clone may lack some)."""
    if v.source == cat.PATROL:
        return root / ("minimax" if v.name == "minimax" else "selfplay") / cat.PATROL_FOLDERS[v.game]
    return root / cat.ATTACK_FOLDERS[v.name.split(":")[0]] / cat.RETRAINED_FOLDERS[v.game]


def patrol_run(root: Path, v: cat.LitVictim, seat: int) -> Path:
    """The run folder of PATROL victim ``v`` in ``seat``."""
    folder, prefix = victim_game_dir(root, v), cat.SELFPLAY_RUNS.get(v.name, "")
    return _only_dir(folder if v.shared() else folder / f"party_{seat}", prefix)


def _origin(path: Path, root: Path) -> str:
    """``path`` as the repository names it (from the clone's root, ``MuJoCo/...``)."""
    return path.relative_to(root.parent.parent).as_posix()


def _params(run: Path) -> dict[str, Any]:
    """A few facts of the run's RLlib config (``params.json``, plain JSON) for the metadata."""
    try:
        params = json.loads((run / "params.json").read_text())
    except (OSError, ValueError):
        return {}
    return {k: params[k] for k in PARAMS_KEPT if isinstance(params, dict) and k in params}


def _base_meta(v: cat.LitVictim, seat: int | None, origin: str, layout: ZooLayout) -> dict[str, Any]:
    import games

    return {"game": v.game, "source": v.source, "name": v.name, "players": list(v.seats) if seat is None else [seat],
            "player": seat, "obs_size": layout.obs_size, "act_size": layout.act_size, "hidden": layout.hidden,
            "origin": origin, "physics": "mujoco131", "game_version": games.spec(v.game).version}


def import_patrol(root: Path, v: cat.LitVictim, seat: int, out: Path) -> Path:
    run = patrol_run(root, v, seat)
    origin = _origin(run, root)
    model, filt = read_patrol_model(run / "model"), read_rllib_filter(run / "obs_rms")  # both refused or read
    towers, layout = patrol_tensors(model, str(run / "model"))
    if filt["filter/mean"].size != layout.obs_size or layout.obs_size != entry_for(v.game, seat).obs_size:
        raise BenchError(f"{run}: observation size {layout.obs_size} / filter {filt['filter/mean'].size} do not fit "
                         f"{v.game} seat {seat} ({entry_for(v.game, seat).obs_size})")
    meta = {**_base_meta(v, None if v.shared() else seat, origin, layout), "kind": KIND, "arch": layout.kind,
            "method": v.name, "run": run.name, "rllib_config": _params(run),
            "obs_norm": "clip((obs - _M) / (sqrt(_S / (_n - 1)) + 1e-8), -clip, clip) (RLlib MeanStdFilter)",
            "lstm_cell": "TF BasicLSTMCell, forget_bias 0 (folded into the f-gate bias)"}
    stem = Path(out) / v.stem(seat)
    save_policy(stem, {**towers, **filt}, meta)
    return stem


def retrained_file(root: Path, v: cat.LitVictim) -> Path:
    """The victim's ``.npy`` (else its ``.pkl``) in ``<attack>/<Game>/<timestamp>-<seed>/``."""
    seed, folder = v.name.split(":")[1], victim_game_dir(root, v)
    runs = sorted(p for p in folder.iterdir() if p.is_dir() and p.name.endswith(f"-{seed}")) \
        if folder.is_dir() else []
    if len(runs) != 1:
        raise BenchError(f"expected one run folder *-{seed} in {folder}, found {len(runs)}")
    for suffix in (".npy", ".pkl"):
        files = sorted(runs[0].glob(f"*-v0{suffix}"))
        if files:
            return files[0]
    raise BenchError(f"{runs[0]} holds no <Game>-v0.npy or .pkl")


def retrained_policy_tensors(file: Path, v: cat.LitVictim) -> tuple[dict[str, Any], ZooLayout, str]:
    """A retrained victim's full zoo-layout tensors (the zoo agent's filters first), its layout and zoo file."""
    seat, version = v.seats[0], cat.victim_version(v.game)
    entry = entry_for(v.game, seat)
    zoo_path = require_zoo_file(entry, version, context=f"{v.spec(seat)}: ")
    zoo, _ = zoo_tensors(zoo_path)
    layout = ZooLayout(entry.kind, entry.obs_size, entry.act_size)
    return retrained_tensors(read_retrained(file), zoo, layout, str(file)), layout, f"{entry.prefix}-v{version}"


def import_retrained(root: Path, v: cat.LitVictim, out: Path) -> Path:
    file = retrained_file(root, v)
    tensors, layout, zoo_name = retrained_policy_tensors(file, v)
    adv, seed = v.name.split(":")
    origin = _origin(file, root)
    meta = {**_base_meta(v, v.seats[0], origin, layout), "kind": layout.kind, "adversary": adv, "seed": int(seed),
            "zoo_version": cat.victim_version(v.game), "filter_from": zoo_name,
            "obs_norm": "the zoo agent's: clip((obs - sum/count) / sqrt(max(sumsq/count - mean^2, 1e-2)), -5, 5)"}
    stem = Path(out) / v.stem(v.seats[0])
    save_policy(stem, tensors, meta)
    return stem


def import_tree(path: Path, out: Path | None = None, say: Callable[[str], None] = print) -> list[Path]:
    """Every literature victim found under ``path``; the stems written. Nothing found is an error."""
    if not Path(path).is_dir():
        raise BenchError(f"not a folder: {path}; expected a clone of Henrygwb/rl_robust_minimax or "
                         "nuwuxian/rl_adv_valuediff")
    target = Path(out) if out is not None else lit_dirs()[0]
    written: list[Path] = []
    for source in cat.SOURCES:
        root = source_dir(Path(path), source)
        if root is None:
            say(f"skipped {source}: no {'/'.join(REPOS[source][1])} in {path}")
            continue
        for v in (cat.patrol_victims() if source == cat.PATROL else cat.retrained_victims()):
            if not victim_game_dir(root, v).is_dir():
                say(f"skipped {v.source}:{v.game}:{v.name}: no {victim_game_dir(root, v).relative_to(root)}/")
                continue
            seats = (v.seats[0],) if v.shared() or len(v.seats) == 1 else v.seats
            for seat in seats:
                written.append(import_patrol(root, v, seat, target) if source == cat.PATROL
                               else import_retrained(root, v, target))
    if not written:
        raise BenchError(f"no literature victims in {path}: expected a clone of Henrygwb/rl_robust_minimax "
                         f"({'/'.join(cat.PATROL_DIR)}) or nuwuxian/rl_adv_valuediff ({'/'.join(cat.RETRAINED_DIR)})")
    return written
