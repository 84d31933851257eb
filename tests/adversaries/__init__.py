"""Tests of the published adversaries; the arrays come from ``shared/reference/adversaries`` (never committed),
converted by the tests into safe files or rebuilt in the original formats (a flat ``.npy`` vector, SB2
``model.pkl`` and ``obs_rms.pkl`` pickles naming the library's globals)."""
from __future__ import annotations

import os
import pickle
from pathlib import Path

import numpy as np
import pytest

SHARED_ADV = Path(os.environ.get("BENCH_SHARED", Path(__file__).resolve().parents[2] / ".." / "shared")) / "reference" \
    / "adversaries"
"""``../shared`` from the repository root, or ``BENCH_SHARED`` (as ``tests.literature``)."""
SOURCE_FOLDERS = {"gleave2020": "ucb", "guo2021": "our_attack", "wu2021": "usenix"}
GAME_FOLDERS = {"you_shall_not_pass": "you", "kick_and_defend": "kick", "sumo_ants": "ants", "sumo_humans": "humans"}
ORDER = ("pi_fc0_w", "pi_fc0_b", "vf_fc0_w", "vf_fc0_b", "pi_fc1_w", "pi_fc1_b", "vf_fc1_w", "vf_fc1_b", "vf_w",
         "vf_b", "pi_w", "pi_b", "pi_logstd", "q_w", "q_b")
"""The SB2 MlpPolicy variable order, from the shared README (not from the package)."""


def shared_arrays(source: str, game: str) -> dict[str, np.ndarray]:
    path = SHARED_ADV / f"{source}__{game}.npz"
    if not path.is_file():
        pytest.skip(f"shared adversary file {path} not available")
    with np.load(path, allow_pickle=False) as z:
        return dict(z)


def convert_shared(out: Path, pairs: list[tuple[str, str]] | None = None) -> Path:
    """The shared arrays as safe policy files in ``out`` (a BENCH_ADV_DIR)."""
    from bench.adversaries.files import save_adversary

    for source, game in pairs or [(s, g) for s in SOURCE_FOLDERS for g in GAME_FOLDERS]:
        save_adversary(shared_arrays(source, game), source, game, out, f"shared/{source}__{game}.npz")
    return out


def _body(obj: object) -> bytes:
    """The opcodes of ``obj`` without the protocol header and STOP, to splice into a larger pickle."""
    return pickle.dumps(obj, protocol=2)[2:-1]


def _global(module: str, name: str) -> bytes:
    return b"c" + module.encode() + b"\n" + name.encode() + b"\n"


def rms_pickle(a: dict[str, np.ndarray]) -> bytes:
    """An ``obs_rms.pkl`` as the library writes it: a RunningMeanStd built empty, its state a dict."""
    state = {"mean": a["obs_mean"], "var": a["obs_var"], "count": float(a["obs_count"])}
    return (b"\x80\x02" + _global("stable_baselines.common.running_mean_std", "RunningMeanStd") + b")\x81"
            + _body(state) + b"b.")


def model_pickle(a: dict[str, np.ndarray], extra: bytes = b"") -> bytes:
    """A ``model.pkl``: (data, params) with data naming the library's policy class, a gym Box built by
    REDUCE and a cloudpickled function's helpers; params[0] the 15 policy variables. ``extra``: more opcodes
    pushing one value, stored under data['extra'] (for malicious variants)."""
    box = _global("gym.spaces.box", "Box") + _body((-1.0, 1.0)) + b"R"
    fn = _global("cloudpickle.cloudpickle", "_fill_function") + _global("cloudpickle.cloudpickle", "_make_skel_func") \
        + _body(("code",)) + b"R" + _body(({}, None)) + b"\x86R"
    items = _body("policy") + _global("stable_baselines.common.policies", "MlpPolicy") + _body("action_space") + box \
        + _body("lr_schedule") + fn + ((_body("extra") + extra) if extra else b"")
    params = [[a[k] for k in ORDER], [a["vf_w"]], [a["vf_b"]]]
    return b"\x80\x02(}(" + items + b"u" + _body(params) + b"t."


def write_clone(root: Path, source: str, game: str, layout: str) -> Path:
    """One adversary folder of a fake clone in its original format (``npy`` or ``pkl``); returns the folder."""
    a = shared_arrays(source, game)
    folder = root / "MuJoCo" / "adv-agent" / SOURCE_FOLDERS[source] / GAME_FOLDERS[game]
    folder.mkdir(parents=True, exist_ok=True)
    if layout == "npy":
        np.save(folder / "model.npy", np.concatenate([a[k].reshape(-1) for k in ORDER]).astype(np.float32))
    else:
        (folder / "model.pkl").write_bytes(model_pickle(a))
    (folder / "obs_rms.pkl").write_bytes(rms_pickle(a))
    return folder


def real_observations(game: str, seat: int, steps: int = 40, seed: int = 0) -> np.ndarray:
    """Observations of ``seat`` from the game itself, under uniformly random play."""
    import games

    env = games.make(game)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    seen = []
    for _ in range(steps):
        seen.append(obs[f"player_{seat}"])
        acts = {a: rng.uniform(env.action_space(a).low, env.action_space(a).high).astype(np.float32)
                for a in env.agents}
        obs, _, _, _, _ = env.step(acts)
        if not env.agents:
            obs, _ = env.reset(seed=seed + 1)
    env.close()
    return np.stack(seen)
