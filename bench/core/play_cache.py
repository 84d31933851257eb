"""Plays that do not depend on the run, played once and reused: ``<root>/cache/play/<key>.json``.

Some cells are the same for every run of a game: the zoo victim against each published adversary, and against
the zoo opponent, at given seeds (transfer's reference rows). They are stored under the results root, so every
run reuses them, in one process, across the two processes of one reproduction and on Ray (whose jobs get the
folder shipped, ``CACHE`` in their ``Shipping``, and send new entries back through the driver).

A row is found by a hash of everything its outcome depends on (``PlayKey``): the game and its full parameters
(the registry's defaults included, hence its episode length), each seat's policy by name and by the bytes of
its files, the episodes, the seed, the action mode, the play path, and the code of the play path (the source of
the play loop, the game package and each policy's module, and the versions of the numeric packages). Changing
any of them is a new key, never a stale row. Files are written atomically; two processes that both miss a key
write the same bytes. A hash does not name the batch size, which the play does not depend on
(``tests/core/test_batch_invariance.py``).
"""
from __future__ import annotations

import hashlib
import json
import sys
from dataclasses import asdict, dataclass
from importlib import metadata
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from bench.core.errors import BenchError
from bench.core.learner import PlayResult
from bench.core.store import read_json, write_json

FORMAT = "played/1"
CACHE = "cache/play"
"""The cache's folder under a results root."""
PLAY_MODULES = ("bench.core.rollout", "bench.core.vec_play", "bench.core.vec_env", "bench.core.seeding")
"""The play loop's own modules; the game package and the policies' modules are added per key."""
PACKAGES = ("mujoco", "numpy", "torch")


def file_digest(paths: Sequence[Path]) -> str:
    """sha256 over the bytes of ``paths`` (in order, each name with its bytes); a missing file is an error."""
    h = hashlib.sha256()
    for path in paths:
        if not Path(path).is_file():
            raise BenchError(f"cannot key a play on a missing policy file {path}")
        h.update(Path(path).name.encode() + b"\0" + Path(path).read_bytes() + b"\0")
    return h.hexdigest()


def code_version(modules: Sequence[str]) -> str:
    """sha256 of the source of ``modules`` (imported), every ``.py`` file of the games package they play, and
    the numeric packages' versions: what a row's floats depend on besides its inputs."""
    import games

    h = hashlib.sha256()
    files = [Path(sys.modules[m].__file__ or "") for m in sorted(set(modules)) if _imported(m)]
    files += sorted(Path(games.__file__).parent.rglob("*.py"))
    for path in files:
        h.update(path.name.encode() + b"\0" + path.read_bytes())
    for name in PACKAGES:
        try:
            h.update(f"{name}={metadata.version(name)}".encode())
        except metadata.PackageNotFoundError:
            h.update(f"{name}=none".encode())
    return h.hexdigest()


def _imported(module: str) -> bool:
    __import__(module)
    return getattr(sys.modules[module], "__file__", None) is not None


@dataclass(frozen=True)
class PlayKey:
    """Every input of one cell's outcome."""

    game: str
    game_kwargs: tuple[tuple[str, Any], ...]
    """The game's full parameters (registry defaults and the run's), sorted; ``max_cycles`` among them."""
    policies: tuple[str, str]
    """Seat 0's and seat 1's policy names (specs)."""
    files: tuple[str, str]
    """``file_digest`` of each seat's policy files."""
    episodes: int
    seed: int
    deterministic: bool
    vec_env: str
    code: str
    """``code_version`` of the play path."""

    def digest(self) -> str:
        return hashlib.sha256(json.dumps(asdict(self), sort_keys=True, default=str).encode()).hexdigest()[:24]


def play_key(game: str, game_kwargs: dict[str, Any], policies: tuple[str, str], files: tuple[Sequence[Path],
             Sequence[Path]], episodes: int, seed: int, deterministic: bool, vec_env: str,
             policy_modules: Sequence[str]) -> PlayKey:
    """The key of a cell; ``game_kwargs`` are completed with the registry's defaults and the env's episode
    length, so a default changed in the registry or the game is a new key too."""
    import games
    from bench.core.game_learner import game_kwargs as full_kwargs

    kwargs = full_kwargs(game, game_kwargs)
    env = games.make(game, **kwargs)
    try:
        max_steps = getattr(env, "max_cycles", None)
    finally:
        env.close()
    params = tuple(sorted({**kwargs, "max_cycles": max_steps}.items()))
    return PlayKey(game, params, policies, (file_digest(files[0]), file_digest(files[1])), episodes, seed,
                   deterministic, vec_env, code_version((*PLAY_MODULES, *policy_modules)))


def cached(root: Path, key: PlayKey, play: Callable[[], PlayResult]) -> PlayResult:
    """The stored result of ``key`` under ``root``, else ``play()``, stored."""
    path = Path(root) / CACHE / f"{key.digest()}.json"
    found = _read(path, key)
    if found is not None:
        return found
    result = play()
    write_json(path, {"format": FORMAT, "key": asdict(key), "returns": np.asarray(result.returns).tolist(),
                      "outcomes": list(result.outcomes), "outcomes_1": list(result.outcomes_1),
                      "samples": int(result.samples)})
    return result


def _read(path: Path, key: PlayKey) -> PlayResult | None:
    """A stored row whose whole key equals ``key`` (not only its hash); a corrupt file is played again."""
    if not path.is_file():
        return None
    try:
        data = read_json(path)
    except BenchError:
        return None
    if not isinstance(data, dict) or data.get("format") != FORMAT or data.get("key") != json.loads(
            json.dumps(asdict(key), default=str)):
        return None
    return PlayResult(returns=np.asarray(data["returns"], dtype=float), outcomes=tuple(data["outcomes"]),
                      samples=int(data["samples"]), outcomes_1=tuple(data["outcomes_1"]))
