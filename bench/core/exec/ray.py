"""The Ray executor: tasks as Ray tasks on a local Ray, the cluster ``RAY_ADDRESS`` names, or the Ray this process
already runs. Ray is an optional extra, imported only when this executor is built or preflighted."""
from __future__ import annotations

import math
import os
import socket
import time
import warnings
from collections import Counter, OrderedDict
from typing import Any, Callable, Iterator, Sequence

from bench.core.errors import BenchError
from bench.core.exec.executors import Executor, Outcome, guarded, one_line, task_cpus

FORWARDED_ENV = ("BENCH_ZOO_DIR", "MUJOCO_GL")
"""Driver environment variables that Ray workers need to see (zoo files, the MuJoCo render backend)."""


def import_ray() -> Any:
    """Ray is an optional extra: missing, it is one clear line."""
    try:
        import ray
    except ImportError:
        raise BenchError("executor=ray needs Ray: pip install -e '.[ray]' (or pip install 'ray>=2.9')") from None
    return ray


def check_reachable(address: str, timeout: float = 5.0) -> None:
    """Fail in seconds, not minutes, when ``RAY_ADDRESS`` names a host:port that nothing listens on (Ray
    itself retries an unreachable GCS for minutes). ``auto`` and ``local`` are left to Ray."""
    if address in ("auto", "local"):
        return
    hostport = address.split("://", 1)[-1].rstrip("/")
    host, _, port = hostport.rpartition(":")
    if not host or not port.isdigit():
        raise BenchError(f"RAY_ADDRESS={address!r} is not host:port (e.g. 10.0.0.1:6379, ray://head:10001, auto)")
    try:
        socket.create_connection((host, int(port)), timeout=timeout).close()
    except OSError as err:
        raise BenchError(f"cannot reach the Ray cluster at RAY_ADDRESS={address}: {err.strerror or err}; start "
                         "it with `ray start --head` or unset RAY_ADDRESS for a local Ray") from None


class Shared:
    """An argument put in Ray's object store once per executor; workers resolve it through a per-process
    cache, so a learner is shipped and unpickled once per worker rather than once per task."""

    __slots__ = ("ref",)

    def __init__(self, ref: Any) -> None:
        self.ref = ref


_WORKER_CACHE: OrderedDict[bytes, Any] = OrderedDict()
WORKER_CACHE_SIZE = 64


def _resolve(arg: Any) -> Any:
    if not isinstance(arg, Shared):
        return arg
    key = arg.ref.binary()
    if key in _WORKER_CACHE:
        _WORKER_CACHE.move_to_end(key)
        return _WORKER_CACHE[key]
    import ray

    value = ray.get(arg.ref)
    _WORKER_CACHE[key] = value
    while len(_WORKER_CACHE) > WORKER_CACHE_SIZE:
        _WORKER_CACHE.popitem(last=False)
    return value


def run_chunk(fn: Callable[..., Any], chunk: list[tuple]) -> tuple[str, list[Any], float]:
    """A Ray task: ``fn`` over a chunk of tasks; the id of the node that ran them, and their seconds."""
    import ray

    # arrays from the object store are read-only views; torch warns when it wraps one (it copies them anyway)
    warnings.filterwarnings("ignore", message="The given NumPy array is not writable")
    tic = time.perf_counter()
    values = [fn(*(_resolve(a) for a in task)) for task in chunk]
    return ray.get_runtime_context().get_node_id(), values, time.perf_counter() - tic


def run_job(fn: Callable[..., Any], task: tuple) -> tuple[str, tuple[bool, Any]]:
    """A Ray task: one guarded job, and the id of the node that ran it."""
    import ray

    return ray.get_runtime_context().get_node_id(), guarded(fn, task)


def _is_small(arg: Any) -> bool:
    return arg is None or isinstance(arg, (bool, int, float, str, bytes))


class RayExecutor(Executor):
    """Tasks as Ray tasks: on a local Ray by default, on a cluster when ``RAY_ADDRESS`` is set, or on the Ray
    this process already runs (a test, a notebook). Each task asks the CPUs its learner keeps busy
    (``cpus_per_task``); small tasks are chunked, a few chunks per free slot, so Ray's per-task overhead (about a
    millisecond) does not dominate; a task whose worker dies is retried ``max_retries`` times (tasks are pure
    functions of seeded arguments, so a retry gives the same result).

    Chunk size: before a task function has been timed, a few chunks per free slot; after, as many tasks as
    fill ``min_chunk_s`` (so heavy tasks, e.g. MuJoCo updates, go one per Ray task and balance across workers)
    but never fewer chunks than free slots. Chunking never changes results, only how tasks are grouped."""

    name = "ray"
    shares_filesystem = False

    @classmethod
    def preflight(cls) -> None:
        """Ray importable and, where ``RAY_ADDRESS`` names a cluster, listening (seconds, not Ray's minutes)."""
        import_ray()
        if os.environ.get("RAY_ADDRESS"):
            check_reachable(os.environ["RAY_ADDRESS"])

    def __init__(self, chunks_per_slot: int = 2, max_retries: int = 3, min_chunk_s: float = 0.05) -> None:
        self.ray = import_ray()
        self.chunks_per_slot = chunks_per_slot
        self.max_retries = max_retries
        self.min_chunk_s = min_chunk_s
        self._task_s: dict[Any, float] = {}
        """Seconds per task of each task function, from its last map."""
        self.placements: Counter[str] = Counter()
        """Tasks run per node id (for tests and the benchmark's report)."""
        self._owns = False
        self._shared: dict[int, tuple[Any, Shared]] = {}
        if not self.ray.is_initialized():
            self._init()
        self._chunk = self.ray.remote(run_chunk)
        self._job = self.ray.remote(run_job)

    def _init(self) -> None:
        """Join ``RAY_ADDRESS``, or start a new local Ray. Never ``address=None``: Ray would then join the latest
        cluster started on this machine (``/tmp/ray/ray_current_cluster``), e.g. another process's test cluster
        of 1-CPU nodes, where a batched task asking for every CPU of this machine fails."""
        address = os.environ.get("RAY_ADDRESS") or None
        if address:
            check_reachable(address)
        env = {k: os.environ[k] for k in FORWARDED_ENV if k in os.environ}
        try:
            self.ray.init(address=address or "local", include_dashboard=False, logging_level="ERROR",
                          runtime_env={"env_vars": env} if env else None)
        except Exception as err:  # noqa: BLE001 - Ray raises ConnectionError, RuntimeError, ValueError...
            where = f"the Ray cluster at RAY_ADDRESS={address}" if address else "a local Ray"
            raise BenchError(f"cannot start or join {where}: {one_line(err)}") from None
        self._owns = True

    # -- shipping -------------------------------------------------------------------------------------
    def _share(self, tasks: Sequence[tuple]) -> dict[int, Shared]:
        """Arguments used by several tasks (the learner, an opponent every cell plays) go into the object
        store once; those still used by this call keep their reference from earlier calls. The cache holds
        the objects themselves, so an id cannot be reused by another object while it is cached."""
        counts = Counter(id(a) for t in tasks for a in t if not _is_small(a))
        objects = {id(a): a for t in tasks for a in t}
        kept: dict[int, tuple[Any, Shared]] = {}
        for key, n in counts.items():
            if key in self._shared:
                kept[key] = self._shared[key]
            elif n > 1:
                kept[key] = (objects[key], Shared(self.ray.put(objects[key])))
        self._shared = kept
        return {key: ref for key, (_, ref) in kept.items()}

    def _check_fits(self, cpus: int) -> None:
        """A task must fit on one node: Ray would otherwise wait for such a node for ever (a batched task with
        ``learner.threads=0`` asks for all of the driver's CPUs, more than a smaller node has)."""
        nodes = [float(n.get("Resources", {}).get("CPU", 0)) for n in self.ray.nodes() if n.get("Alive")]
        largest = max(nodes, default=0.0)
        if cpus > largest:
            raise BenchError(f"a task asks for {cpus} CPUs (the learner's cpus_per_task) but the largest Ray node "
                             f"has {largest:g}; set learner.threads (vec_env=batch) to at most {largest:g}, lower "
                             "learner.n_envs (vec_env=subproc) or use learner.vec_env=dummy")

    def _chunks(self, fn: Callable[..., Any], tasks: Sequence[tuple], cpus: int) -> list[list[tuple]]:
        total = float(self.ray.cluster_resources().get("CPU", 0))
        self._check_fits(cpus)
        slots = max(1, int(total // cpus))
        most = math.ceil(len(tasks) / slots)  # never fewer chunks than slots
        seconds = self._task_s.get(fn)
        if seconds is None:
            size = math.ceil(len(tasks) / min(len(tasks), slots * self.chunks_per_slot))
        else:
            size = min(most, max(1, math.ceil(self.min_chunk_s / max(seconds, 1e-9))))
        return [list(tasks[i:i + size]) for i in range(0, len(tasks), size)]

    # -- the two maps ---------------------------------------------------------------------------------
    def map(self, fn: Callable[..., Any], tasks: Sequence[tuple]) -> list[Any]:
        if not tasks:
            return []
        cpus = max(task_cpus(t, fn) for t in tasks)
        shared = self._share(tasks)
        refs = [self._chunk.options(num_cpus=cpus, max_retries=self.max_retries)
                .remote(fn, [tuple(shared.get(id(a), a) for a in t) for t in chunk])
                for chunk in self._chunks(fn, tasks, cpus)]
        try:
            chunks = self.ray.get(refs)
        except self.ray.exceptions.RayTaskError as err:
            if isinstance(err.cause, BenchError):  # a user error stays one line, as in the other executors
                raise err.cause from None
            raise
        out: list[Any] = []
        for node, values, _ in chunks:
            self.placements[node] += len(values)
            out.extend(values)
        self._task_s[fn] = sum(c[2] for c in chunks) / len(tasks)
        return out

    def imap_unordered(self, fn: Callable[..., Any], tasks: Sequence[tuple],
                       cpus: Sequence[int] | int = 1) -> Iterator[Outcome]:
        asks = [cpus] * len(tasks) if isinstance(cpus, int) else list(cpus)
        for ask in set(asks):
            self._check_fits(ask)
        pending = {self._job.options(num_cpus=c, max_retries=self.max_retries).remote(fn, t): i
                   for i, (t, c) in enumerate(zip(tasks, asks))}
        try:
            while pending:
                done, _ = self.ray.wait(list(pending), num_returns=1)
                for ref in done:
                    index = pending.pop(ref)
                    try:
                        node, (ok, value) = self.ray.get(ref)
                        self.placements[node] += 1
                    except Exception as err:  # noqa: BLE001 - retries exhausted, node lost, ...
                        ok, value = False, one_line(err)
                    yield Outcome(index, value) if ok else Outcome(index, error=value)
        finally:
            for ref in pending:
                self.ray.cancel(ref)

    def close(self) -> None:
        self._shared = {}
        if self._owns and self.ray.is_initialized():
            self.ray.shutdown()
        self._owns = False
