"""The narrow victim protocol and the safe policy file format (safetensors weights + JSON metadata).

Policies are shared between people, so files never hold pickles: tensors live in ``NAME.safetensors`` and
everything else (game, player, kind, architecture, sha256 of the weights) in ``NAME.json``. Loaders for each
``kind`` are registered here, so a new policy family adds one ``register_kind`` call.

A *mixture* (kind ``mixture``, PSRO's output) is a mixed strategy over member policies of any kind, stored
in the same one file pair: member i's tensors under ``member_<i>/<name>``, the weights as the tensor
``mixture_weights`` (so the checksum covers them), each member's own metadata in ``members``, and the seed of
its member draws as ``mixture_seed`` (``seed`` stays the caller's, e.g. the run's). Single
policies are written exactly as before.
"""
from __future__ import annotations

import copy
import hashlib
import json
import os
import tempfile
from pathlib import Path
from typing import Any, Callable, Protocol, Sequence, runtime_checkable

import numpy as np
from safetensors import SafetensorError
from safetensors.numpy import load as st_load
from safetensors.numpy import save as st_save

from bench.core.errors import BenchError
from bench.core.seeding import derive


class FeedForwardRows:
    """Batched-acting state of a feed-forward policy: there is none, so every row operation is the identity.
    Recurrent policies override these three; the rest inherit them instead of repeating them."""

    def initial_state(self, n: int) -> Any:
        """Recurrent state of ``n`` fresh episodes (None for feed-forward policies)."""
        return None

    def reset_rows(self, state: Any, rows: np.ndarray) -> Any:
        """``state`` with the given rows set back to an episode's start (in place: the caller owns ``state``)."""
        return state

    def select_rows(self, state: Any, rows: np.ndarray) -> Any:
        """The state of the given rows only, in their order (a copy)."""
        return state


@runtime_checkable
class Policy(Protocol):
    """What an attacker or an evaluator may use of a frozen policy: actions for observations, nothing else."""

    def predict(self, obs: np.ndarray, deterministic: bool = True) -> np.ndarray:
        """Action for one observation (shape ``[obs_dim]``)."""
        ...

    def reset(self) -> None:
        """Start of an episode: clear any recurrent state."""
        ...


Loader = Callable[[dict[str, np.ndarray], dict[str, Any]], Policy]
_LOADERS: dict[str, Loader] = {}


def register_kind(kind: str, loader: Loader) -> None:
    """Declare how to rebuild a policy of ``kind`` from its tensors and metadata."""
    _LOADERS[kind] = loader


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write via a temp file in the same folder and rename, so readers never see half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def save_policy(stem: Path, tensors: dict[str, np.ndarray], meta: dict[str, Any]) -> None:
    """Write ``stem.safetensors`` and ``stem.json``; ``meta`` must hold ``kind``; the sha256 is added."""
    if "kind" not in meta:
        raise ValueError("policy metadata needs a 'kind'")
    blob = st_save({k: np.ascontiguousarray(v) for k, v in tensors.items()})
    full = {**meta, "sha256": hashlib.sha256(blob).hexdigest(), "format": "safetensors+json/1"}
    atomic_write_bytes(stem.with_suffix(".safetensors"), blob)
    atomic_write_bytes(stem.with_suffix(".json"), json.dumps(full, indent=2, sort_keys=True).encode())


def read_policy_meta(stem: Path) -> dict[str, Any]:
    """The metadata of a policy file pair, both files checked present but the weights left unread: what a
    command checks before any work (game, seat, sizes) without loading the policy."""
    stem = Path(str(stem).removesuffix(".json").removesuffix(".safetensors"))
    for p in (stem.with_suffix(".safetensors"), stem.with_suffix(".json")):
        if not p.is_file():
            raise BenchError(f"policy file missing: {p}")
    try:
        meta = json.loads(stem.with_suffix(".json").read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise BenchError(f"corrupt policy metadata {stem.with_suffix('.json')}: {err}") from None
    if not isinstance(meta, dict):
        raise BenchError(f"corrupt policy metadata {stem.with_suffix('.json')}: not a JSON object")
    return meta


def read_policy_files(stem: Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Tensors and metadata of a policy file pair, with the checksum verified; bad files raise BenchError."""
    stem = Path(str(stem).removesuffix(".json").removesuffix(".safetensors"))
    wpath, mpath = stem.with_suffix(".safetensors"), stem.with_suffix(".json")
    meta = read_policy_meta(stem)
    blob = wpath.read_bytes()
    if hashlib.sha256(blob).hexdigest() != meta.get("sha256"):
        raise BenchError(f"corrupt policy file {wpath}: sha256 does not match {mpath.name}")
    try:
        tensors = st_load(blob)
    except (SafetensorError, ValueError) as err:
        raise BenchError(f"corrupt policy weights {wpath}: {err}") from None
    return tensors, meta


def load_policy(stem: Path) -> Policy:
    """Rebuild a policy from its file pair, dispatching on ``meta['kind']``."""
    return load_policy_with_meta(stem)[0]


def load_policy_with_meta(stem: Path) -> tuple[Policy, dict[str, Any]]:
    """The policy and its metadata, reading the files once."""
    tensors, meta = read_policy_files(stem)
    kind = meta.get("kind")
    loader = _loader(kind, stem)
    try:
        return loader(tensors, meta), meta
    except (KeyError, ValueError) as err:
        raise BenchError(f"policy file {stem} does not match its kind {kind!r}: {err}") from None


def _loader(kind: Any, where: Path | str) -> Loader:
    """The registered loader of ``kind`` (plugin modules imported on first need)."""
    if kind not in _LOADERS:
        _import_kind_plugins()
    if kind not in _LOADERS:
        raise BenchError(f"unknown policy kind {kind!r} in {where}; known: {', '.join(sorted(_LOADERS))}")
    return _LOADERS[kind]


_KIND_MODULES = ("bench.core.gaussian", "bench.core.sb3.files")
"""The engine's own policy kinds; plugin packages add theirs in the ``bench.policy_kinds`` entry-point group
(``pyproject.toml``: a module whose import registers its loaders)."""


def _import_kind_plugins() -> None:
    import importlib

    from bench.core.registry import group_entries

    for entry in (*_KIND_MODULES, *group_entries("bench.policy_kinds").values()):
        module = entry.partition(":")[0]
        try:
            importlib.import_module(module)
        except ModuleNotFoundError as err:  # an optional plugin that is absent; a broken one still raises
            if err.name != module:
                raise


# -- mixtures ----------------------------------------------------------------------------------------------
def opponent_copy(opponent: Policy, seed: int | None, rank: int) -> Policy:
    """The frozen opponent of rollout env ``rank``: its own copy (recurrent state), its noise seeded from
    (seed, rank) where the policy can be reseeded (``reseeded(s)`` or a ``seed(s)`` method) and a seed is
    given, else an independent spawned stream."""
    if seed is not None and hasattr(opponent, "reseeded"):
        return opponent.reseeded(derive(seed, 1, rank))
    twin = copy.deepcopy(opponent)
    if seed is not None and callable(getattr(twin, "seed", None)):  # e.g. the zoo agents: seed(s) reseeds
        twin.seed(derive(seed, 1, rank))
    return twin


MIXTURE = "mixture"
MEMBER_PREFIX = "member_{}/"
WEIGHTS = "mixture_weights"


def mixture_weights(weights: Sequence[float] | np.ndarray, count: int) -> np.ndarray:
    """``weights`` as a probability vector over ``count`` members; anything else is a one-line BenchError."""
    w = np.asarray(weights, dtype=np.float64).reshape(-1)
    if count < 1 or w.size != count:
        raise BenchError(f"a mixture needs one weight per member (>= 1 member), got {w.size} weights for {count}")
    if not np.all(np.isfinite(w)) or (w < 0).any() or not w.sum() > 0:
        raise BenchError(f"mixture weights must be finite, >= 0 and not all 0, got {w.tolist()}")
    return w / w.sum()


class MixturePolicy:
    """A mixed strategy: at the start of every episode one member is drawn with probability ``weights`` and
    plays the whole episode (on the one-step Euclidean games: one member per game).

    The draw is the strategy itself, so it happens in deterministic mode too; ``deterministic`` is passed to
    the member (a Gaussian member then plays its mean). ``sample`` is the batched form the Gaussian learner
    uses for a frozen opponent: one member per game, then that member's own sample.
    """

    def __init__(self, members: Sequence[Policy], weights: Sequence[float] | np.ndarray, seed: int = 0) -> None:
        self.members = tuple(members)
        self.weights = mixture_weights(weights, len(self.members))
        self.seed = int(seed)
        self._rng = np.random.default_rng(self.seed)
        self._current: int | None = None

    def support(self) -> list[tuple[float, Policy]]:
        """(weight, member) for the members with positive weight."""
        return [(float(w), m) for w, m in zip(self.weights, self.members) if w > 0]

    def reset(self) -> None:
        """New episode: draw the member that plays it."""
        self._current = int(self._rng.choice(len(self.members), p=self.weights))
        self.members[self._current].reset()

    def predict(self, obs: np.ndarray, deterministic: bool = True) -> np.ndarray:
        if self._current is None:  # used without reset(): the first call starts an episode
            self.reset()
        return self.members[self._current].predict(obs, deterministic)

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` raw actions, each from an independently drawn member (members must offer ``sample``)."""
        which = rng.choice(len(self.members), size=n, p=self.weights)
        out = np.empty(n)
        for j, member in enumerate(self.members):
            mask = which == j
            count = int(mask.sum())
            if count:
                out[mask] = member.sample(rng, count)  # type: ignore[attr-defined]
        return out

    def __deepcopy__(self, memo: dict[int, Any]) -> "MixturePolicy":
        """Copies (one per rollout env) draw members from independent, still seed-determined streams; members
        that can be reseeded (``reseeded(seed)``) get their action noise from the copy's own stream, so a
        copy never depends on how often the original members were copied before (resume stays exact)."""
        import copy

        twin = object.__new__(MixturePolicy)
        twin.__dict__.update(self.__dict__)
        twin._rng = self._rng.spawn(1)[0]
        seeds = twin._rng.integers(2**31, size=len(self.members))
        twin.members = tuple(m.reseeded(int(s)) if hasattr(m, "reseeded") else copy.deepcopy(m, memo)  # type: ignore[attr-defined]
                             for m, s in zip(self.members, seeds))
        twin._current = None
        return twin


WriteMember = Callable[[Policy, Path], None]
"""Writes one member as an ordinary policy file pair at a stem (a learner's ``save``)."""


def save_mixture(stem: Path, mixture: MixturePolicy, write_member: WriteMember, meta: dict[str, Any]) -> None:
    """One file pair for the whole mixture. Each member is written by its own learner's writer (so a member
    is stored exactly as it would be alone), read back verified, and packed under its prefix."""
    tensors: dict[str, np.ndarray] = {WEIGHTS: mixture.weights}
    members: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, member in enumerate(mixture.members):
            part = Path(tmp) / f"member_{i}"
            write_member(member, part)
            member_tensors, member_meta = read_policy_files(part)
            tensors.update({MEMBER_PREFIX.format(i) + k: v for k, v in member_tensors.items()})
            members.append({k: v for k, v in member_meta.items() if k not in ("sha256", "format")})
    save_policy(stem, tensors, {**meta, "kind": MIXTURE, "members": members, "mixture_seed": mixture.seed})


def load_mixture(tensors: dict[str, np.ndarray], meta: dict[str, Any]) -> MixturePolicy:
    """Rebuild every member with its own kind's loader, then the mixture."""
    members_meta = meta["members"]
    if not isinstance(members_meta, list):
        raise ValueError("'members' must be a list")
    members = []
    for i, member_meta in enumerate(members_meta):
        prefix = MEMBER_PREFIX.format(i)
        part = {k[len(prefix):]: v for k, v in tensors.items() if k.startswith(prefix)}
        members.append(_loader(member_meta.get("kind"), f"member {i}")(part, member_meta))
    return MixturePolicy(members, tensors[WEIGHTS], int(meta.get("mixture_seed", 0)))


register_kind(MIXTURE, load_mixture)
