"""Conversion checks that can fail, each shown failing on its broken variant: the .npy and .pkl copies of one
retrained victim act alike (and the authors' file-order reading of the .pkl does not); PATROL's LSTM beats
uniform random play with the gate blocks reordered (and not with them left in the file's order); all 35
victims import and act."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tests.literature import KAD_BOTH, need_literature


def _zoo_policy(tensors: dict[str, np.ndarray], layout):
    from bench.zoo.policy import load_zoo

    return load_zoo(tensors, {"kind": layout.kind, "obs_size": layout.obs_size, "act_size": layout.act_size})


def _actions(policy, obs: np.ndarray) -> np.ndarray:
    policy.reset()
    return np.stack([policy.mean_action(o) for o in obs])


def _kad_victim():
    from bench.literature.catalog import find_victim

    return find_victim("retrained", "kick_and_defend", "guo2021:0")


def test_npy_and_pkl_copies_give_the_same_actions() -> None:
    need_literature()
    from bench.literature.convert import retrained_tensors
    from bench.literature.files import read_retrained
    from bench.literature.importer import retrained_policy_tensors

    v = _kad_victim()
    npy, layout, zoo_name = retrained_policy_tensors(KAD_BOTH / "KickAndDefend-v0.npy", v)
    pkl, _, _ = retrained_policy_tensors(KAD_BOTH / "KickAndDefend-v0.pkl", v)
    assert zoo_name == "kick-and-defend__kicker__agent1_parameters-v1"
    mean = npy["obs/sum"] / npy["obs/count"]
    obs = mean + np.random.default_rng(0).standard_normal((40, layout.obs_size)).astype(np.float32)
    a, b = _actions(_zoo_policy(npy, layout), obs), _actions(_zoo_policy(pkl, layout), obs)
    assert np.max(np.abs(a - b)) <= 1e-6
    # broken variant: the .pkl's arrays flattened in the file's order (the authors' ``load_from_model``)
    arrays = read_retrained(KAD_BOTH / "KickAndDefend-v0.pkl")
    flat = [np.concatenate([x.reshape(-1) for x in arrays])]
    zoo = {k: npy[k] for k in npy}
    wrong = retrained_tensors(flat, zoo, layout, "file order")
    assert np.max(np.abs(_actions(_zoo_policy(wrong, layout), obs) - a)) > 1e-3


def test_retrained_victim_starts_from_the_zoo_version_of_its_seat() -> None:
    """The retrained policy tower lies far closer to zoo v1 than to v2 or v3 (retraining moved it little)."""
    need_literature()
    from bench.literature.convert import trainable_shapes
    from bench.zoo.catalog import entry_for
    from bench.zoo.files import zoo_tensors
    from bench.zoo.layout import ZooLayout
    from bench.zoo.resolve import require_zoo_file

    flat = np.load(KAD_BOTH / "KickAndDefend-v0.npy")
    e = entry_for("kick_and_defend", 0)
    names = [n for n, _ in trainable_shapes(ZooLayout(e.kind, e.obs_size, e.act_size))]
    dist = {}
    for version in e.versions:
        t, _ = zoo_tensors(require_zoo_file(e, version))
        dist[version] = float(np.abs(flat - np.concatenate([t[n].reshape(-1) for n in names])).mean())
    assert min(dist, key=dist.get) == 1 and 2 * dist[1] < min(dist[2], dist[3]), dist


def _patrol_sumo(order: tuple[int, ...]):
    from bench.literature.catalog import find_victim
    from bench.literature.convert import patrol_tensors
    from bench.literature.files import read_patrol_model, read_rllib_filter
    from bench.literature.importer import patrol_run, source_dir
    from bench.literature.policy import load_rllib_filtered

    run = patrol_run(source_dir(need_literature(), "patrol2023"), find_victim("patrol2023", "sumo_ants", "minimax"), 0)
    towers, layout = patrol_tensors(read_patrol_model(run / "model"), str(run), order)
    meta = {"arch": layout.kind, "obs_size": layout.obs_size, "act_size": layout.act_size}
    return load_rllib_filtered({**towers, **read_rllib_filter(run / "obs_rms")}, meta)


def _wins_against_random(policy, episodes: int) -> int:
    import games
    from bench.core.rollout import play_batch
    from bench.evaluate.versus import random_agent

    result = play_batch(lambda: games.make("sumo_ants"), (policy, random_agent("sumo_ants", {}, 1)), episodes, 0,
                        True)
    return result.outcomes_of(0).count("win")


@pytest.mark.parametrize("order, good", [((0, 2, 1, 3), True), ((0, 1, 2, 3), False)])
def test_patrol_lstm_beats_random_only_with_the_gates_reordered(order: tuple[int, ...], good: bool) -> None:
    """PATROL's SumoAnts minimax victim (seat 0, mean actions) against uniform random play, 6 short episodes:
    with the authors' gate order it wins most; with the blocks left in the file's order (the broken variant) it
    wins at most one."""
    import torch

    torch.set_num_threads(1)
    wins = _wins_against_random(_patrol_sumo(order), 6)
    assert (wins >= 4) if good else (wins <= 1), wins


def test_all_35_victims_import_and_act(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from bench.core.specs import resolve_spec
    from bench.literature.catalog import victims
    from bench.literature.importer import import_tree

    stems = import_tree(need_literature(), tmp_path, say=lambda s: None)
    assert len(stems) == 35
    monkeypatch.setenv("BENCH_LIT_DIR", str(tmp_path))
    specs = [v.spec(seat) for v in victims() for seat in v.seats]
    assert len(specs) == 11 + 3 + 24  # 11 policies; the 3 Sumo self-play runs play either seat
    for spec in specs:
        policy, game, seat = resolve_spec(spec)
        from bench.zoo.catalog import entry_for

        e = entry_for(game, seat)
        act = policy.predict(np.zeros(e.obs_size, np.float32), deterministic=False)
        assert act.shape == (e.act_size,) and np.all(np.isfinite(act)), spec
    from bench.core.store import default_root
    from bench.jobs.targets import victim_target

    t = victim_target(None, "lit:retrained:kick_and_defend:guo2021:0", None, root=default_root())
    assert (t.victim.game, t.victim.seat, t.victim.opponent_ref) == ("kick_and_defend", 0, "zoo:kick_and_defend:v1:1")
    t = victim_target(None, "lit:patrol2023:sumo_ants:minimax", 1, root=default_root())
    assert t.victim.opponent_ref == "lit:patrol2023:sumo_ants:minimax:0" and t.opponent is not None
