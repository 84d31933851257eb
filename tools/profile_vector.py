"""Probe: cProfile of the timed calls behind two rows of ``bench perf --vector`` (the sb3_ppo attack and
recurrent PPO training, both on vec_env=batch) for one game: ``python tools/profile_vector.py sumo_ants``."""
import cProfile, io, pstats, sys, tempfile, time
from pathlib import Path
import bench.perf.vector as v
import games

def prof(label, fn):
    fn()  # warm
    pr = cProfile.Profile(); t = time.perf_counter(); pr.enable(); out = fn(); pr.disable()
    s = io.StringIO(); pstats.Stats(pr, stream=s).sort_stats(SORT).print_stats(25)
    print(f"== {label}: {time.perf_counter() - t:.1f} s", out if not isinstance(out, tuple) else "")
    print("\n".join(l for l in s.getvalue().splitlines() if l.strip())[:4000])

game = sys.argv[1]
SORT = sys.argv[2] if len(sys.argv) > 2 else "tottime"
from attacks.base import AttackConfig
from attacks.mujoco_run import AttackLoop, norm_state
from attacks.sb3_ppo import SB3PPO
from bench.core.sb3.learner import silent_logger, single_thread
from bench.zoo.resolve import resolve_victim
victim, _, seat = resolve_victim(f"zoo:{game}:v1", games.spec(game).victim_seat)
attack = SB3PPO(); n = 1024
cfg = AttackConfig(steps=8 * n, eval_every=2 * n, eval_episodes=1, params={"n_envs": 8, "n_steps": n // 4, "vec_env": "batch"})
with tempfile.TemporaryDirectory() as tmp:
    loop = AttackLoop(attack, game, victim, seat, cfg, attack.params(cfg), Path(tmp))
    venv = loop._venv(0, None)
    model = loop.new_model(venv, 0)
    norm = norm_state(venv); venv.close(); model.set_logger(silent_logger())
    k = [0]
    def seg():
        k[0] += 1
        with single_thread():
            return loop._train_segment(model, norm, k[0]) and None
    prof(f"sb3_ppo attack, vec_env=batch, 2 updates of 8 x {n // 4} steps", seg)
learner = v._learner(game, "batch", 512)
p0, p1 = learner.new_policy(0, 11), learner.new_policy(1, 12)
prof(f"recurrent PPO train ({learner.arch}), vec_env=batch, 4 x 512 steps", lambda: learner.train(p0, p1, 0, 1, 1) and None)
