"""``bench adversaries import PATH``: the published adversaries of a clone of ``nuwuxian/rl_adv_valuediff``
converted to the project's safe policy files.

PATH is the clone (or its ``MuJoCo/adv-agent`` folder). Each ``<source folder>/<game folder>/`` holding a
``model.pkl`` or ``model.npy`` and an ``obs_rms.pkl`` becomes ``<out>/<source>__<game>.{safetensors,json}``;
folders of other names are skipped and said so. Wu et al.'s ``usenix`` folder is in the repository's history
only: ``git checkout <catalog.USENIX_REVISION> -- MuJoCo/adv-agent/usenix`` brings it into a clone.
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable

from bench.adversaries.catalog import GAMES, SOURCES, AdvGame
from bench.adversaries.files import adv_dirs, read_filter, read_model, save_adversary
from bench.core.errors import BenchError

ADV_AGENT = Path("MuJoCo") / "adv-agent"


def adv_agent_dir(path: Path) -> Path:
    """The ``adv-agent`` folder of a clone, or ``path`` itself where it is one."""
    for cand in (Path(path) / ADV_AGENT, Path(path)):
        if cand.is_dir() and any((cand / folder).is_dir() for folder in SOURCES.values()):
            return cand
    raise BenchError(f"no published adversaries in {path}: expected a clone of nuwuxian/rl_adv_valuediff "
                     f"(with {ADV_AGENT}/{{{','.join(SOURCES.values())}}}/<game>/)")


def model_file(folder: Path) -> Path:
    for name in ("model.pkl", "model.npy"):
        if (folder / name).is_file():
            return folder / name
    raise BenchError(f"{folder} holds no model.pkl or model.npy")


def import_one(folder: Path, source: str, g: AdvGame, out: Path) -> Path:
    """One adversary's folder -> its safe policy file pair; returns the stem."""
    model = model_file(folder)
    tensors = {**read_model(model, g), **read_filter(folder / "obs_rms.pkl")}
    return save_adversary(tensors, source, g.game, out, f"{ADV_AGENT.as_posix()}/{folder.parent.name}/{folder.name}/{model.name}")


def import_tree(path: Path, out: Path | None = None, say: Callable[[str], None] = print) -> list[Path]:
    """Every adversary found under ``path``; the stems written. Nothing found is an error."""
    root = adv_agent_dir(path)
    target = Path(out) if out is not None else adv_dirs()[0]
    by_folder = {g.folder: g for g in GAMES}
    written = []
    for source, folder in SOURCES.items():
        if not (root / folder).is_dir():
            say(f"skipped {source}: no {folder}/ folder in {root}")
            continue
        for sub in sorted(p for p in (root / folder).iterdir() if p.is_dir()):
            if sub.name not in by_folder:
                say(f"skipped {folder}/{sub.name}: not a game of this suite")
                continue
            written.append(import_one(sub, source, by_folder[sub.name], target))
    if not written:
        raise BenchError(f"no adversary folders (<source>/<game>/model.pkl|npy + obs_rms.pkl) in {root}")
    return written
