"""The zoo agents' batched interface (one pass over N games, ``bench.core.vec_env`` and payoff play) gives what N
copies stepped one by one give: means within float32 rounding of a matrix product (relative 1e-5 of the largest
mean; a batch rounds otherwise than N vector products, measured up to 1.8e-5 absolute on means of order 10),
per-episode recurrent state (a reset row starts again from zeros), and the sampled actions of copies seeded
alike, exactly given the same means."""
from __future__ import annotations

import copy

import numpy as np
import pytest

from bench.zoo.files import zoo_policy_from_file
from tests.zoo import zoo_file

CASES = ["sumo__ants__agent_parameters-v1.npy", "you-shall-not-pass__agent1_parameters-v1.npy",
         "kick-and-defend__defender__agent2_parameters-v1.npy"]
RTOL = 1e-5


def _close(got: np.ndarray, want: np.ndarray) -> bool:
    return bool(np.abs(got - want).max() <= RTOL * max(1.0, float(np.abs(want).max())))


@pytest.mark.parametrize("name", CASES)
def test_batched_means_and_state_follow_the_copies(name: str) -> None:
    policy, _ = zoo_policy_from_file(zoo_file(name), seed=0)
    n, rng = 4, np.random.default_rng(1)
    mean, std = policy._mean.numpy(), policy._std.numpy()
    copies = [copy.deepcopy(policy) for _ in range(n)]
    state = policy.initial_state(n)
    for t in range(12):
        if t == 6:  # row 2's episode ends: its state and its copy start again
            state = policy.reset_rows(state, np.array([2]))
            copies[2].reset()
        obs = mean + std * rng.normal(size=(n, mean.size))
        means, state = policy.mean_actions(obs, state)
        want = np.stack([c.mean_action(o) for c, o in zip(copies, obs)])
        assert means.shape == want.shape and _close(means, want), t
    if state is not None:
        picked = policy.select_rows(state, np.array([3, 0]))
        np.testing.assert_array_equal(picked[1], state[1][[3, 0]])


def test_a_stale_state_is_caught_and_sampled_actions_match_seeded_copies() -> None:
    policy, _ = zoo_policy_from_file(zoo_file(CASES[0]), seed=0)
    obs = policy._mean.numpy()[None].repeat(2, 0)
    state = policy.initial_state(2)
    first, state = policy.mean_actions(obs, state)
    second, _ = policy.mean_actions(obs, state)
    assert not _close(second, first)  # the LSTM state moves: a batch that forgot it would fail the test above
    means = np.stack([first[0], first[1]])
    got = policy.actions(means, False, [np.random.default_rng(5), np.random.default_rng(6)])
    want = []
    for seed, m in zip((5, 6), means):
        c = copy.deepcopy(policy)
        c.seed(seed)
        c.mean_action = lambda _o, m=m: m  # the same mean: only the noise and its arithmetic are compared
        want.append(c.predict(obs[0], deterministic=False))
    np.testing.assert_array_equal(got, np.stack(want))
    np.testing.assert_array_equal(policy.actions(means, True, []), means.astype(np.float32))
