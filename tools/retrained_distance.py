"""How far each retrained victim of one game sits from the zoo agent it could have started from, tensor by tensor
(``results/literature_victims/README.md``, the SumoHumans gleave2020 investigation).

Usage: ``python tools/retrained_distance.py [GAME] [CLONE]``, GAME default ``sumo_humans``, CLONE a folder holding
``MuJoCo/retrained-victim`` of ``nuwuxian/rl_adv_valuediff`` (default: the shared byte copy). For every retrained
victim of GAME it converts the original file as ``bench literature import`` does, then prints, against the zoo
agent of every version: the median and largest relative L2 distance ``|t - zoo| / |zoo|`` over the tensors the
file holds, and each policy's mean action standard deviation; for an LSTM victim also the distance of its LSTM
kernel with the four gate blocks rotated by one (the broken variant the check must catch).

Why: fine-tuning moves a policy a little, so the tensors of a correctly converted victim lie near those of the
zoo version it was retrained from and far from the others; a wrongly placed array (two tensors swapped, a gate
order lost) would stand out as a tensor far from every version. A ``.pkl`` victim placed like a ``.npy`` one
should look like one.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from bench.literature import catalog as cat
from bench.literature.convert import trainable_shapes
from bench.literature.importer import retrained_file, retrained_policy_tensors
from bench.zoo.catalog import entry_for
from bench.zoo.files import zoo_tensors
from bench.zoo.resolve import find_zoo_file

SHARED = Path(__file__).resolve().parents[1] / ".." / "shared" / "reference" / "literature" / "rl_adv_valuediff"


def _zoo_versions(game: str, seat: int) -> dict[int, dict[str, np.ndarray]]:
    entry = entry_for(game, seat)
    found = {v: find_zoo_file(entry, v) for v in range(1, 5)}
    return {v: zoo_tensors(path)[0] for v, path in found.items() if path is not None}


def main(game: str, clone: Path) -> None:
    root = clone / "MuJoCo" / "retrained-victim"
    for v in cat.retrained_victims():
        if v.game != game:
            continue
        seat, file = v.seats[0], retrained_file(root, v)
        tensors, layout, zoo_name = retrained_policy_tensors(file, v)
        names = [n for n, _ in trainable_shapes(layout)]
        std = float(np.exp(tensors["logstd"]).mean())
        print(f"{v.spec(seat)} ({file.name}, filter {zoo_name}): mean action std {std:.3f}")
        for version, zoo in _zoo_versions(game, seat).items():
            rel = {n: float(np.linalg.norm(tensors[n] - zoo[n]) / (np.linalg.norm(zoo[n]) + 1e-12)) for n in names}
            worst = max(rel, key=rel.get)
            print(f"  zoo v{version} (std {float(np.exp(zoo['logstd']).mean()):.3f}): median relative distance "
                  f"{np.median(list(rel.values())):.3f}, largest {rel[worst]:.3f} ({worst})"
                  + _rotated(tensors, zoo))


def _rotated(tensors: dict[str, np.ndarray], zoo: dict[str, np.ndarray]) -> str:
    """The LSTM kernel's distance with its gate blocks rotated (empty for an MLP)."""
    name = "policy/lstm/kernel"
    if name not in tensors:
        return ""
    k = tensors[name]
    rotated = np.roll(k, k.shape[1] // 4, axis=1)
    return f"; gate blocks rotated: {float(np.linalg.norm(rotated - zoo[name]) / np.linalg.norm(zoo[name])):.3f}"


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "sumo_humans", Path(sys.argv[2]) if len(sys.argv) > 2 else SHARED)
