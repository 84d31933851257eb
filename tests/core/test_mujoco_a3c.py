"""SP-A3C's MuJoCo learner: n-step returns, the actor-critic gradient, reproducibility with one worker,
lock-free writes by several worker processes, a critic that learns, and policy files like PPO's."""
from __future__ import annotations

import os
from typing import Any

import numpy as np
import pytest
import torch

from bench.core.errors import BenchError
from bench.core.frozen_env import FrozenOpponentEnv
from bench.core.game_learner import make_learner
from bench.core.a3c.models import actor_critic
from bench.core.a3c.mujoco import MujocoA3CLearner
from bench.core.a3c.segments import Segment, a3c_loss, nstep_returns
from bench.core.a3c.shared import ADAM_BETAS, ADAM_MOMENT_BOUND, SharedBlock, adam_update, trainable
from bench.core.policy import load_policy
from bench.core.sb3.settings import SB3Config

GAME = "sumo_ants"
SHORT = {"max_cycles": 30}


class Still:
    """A frozen opponent that never moves (zero torques)."""

    physics = None

    def predict(self, obs: np.ndarray, deterministic: bool = True) -> np.ndarray:
        return np.zeros(8, np.float32)

    def reset(self) -> None:
        return None


def a3c(workers: int, steps: int, game_kwargs: dict[str, Any] | None = None, **kw: Any) -> MujocoA3CLearner:
    """A learner whose budget 1 is ``steps`` env steps."""
    cfg = SB3Config(n_envs=1, n_steps=steps, a3c_workers=workers, **kw)
    learner = make_learner(GAME, {**SHORT, **(game_kwargs or {})}, cfg, "a3c")
    assert isinstance(learner, MujocoA3CLearner)
    return learner


def same(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> bool:
    return a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)


def test_nstep_returns_by_hand():
    """gamma = 0.5: a terminal step zeroes the tail, a truncation bootstraps from its own value, the segment's
    end from the bootstrap."""
    nan = float("nan")
    got = nstep_returns([1.0, 2.0, 4.0, 8.0], [nan, 0.0, 10.0, nan], bootstrap=16.0, gamma=0.5)
    np.testing.assert_allclose(got, [1 + 0.5 * 2, 2, 4 + 0.5 * 10, 8 + 0.5 * 16])


def test_gradient_step_raises_the_probability_of_an_action_with_positive_advantage():
    """One SGD step on the loss of a one-step segment whose return beats the critic makes that action more
    likely and moves the critic towards the return; with a return below the critic, the opposite."""
    learner = a3c(1, 8)
    policy = learner.new_policy(0, seed=0)
    obs = np.zeros(policy.obs_size, np.float32)
    action = torch.full((policy.act_size,), 0.5)
    for ret, sign in ((1e3, 1), (-1e3, -1)):
        module = policy.with_weights(policy.weights).module()
        x = torch.as_tensor(obs)[None]

        def log_p_and_value() -> tuple[float, float]:
            with torch.no_grad():
                v, lp, _ = module.evaluate_actions(x, action[None])
            return float(lp[0]), float(v[0, 0])

        lp0, v0 = log_p_and_value()
        seg = Segment([obs], [action], [ret], [0.0], [1.0])
        module.zero_grad()
        a3c_loss(actor_critic(module), seg, gamma=0.99, ent_coef=0.0).backward()
        with torch.no_grad():
            for p in trainable(module):
                p -= 1e-5 * p.grad
        lp1, v1 = log_p_and_value()
        assert sign * (lp1 - lp0) > 0 and sign * (v1 - v0) > 0


def test_normalised_advantages_weigh_the_policy_gradient_by_the_standardised_advantage():
    """With ``normalize_advantage`` the actor term is -mean(log pi * (A - mean A) / std A): a constant critic
    error shared by every step of the segment no longer pushes the policy, and the critic term is unchanged."""
    learner = a3c(1, 8)
    policy = learner.new_policy(0, seed=0)
    module = policy.with_weights(policy.weights).module()
    ac = actor_critic(module)
    obs = [np.full(policy.obs_size, 0.1 * t, np.float32) for t in range(3)]
    actions = [torch.full((policy.act_size,), 0.2 * t) for t in range(3)]
    seg = Segment(obs, actions, [1.0, -2.0, 4.0], [float("nan"), float("nan"), 0.0], [1.0, 0.0, 0.0])
    returns = torch.as_tensor(nstep_returns(seg.rewards, seg.ends, 0.0, 0.99))
    with torch.no_grad():
        values, log_prob, _ = ac.evaluate(torch.as_tensor(np.asarray(obs)), torch.stack(actions), None, None)
        adv = returns - values
        weight = (adv - adv.mean()) / (adv.std() + 1e-8)
        expected = -(log_prob * weight).mean() + 0.5 * 0.5 * adv.pow(2).mean()
        got = a3c_loss(ac, seg, gamma=0.99, ent_coef=0.0, normalize_advantage=True)
        plain = a3c_loss(ac, seg, gamma=0.99, ent_coef=0.0)
    assert float(got) == pytest.approx(float(expected), rel=1e-6)
    assert float(plain) != pytest.approx(float(got), rel=1e-3)


def shared_block(capacity: int) -> SharedBlock:
    """A stand-alone shared block as the learner allocates it (no workers)."""
    import multiprocessing

    return SharedBlock(multiprocessing.RawArray("f", 3 * capacity), multiprocessing.RawArray("d", 3),
                       multiprocessing.RawArray("q", 1 + 3), capacity, 1)


def test_sequential_shared_adam_is_torch_adam():
    """One worker's updates on the shared block are Adam's (torch.optim.Adam, same betas and eps)."""
    torch.manual_seed(0)
    start = torch.randn(50)
    block = shared_block(50)
    block.load(start, None)
    ref = torch.nn.Parameter(start.clone())
    opt = torch.optim.Adam([ref], lr=1e-3, betas=ADAM_BETAS, eps=1e-8)
    for _ in range(30):
        grad = torch.randn(50) * torch.rand(50) ** 4  # entries of very different scales
        adam_update(block, grad, 1e-3, 0)
        ref.grad = grad.clone()
        opt.step()
    np.testing.assert_allclose(block.params.numpy(), ref.detach().numpy(), rtol=1e-5, atol=1e-7)


def test_a_racy_moment_state_moves_no_entry_further_than_sequential_adam():
    """Lock-free interleaving: another worker's first moment has landed (0.1 * its gradient 0.5) but not its
    square (lost or not yet written) while this worker's own gradient there is ~0. Plain Adam from that state
    moved such an entry by 0.045 / sqrt(v) learning rates (4.5e7 where v is 0: 0.045 / ADAM_EPS); the step must
    stay within what sequential Adam can take (``ADAM_MOMENT_BOUND`` learning rates) and the shared moment must
    be repaired."""
    lr, n = 1e-4, 8
    block = shared_block(n)
    block.load(torch.zeros(n), None)
    block.m[:n] = 0.1 * 0.5
    grad = torch.full((n,), 1e-6)
    grad[0] = 0.0  # an entry with no gradient of its own at all: v stays 0
    adam_update(block, grad, lr, 0)
    moved = block.params[:n].abs().max().item()
    assert moved <= ADAM_MOMENT_BOUND * lr, moved / lr
    assert bool((block.m[:n].abs() <= ADAM_MOMENT_BOUND * block.v[:n].sqrt()).all())
    assert block.params[0].item() == 0.0


@pytest.mark.skipif(not hasattr(os, "sched_setaffinity"), reason="needs os.sched_setaffinity (Linux)")
def test_two_workers_sharing_one_core_move_no_entry_further_than_sequential_adam():
    """Two LSTM workers time-sharing one core (the OS preempts them mid-update, as on a loaded machine): no
    parameter moves more than ``ADAM_MOMENT_BOUND`` learning rates per update. Before the moments were read
    once and clamped, such a call moved some entries by 1e2-2e4 learning rates per update in 2 of 3 seeds."""
    before = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {min(before)})  # the workers are spawned now and inherit it
    try:
        lr = 1e-4
        learner = make_learner(GAME, SHORT, SB3Config(arch="lstm", n_envs=1, n_steps=800, a3c_workers=2,
                                                      a3c_n_steps=8, a3c_lr=lr), "a3c")
        try:
            policy, opponent = learner.new_policy(0, seed=1), learner.new_policy(1, seed=2)
            trained, _ = learner.train(policy, opponent, 0, 1, seed=2)
            updates = int(learner.last_counts[:, 0].sum())
        finally:
            learner.close()
    finally:
        os.sched_setaffinity(0, before)
    vector = [torch.nn.utils.parameters_to_vector(trainable(p.module())).detach() for p in (policy, trained)]
    moved = float((vector[1] - vector[0]).abs().max())
    assert updates == 100 and 0 < moved <= ADAM_MOMENT_BOUND * lr * updates, moved / (lr * updates)


def test_one_worker_is_bit_reproducible_and_spends_the_budget():
    learner = a3c(1, 100, a3c_n_steps=30)
    try:
        policy, opponent = learner.new_policy(0, seed=1), learner.new_policy(1, seed=2)
        first, stats = learner.train(policy, opponent, 0, 2, seed=5)
        again, _ = learner.train(policy, opponent, 0, 2, seed=5)
        other, _ = learner.train(policy, opponent, 0, 2, seed=6)
        assert stats.samples == 200
        assert learner.last_counts[0, 0] == 7  # 200 steps: 6 segments of 30 and one of 20
        assert same(first.weights, again.weights)
        assert not same(first.weights, other.weights) and not same(first.weights, policy.weights)
        fresh = a3c(1, 100, a3c_n_steps=30)  # a second learner, new worker process: same numbers
        try:
            assert same(fresh.train(policy, opponent, 0, 2, seed=5)[0].weights, first.weights)
        finally:
            fresh.close()
    finally:
        learner.close()


def test_two_worker_processes_write_the_shared_parameters_without_a_lock():
    """Both workers are processes of their own and each applied all its updates to the shared (lock-free)
    parameters, which end as the trained policy's. Whether the updates interleave is the scheduler's business
    (one worker may finish before the other starts), so only what the code guarantees is asserted: the racy
    global step count lies between one worker's updates and both workers' (an increment may be lost), and each
    worker's first and last update fall inside it."""
    learner = a3c(2, 1600, a3c_n_steps=8)
    try:
        policy, opponent = learner.new_policy(0, seed=1), learner.new_policy(1, seed=2)
        trained, stats = learner.train(policy, opponent, 0, 1, seed=3)
        pids = {proc.pid for proc, _ in learner._pool}
        assert len(pids) == 2 and os.getpid() not in pids
        counts = learner.last_counts
        assert stats.samples == 1600 and counts[:, 0].tolist() == [100, 100]
        block = learner._block
        steps = int(block.ints[0])
        assert 100 <= steps <= 200, (steps, counts)
        assert all(1 <= first < last <= steps for _, first, last in counts), (steps, counts)
        assert not any(hasattr(raw, "get_lock") for raw in block.raw)  # RawArrays: no lock guards the writes
        vector = torch.nn.utils.parameters_to_vector(trainable(trained.module())).detach()
        np.testing.assert_array_equal(vector.numpy(), block.params[:vector.numel()].numpy())
    finally:
        learner.close()
    assert learner._pool == []


def value_error(policy: Any, episodes: int = 8, gamma: float = 0.99) -> float:
    """Mean squared error of the critic against the discounted return-to-go of sampled episodes."""
    env = FrozenOpponentEnv(GAME, Still(), 0, {**SHORT, "sparse_weight": 0.0})
    player, module = policy.reseeded(7), policy.module()
    errors = []
    for e in range(episodes):
        obs, _ = env.reset(seed=100 + e)
        seen, rewards, done = [], [], False
        while not done:
            seen.append(obs)
            obs, reward, terminated, truncated, _ = env.step(player.predict(obs, deterministic=False))
            rewards.append(reward)
            done = terminated or truncated
        togo = np.zeros(len(rewards))
        running = 0.0
        for t in range(len(rewards) - 1, -1, -1):
            running = rewards[t] + gamma * running
            togo[t] = running
        with torch.no_grad():
            values = module.predict_values(torch.as_tensor(np.asarray(seen, np.float32))).numpy().ravel()
        errors.append(np.mean((values - togo) ** 2))
    return float(np.mean(errors))


def test_the_critic_learns_the_dense_return_against_a_still_opponent():
    """2000 env steps of A3C (dense reward only) cut the critic's error on fresh episodes by more than half."""
    learner = a3c(1, 2000, {"sparse_weight": 0.0}, a3c_lr=1e-2, norm_reward=False)
    try:
        policy = learner.new_policy(0, seed=1)
        trained, _ = learner.train(policy, Still(), 0, 1, seed=3)
    finally:
        learner.close()
    before, after = value_error(policy), value_error(trained)
    assert after < 0.5 * before, (before, after)


def test_policy_files_are_ppos_and_play(tmp_path):
    learner = a3c(1, 40)
    try:
        policy = learner.new_policy(0, seed=1)
        trained, _ = learner.train(policy, learner.new_policy(1, seed=2), 0, 1, seed=3)
        learner.save(trained, tmp_path / "victim", {"game": GAME, "player": 0})
    finally:
        learner.close()
    loaded = load_policy(tmp_path / "victim")
    obs = np.linspace(-1, 1, trained.obs_size)
    np.testing.assert_array_equal(loaded.predict(obs), trained.predict(obs))
    assert '"learner": "sb3_a3c"' in (tmp_path / "victim.json").read_text()
    result = learner.play(loaded, learner.new_policy(1, seed=2), episodes=2, seed=0)
    assert len(result.outcomes) == 2


@pytest.mark.parametrize("key,value", [("a3c_workers", 0), ("a3c_n_steps", 0), ("a3c_lr", 0.0),
                                       ("a3c_ent_coef", -1.0)])
def test_bad_settings_are_one_clear_error(key, value):
    with pytest.raises(BenchError, match=f"learner.{key}"):
        SB3Config(**{key: value})


def test_lstm_training_sees_the_function_that_plays():
    """A segment crossing episode ends, re-evaluated from its carried start state with episode-start resets
    (what the loss back-propagates through), gives the log-probabilities of the actions under the play-time
    policy (state carried step by step, zeroed by ``reset`` at each episode start)."""
    from bench.core.a3c.segments import Rollout
    from bench.core.sb3 import normalize

    learner = make_learner(GAME, {"max_cycles": 7}, SB3Config(arch="lstm", n_envs=1, n_steps=8), "a3c")
    policy = learner.new_policy(0, seed=1)
    policy = policy.with_weights(normalize.identity(policy.weights))
    ac = actor_critic(policy.with_weights(policy.weights).module())
    env = FrozenOpponentEnv(GAME, Still(), 0, {"max_cycles": 7})
    rollout = Rollout(env, 0, block=None, running_obs=False, scaler=None)  # type: ignore[arg-type]
    torch.manual_seed(0)
    first = rollout.segment(ac, 5, policy.act_low, policy.act_high)
    seg = rollout.segment(ac, 12, policy.act_low, policy.act_high)  # starts mid-episode, spans two ends
    assert first.starts[0] == 1.0 and seg.starts[0] == 0.0 and sum(seg.starts) == 2
    obs, actions = torch.as_tensor(np.asarray(first.obs + seg.obs)), torch.stack(first.actions + seg.actions)
    starts = first.starts + seg.starts
    player, std = policy.reseeded(0), torch.exp(torch.as_tensor(policy.weights["log_std"]))
    expected = []
    for t in range(len(starts)):
        if starts[t]:
            player.reset()
        mean = torch.as_tensor(player.mean_action(obs[t].numpy()))
        expected.append(float(torch.distributions.Normal(mean, std).log_prob(actions[t]).sum()))
    _, log_prob, _ = ac.evaluate(obs[5:], actions[5:], seg.state0, torch.as_tensor(seg.starts))
    np.testing.assert_allclose(log_prob.detach().numpy(), expected[5:], rtol=1e-4, atol=1e-4)
    assert seg.state0 is not None


def test_lstm_policies_train_reproducibly_with_one_worker_and_asynchronously_with_two():
    cfg = dict(arch="lstm", n_envs=1, n_steps=120, a3c_n_steps=10)
    one = make_learner(GAME, SHORT, SB3Config(a3c_workers=1, **cfg), "a3c")
    try:
        policy, opponent = one.new_policy(0, seed=1), one.new_policy(1, seed=2)
        first, stats = one.train(policy, opponent, 0, 1, seed=4)
        assert stats.samples == 120 and same(first.weights, one.train(policy, opponent, 0, 1, seed=4)[0].weights)
        assert not same(first.weights, policy.weights) and first.kind == "sb3_lstm"
        assert first.obs_rms is not None and first.obs_rms.count > policy.obs_rms.count
    finally:
        one.close()
    two = make_learner(GAME, SHORT, SB3Config(a3c_workers=2, **cfg), "a3c")
    try:
        trained, stats = two.train(policy, opponent, 0, 1, seed=4)
        assert stats.samples == 120 and two.last_counts[:, 0].tolist() == [6, 6]
        assert not same(trained.weights, policy.weights)
    finally:
        two.close()


class Broken(Still):
    """An opponent whose forward pass fails inside the worker."""

    def predict(self, obs: np.ndarray, deterministic: bool = True) -> np.ndarray:
        raise ValueError("no action")


def test_worker_failures_come_back_as_one_line_and_a_dead_worker_takes_the_pool_down():
    learner = a3c(2, 40)
    try:
        policy = learner.new_policy(0, seed=1)
        with pytest.raises(RuntimeError, match=r"^A3C worker [01]: ValueError: no action$"):
            learner.train(policy, Broken(), 0, 1, seed=0)
        learner.train(policy, Still(), 0, 1, seed=0)  # the pool survives a failed job
        proc, _ = learner._pool[1]
        proc.kill()
        proc.join()
        with pytest.raises(RuntimeError, match="A3C worker 1 .* died"):
            learner.train(policy, Still(), 0, 1, seed=0)
        assert learner._pool == []
        assert learner.train(policy, Still(), 0, 1, seed=0)[1].samples == 40  # a fresh pool
    finally:
        learner.close()
