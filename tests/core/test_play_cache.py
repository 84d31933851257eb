"""Stored plays (``bench.core.play_cache``): a row is reused only where every input is the same. Each changed
input (a game parameter, a policy file's bytes, the episodes, the action mode, the seed, the play path) plays
again; a key that omits an input (the broken variants) hands back a stale row, which the same check catches."""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest

from bench.core import play_cache
from bench.core.learner import PlayResult

BASE: dict[str, Any] = {"game": "sumo_ants", "game_kwargs": {"max_cycles": 20}, "episodes": 4, "seed": 0,
                        "deterministic": False, "vec_env": "batch"}
CHANGES: dict[str, Callable[[dict[str, Any], Path], None]] = {
    "game kwarg": lambda k, f: k.update(game_kwargs={"max_cycles": 21}),
    "policy file": lambda k, f: f.write_bytes(b"other weights"),
    "episodes": lambda k, f: k.update(episodes=5),
    "mode": lambda k, f: k.update(deterministic=True),
    "seed": lambda k, f: k.update(seed=1),
    "play path": lambda k, f: k.update(vec_env="dummy"),
}
"""Each input changed on its own, after the base row was stored."""

KeyMaker = Callable[..., play_cache.PlayKey]


def _key(make: KeyMaker, inputs: dict[str, Any], files: tuple[Path, Path]) -> play_cache.PlayKey:
    return make(inputs["game"], inputs["game_kwargs"], ("zoo:a", "zoo:b"), ((files[0],), (files[1],)),
                inputs["episodes"], inputs["seed"], inputs["deterministic"], inputs["vec_env"], [])


def _stale(make: KeyMaker, change: str, tmp: Path) -> bool:
    """Whether the row stored before ``change`` comes back after it."""
    files = (tmp / "p0.safetensors", tmp / "p1.safetensors")
    files[0].write_bytes(b"weights 0")
    files[1].write_bytes(b"weights 1")
    plays = []

    def play() -> PlayResult:
        plays.append(1)
        return PlayResult(np.full((1, 2), float(len(plays))), ("win",), 1, ("loss",))

    inputs = dict(BASE)
    play_cache.cached(tmp / "results", _key(make, inputs, files), play)
    CHANGES[change](inputs, files[0])
    again = play_cache.cached(tmp / "results", _key(make, inputs, files), play)
    return len(plays) == 1 and again.returns[0, 0] == 1.0


@pytest.mark.parametrize("change", list(CHANGES))
def test_a_changed_input_never_reuses_a_row(tmp_path: Path, change: str) -> None:
    assert not _stale(play_cache.play_key, change, tmp_path)


def test_the_same_inputs_reuse_the_row(tmp_path: Path) -> None:
    files = (tmp_path / "a", tmp_path / "b")
    for f in files:
        f.write_bytes(b"w")
    key = _key(play_cache.play_key, BASE, files)
    first = play_cache.cached(tmp_path, key, lambda: PlayResult(np.array([[0.5, -0.25]]), ("win",), 7, ("tie",)))
    again = play_cache.cached(tmp_path, key, lambda: pytest.fail("played again"))  # type: ignore[arg-type]
    np.testing.assert_array_equal(again.returns, first.returns)
    assert (again.outcomes, again.outcomes_1, again.samples) == (("win",), ("tie",), 7)


def _omitting(field: str, value: Any) -> KeyMaker:
    return lambda *args: replace(play_cache.play_key(*args), **{field: value})


@pytest.mark.parametrize("change,broken", [
    ("game kwarg", _omitting("game_kwargs", ())), ("policy file", _omitting("files", ("", ""))),
    ("episodes", _omitting("episodes", 0)), ("mode", _omitting("deterministic", False)),
    ("seed", _omitting("seed", 0)), ("play path", _omitting("vec_env", ""))])
def test_a_key_that_omits_an_input_fails_the_check(tmp_path: Path, change: str, broken: KeyMaker) -> None:
    assert _stale(broken, change, tmp_path)


def test_the_code_version_follows_the_play_path() -> None:
    """A play module's source is part of the key (a changed play loop is a new key)."""
    assert play_cache.code_version(["bench.core.rollout"]) != play_cache.code_version(["bench.core.seeding"])
