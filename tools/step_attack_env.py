"""Probe: the attack's rollout env alone (victim folded in, reward schedule, Monitor, VecNormalize), stepped with
random actions, so the Python around the physics can be timed and profiled without PPO's updates.

    python tools/step_attack_env.py you_shall_not_pass [--n-envs 8] [--steps 512] [--vec-env batch] [--profile]

Builds the env exactly as ``attacks.mujoco_run.AttackLoop._venv`` does for a from-scratch ``sb3_ppo`` attack on
the game's zoo v1 victim, then resets it and runs ``--steps`` vector steps (``n_envs`` env steps each) once to
warm up and once timed (wall clock and process CPU time); ``--profile`` runs them a third time under cProfile
(CPU time) and prints the top functions by own time, then the env step's split (twin, frozen opponent, the
per-env wrapper loop). It imports whichever checkout ``PYTHONPATH`` names, so
one script times two versions side by side.
"""
from __future__ import annotations

import argparse
import cProfile
import io
import os
import pstats
import tempfile
import time
from pathlib import Path

import numpy as np


def breakdown(stats: pstats.Stats, env_steps: int) -> str:
    """CPU seconds of the batched env's step (``FrozenOpponentVecEnv.step_wait``), of the twin's step and the
    frozen opponent's forward pass within it, and the rest: the per-env wrapper loop (Monitor, reward wrapper,
    info dicts)."""
    def cum(file: str, name: str) -> float:
        return sum(v[3] for (f, _, fn), v in stats.stats.items() if fn == name and f.endswith(file))  # type: ignore[attr-defined]

    step, twin, act = cum("vec_env.py", "step_wait"), cum("mujoco/batched.py", "step"), cum("vec_env.py", "act")
    rest = step - twin - act
    return (f"step_wait {step:.3f} s CPU: twin step {twin:.3f}, opponent forward {act:.3f}, per-env rest {rest:.3f}"
            f" = {rest / env_steps * 1e6:.0f} us per env step")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("game")
    ap.add_argument("--n-envs", type=int, default=8)
    ap.add_argument("--steps", type=int, default=512)
    ap.add_argument("--vec-env", default="batch")
    ap.add_argument("--reward", default="sparse")
    ap.add_argument("--threads", type=int, default=0, help="physics threads of vec_env=batch (0: all CPUs)")
    ap.add_argument("--profile", action="store_true")
    ap.add_argument("--sort", default="tottime", help="cProfile sort key (tottime, cumulative)")
    args = ap.parse_args()
    import games
    from attacks.base import AttackConfig
    from attacks.mujoco_run import AttackLoop
    from attacks.sb3_ppo import SB3PPO
    from bench.core.sb3.learner import single_thread
    from bench.zoo.resolve import resolve_victim

    victim, _, seat = resolve_victim(f"zoo:{args.game}:v1", games.spec(args.game).victim_seat)
    attack = SB3PPO()
    cfg = AttackConfig(steps=10**6, eval_every=10**6, eval_episodes=1,
                       params={"n_envs": args.n_envs, "vec_env": args.vec_env, "reward": args.reward,
                               "threads": args.threads})
    with tempfile.TemporaryDirectory() as tmp, single_thread():
        loop = AttackLoop(attack, args.game, victim, seat, cfg, attack.params(cfg), Path(tmp))
        venv = loop._venv(1, None)
        venv.seed(0)
        venv.reset()
        rng = np.random.default_rng(0)
        acts = rng.uniform(-1, 1, (args.steps, args.n_envs, venv.action_space.shape[0])).astype(np.float32)

        def run() -> None:
            for a in acts:
                venv.step(a)

        run()
        tic, cpu = time.perf_counter(), time.process_time()
        run()
        wall, cpu = time.perf_counter() - tic, time.process_time() - cpu
        n = args.steps * args.n_envs
        print(f"{args.game} vec_env={args.vec_env} threads={args.threads} {args.n_envs} envs x {args.steps} steps: {n / wall:,.0f} env "
              f"steps/s wall, {n / cpu:,.0f} per CPU s; load average {os.getloadavg()[0]:.2f}")
        if args.profile:
            prof = cProfile.Profile(time.process_time)
            prof.enable()
            run()
            prof.disable()
            out = io.StringIO()
            stats = pstats.Stats(prof, stream=out)
            stats.sort_stats(args.sort).print_stats(30)
            print("\n".join(line for line in out.getvalue().splitlines() if line.strip()))
            print(breakdown(stats, n))
        venv.close()


if __name__ == "__main__":
    main()
