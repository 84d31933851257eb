"""A cell's outcomes do not depend on how many games step side by side (``max_envs``): the same cell of the zoo
SumoAnts agents (recurrent, batched forward passes, sampled actions) played at two batch sizes gives identical
returns and verdicts, on the batched twin and on ParallelEnvs. Two broken variants fail the same check: episode
seeds drawn from an episode's place in its batch, and a forward pass shaped by the batch (``ROWS`` = the batch)."""
from __future__ import annotations

from typing import Any, Callable

import pytest

from bench.core import rollout, vec_play
from bench.core.learner import PlayResult
from bench.core.seeding import derive
from bench.zoo.resolve import resolve_victim

GAME, KWARGS, EPISODES, SEED = "sumo_ants", {"max_cycles": 20}, 10, 5
SIZES = (3, 10)


@pytest.fixture(scope="module")
def zoo_pair() -> tuple[Any, Any]:
    return resolve_victim("zoo:sumo_ants:v1", seat=0)[0], resolve_victim("zoo:sumo_ants:v1", seat=1)[0]


def _cell(pols: tuple[Any, Any], vec_env: str, max_envs: int) -> PlayResult:
    return vec_play.play(GAME, KWARGS, pols, EPISODES, SEED, False, vec_env, threads=1, max_envs=max_envs)


def _same(a: PlayResult, b: PlayResult) -> bool:
    return bool((a.returns == b.returns).all()) and (a.outcomes, a.outcomes_1) == (b.outcomes, b.outcomes_1)


def _invariant(pols: tuple[Any, Any], vec_env: str, before: Callable[[int], None] = lambda n: None) -> bool:
    results = []
    for n in SIZES:
        before(n)
        results.append(_cell(pols, vec_env, n))
    return _same(*results)


@pytest.mark.parametrize("vec_env", ["batch", "dummy"])
def test_outcomes_do_not_depend_on_the_batch_size(zoo_pair: tuple[Any, Any], vec_env: str) -> None:
    assert _invariant(zoo_pair, vec_env)


def test_both_paths_play_the_same_episodes(zoo_pair: tuple[Any, Any]) -> None:
    assert _same(_cell(zoo_pair, "batch", 4), _cell(zoo_pair, "dummy", 7))


def test_seeds_from_the_place_in_the_batch_break_it(zoo_pair: tuple[Any, Any],
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    size = {"n": SIZES[0]}
    monkeypatch.setattr(vec_play, "episode_seed", lambda seed, e: derive(seed, 3, e % size["n"]))
    assert not _invariant(zoo_pair, "batch", lambda n: size.update(n=n))


def test_a_forward_pass_shaped_by_the_batch_breaks_it(zoo_pair: tuple[Any, Any],
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    assert not _invariant(zoo_pair, "batch", lambda n: monkeypatch.setattr(rollout, "ROWS", n))
