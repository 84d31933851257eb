"""Mixture policies: one member per episode, one file pair, loadable wherever a policy is."""
import copy
import hashlib

import numpy as np
import pytest

from bench.core.errors import BenchError
from bench.core.gaussian import GaussianConfig, GaussianLearner, GaussianPolicy
from bench.core.policy import MixturePolicy, load_policy, load_policy_with_meta, read_policy_files, save_policy

OBS = np.zeros(1, np.float32)


def mixture(seed: int = 0) -> MixturePolicy:
    return MixturePolicy([GaussianPolicy(-1.0, -2.0), GaussianPolicy(0.5, -1.0), GaussianPolicy(2.0, 0.0)],
                         [0.2, 0.0, 0.8], seed=seed)


def test_single_policy_files_are_unchanged(tmp_path):
    # the bytes the format wrote before mixtures existed (sha256 of safetensors + json)
    stem = tmp_path / "p"
    save_policy(stem, {"mean": np.array([0.25], np.float32), "log_std": np.array([-1.0], np.float32)},
                {"kind": "gaussian", "game": "euclidean_1", "player": 0})
    blob = stem.with_suffix(".safetensors").read_bytes() + stem.with_suffix(".json").read_bytes()
    assert hashlib.sha256(blob).hexdigest() == "634db8de6b5cd4bd081e1dcb0a96c2069f1728a2a141641bdc422cb94597dc4b"


def test_one_member_per_episode_with_the_mixture_weights():
    mix = mixture()
    actions = []
    for _ in range(4000):
        mix.reset()
        first = float(mix.predict(OBS)[0])
        assert float(mix.predict(OBS)[0]) == first  # the member holds for the whole episode
        actions.append(first)
    values, counts = np.unique(actions, return_counts=True)
    assert list(values) == [-1.0, 2.0]  # the zero-weight member never plays
    assert counts[1] / 4000 == pytest.approx(0.8, abs=0.03)


def test_batched_sample_draws_a_member_per_game():
    mix = mixture()
    rng = np.random.default_rng(3)
    draws = mix.sample(rng, 20000)
    near_minus_one = np.abs(draws + 1.0) < 0.6  # std 0.135 around -1; the std-1 member around 2 rarely lands here
    assert near_minus_one.mean() == pytest.approx(0.2, abs=0.03)
    assert draws[~near_minus_one].std() == pytest.approx(1.0, abs=0.05)
    again = mix.sample(np.random.default_rng(3), 20000)
    assert np.array_equal(draws, again)


def test_deep_copies_draw_independent_but_reproducible_streams():
    def sequences(mix):
        copies = [copy.deepcopy(mix) for _ in range(2)]
        out = []
        for c in copies:
            seq = []
            for _ in range(50):
                c.reset()
                seq.append(float(c.predict(OBS)[0]))
            out.append(seq)
        return out

    first, second = sequences(mixture(seed=5))
    assert first != second
    assert sequences(mixture(seed=5)) == [first, second]


def test_file_round_trip_with_learner_written_members(tmp_path):
    from bench.core.policy import save_mixture

    learner = GaussianLearner({"game": 1}, GaussianConfig())
    mix = mixture(seed=7)
    stem = tmp_path / "victims" / "player_0"
    save_mixture(stem, mix, lambda m, s: learner.save(m, s, {"player": 0}), {"game": "euclidean_1", "player": 0})
    tensors, meta = read_policy_files(stem)
    assert meta["kind"] == "mixture" and [m["kind"] for m in meta["members"]] == ["gaussian"] * 3
    assert set(tensors) == {"mixture_weights"} | {f"member_{i}/{k}" for i in range(3) for k in ("mean", "log_std")}
    loaded, meta2 = load_policy_with_meta(stem)
    assert meta2["game"] == "euclidean_1" and isinstance(loaded, MixturePolicy)
    assert list(loaded.weights) == pytest.approx([0.2, 0.0, 0.8])
    assert [m.mean for m in loaded.members] == [-1.0, 0.5, 2.0] and loaded.seed == 7
    for _ in range(20):  # same seed, same episodes
        loaded.reset(), mix.reset()
        assert loaded.predict(OBS)[0] == mix.predict(OBS)[0]


def test_tampered_weights_and_bad_weights_are_one_line_errors(tmp_path):
    from bench.core.policy import save_mixture

    learner = GaussianLearner({"game": 1}, GaussianConfig())
    stem = tmp_path / "m"
    save_mixture(stem, mixture(), lambda m, s: learner.save(m, s, {}), {"game": "euclidean_1"})
    raw = bytearray(stem.with_suffix(".safetensors").read_bytes())
    raw[-1] ^= 1
    stem.with_suffix(".safetensors").write_bytes(bytes(raw))
    with pytest.raises(BenchError, match="sha256"):
        load_policy(stem)
    for weights in ([1.0], [0.0, 0.0, 0.0], [np.nan, 1.0, 1.0], [-1.0, 1.0, 1.0]):
        with pytest.raises(BenchError, match="mixture"):
            MixturePolicy(mixture().members, weights)


class Noisy:
    """A member with action noise whose copies spawn from it (as SB3 policies do) and that can be reseeded."""

    def __init__(self, seed: int) -> None:
        self.seed = seed
        self._rng = np.random.default_rng(seed)

    def reseeded(self, seed: int) -> "Noisy":
        return Noisy(seed)

    def __deepcopy__(self, memo):
        twin = Noisy(self.seed)
        twin._rng = self._rng.spawn(1)[0]
        return twin

    def reset(self) -> None:
        return None

    def predict(self, obs, deterministic=True):
        return np.array([self._rng.standard_normal()])


def test_copies_do_not_depend_on_earlier_copies_of_the_members():
    """What keeps MuJoCo resume exact: a rollout env's copy of a mixture opponent plays the same noise
    whether or not the pool members were copied before (by earlier iterations of the same process)."""
    def first_actions(members):
        twin = copy.deepcopy(MixturePolicy(members, [0.5, 0.5], seed=1))
        return [float(twin.predict(OBS)[0]) for _ in range(5)]

    fresh = first_actions([Noisy(3), Noisy(4)])
    used = [Noisy(3), Noisy(4)]
    for m in used:
        copy.deepcopy(m)  # advances the member's spawn counter
    assert first_actions(used) == fresh


def test_gaussian_cross_play_draws_a_member_per_game():
    learner = GaussianLearner({"game": 1}, GaussianConfig())  # f = x^2 - y^2 - 2x
    y_mix = MixturePolicy([GaussianPolicy(-1.0, -3.0), GaussianPolicy(1.0, -3.0)], [0.5, 0.5])
    res = learner.play(GaussianPolicy(1.0, 0.0), y_mix, 4000, seed=5)
    assert np.allclose(res.returns[:, 1], -2.0)  # f(1, +-1) = 1 - 1 - 2 for either member
    res = learner.play(mixture(), GaussianPolicy(0.0, 0.0), 4000, seed=5)  # members -1 (0.2) and 2 (0.8)
    f = res.returns[:, 1]
    assert set(np.round(f, 6)) == {3.0, 0.0} and np.mean(f == 3.0) == pytest.approx(0.2, abs=0.03)
    again = learner.play(mixture(), GaussianPolicy(0.0, 0.0), 4000, seed=5)
    assert np.array_equal(again.returns, res.returns)
