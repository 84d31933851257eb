"""The Ray executor: same rows as serial and process executors, every task returned once from a simulated
two-node cluster, a killed worker retried with the same rows, jobs shipped without a shared filesystem (one writer).

One module-scoped two-node cluster (1 CPU each) serves every test, so Ray starts once per test process.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

from bench.core.errors import BenchError
from bench.core.exec.executors import make_executor, task_cpus
from bench.core.exec.ray import RayExecutor, check_reachable
from bench.core.store import Run, run_path
from bench.jobs.mapping import run_jobs
from bench.jobs.training import build_config, train, train_job

ray = pytest.importorskip("ray")
EUCLID = {"max_iterations": 8, "stop_rule": "budget"}
MUJOCO = {"max_iterations": 2, "learner.threads": 1}
"""The cluster's nodes have one CPU each: a batched task (the MuJoCo default) asks for ``threads`` of them."""


@pytest.fixture(scope="module")
def cluster():
    """Two simulated nodes on this machine, one CPU each."""
    from ray.cluster_utils import Cluster

    import ray.cloudpickle

    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])  # workers need not import tests/
    nodes = Cluster(initialize_head=True, head_node_args={"num_cpus": 1})
    nodes.add_node(num_cpus=1)
    ray.init(address=nodes.address, logging_level="ERROR", runtime_env={"env_vars": {"MUJOCO_GL": "egl"}})
    yield nodes
    ray.shutdown()
    nodes.shutdown()


@pytest.fixture(autouse=True)
def results(tmp_path, monkeypatch):
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path))
    return tmp_path


@pytest.fixture
def executors(monkeypatch):
    """Every executor a defense loop makes, kept for inspection (placements)."""
    import defenses.base

    made = []

    def keep(name, workers=2):
        made.append(make_executor(name, workers))
        return made[-1]

    monkeypatch.setattr(defenses.base, "make_executor", keep)
    return made


def rows(game: str, defense: str, seed: int, preset: str, overrides: dict, root: Path, monkeypatch) -> str:
    rid, _ = train(build_config(game, defense, seed, preset, overrides), root)
    return Run(run_path(root, rid)).file("metrics.csv").read_text()


def test_euclidean_rows_match_serial_and_process_and_every_task_returns_once(results, monkeypatch, executors,
                                                                           request):
    """Which node runs a task is Ray's choice (under load one node may take them all), so what is asserted is
    what the executor guarantees: every task it was given returned exactly once, from a node of the cluster."""
    serial = rows("euclidean_3", "patrol", 2, "smoke", EUCLID, results / "serial", monkeypatch)
    process = rows("euclidean_3", "patrol", 2, "smoke", {**EUCLID, "executor": "process"}, results / "p", monkeypatch)
    request.getfixturevalue("cluster")
    submitted: list[int] = []
    honest_map = RayExecutor.map

    def counting_map(self, fn, tasks):
        submitted.append(len(tasks))
        return honest_map(self, fn, tasks)

    monkeypatch.setattr(RayExecutor, "map", counting_map)
    on_ray = rows("euclidean_3", "patrol", 2, "smoke", {**EUCLID, "executor": "ray"}, results / "ray", monkeypatch)
    assert serial == process == on_ray
    (ray_executor,) = [e for e in executors if e.name == "ray"]
    assert sum(ray_executor.placements.values()) == sum(submitted) > 0, (ray_executor.placements, submitted)
    assert set(ray_executor.placements) <= {node["NodeID"] for node in ray.nodes()}


def test_mujoco_smoke_rows_match_serial_and_ray(results, monkeypatch, cluster):
    serial = rows("you_shall_not_pass", "patrol", 1, "smoke", MUJOCO, results / "serial", monkeypatch)
    on_ray = rows("you_shall_not_pass", "patrol", 1, "smoke", {**MUJOCO, "executor": "ray"}, results / "ray",
                  monkeypatch)
    assert serial == on_ray


class CrashOnce:
    """A learner whose first ``train`` call kills its worker process (as an OOM kill or a lost node would);
    the marker file makes the retry, in a fresh worker, go through."""

    def __init__(self, inner, marker: str) -> None:
        self.inner, self.marker = inner, marker

    def __getattr__(self, name):
        if name.startswith("__") or "inner" not in self.__dict__:
            raise AttributeError(name)
        return getattr(self.inner, name)

    def train(self, *args):
        if not os.path.exists(self.marker):
            Path(self.marker).touch()
            os._exit(1)
        return self.inner.train(*args)


def test_a_killed_worker_is_retried_and_the_rows_are_the_same(results, monkeypatch, cluster):
    import defenses.base

    serial = rows("euclidean_1", "mmfatrol", 0, "smoke", EUCLID, results / "serial", monkeypatch)
    marker = results / "crashed"
    real = defenses.base.make_learner
    monkeypatch.setattr(defenses.base, "make_learner", lambda *a: CrashOnce(real(*a), str(marker)))
    on_ray = rows("euclidean_1", "mmfatrol", 0, "smoke", {**EUCLID, "executor": "ray"}, results / "ray", monkeypatch)
    assert marker.is_file() and on_ray == serial


def boom(*_):
    raise ZeroDivisionError("a bug in a job")


def test_jobs_on_ray_write_through_the_driver_resume_and_report_failures(results, monkeypatch, cluster):
    """Workers get their inputs shipped and return their files; a partial run on the driver is resumed by the
    worker to the same rows; a failing job (not a BenchError) is one line and the others finish."""
    spec = [("euclidean_2", "sp", s, "smoke", {"max_iterations": 12, "stop_rule": "budget"}) for s in (0, 1)]
    with make_executor("serial") as serial:
        reference = run_jobs(serial, train_job, [(*job, results / "serial") for job in spec])
    expected = [Run(run_path(results / "serial", rid)).file("metrics.csv").read_text() for rid, _ in reference.values]

    root = results / "ray"
    jobs = [(*job, root) for job in spec]

    class Stop(Exception):
        pass

    def stop(t, row):
        if t == 5:
            raise Stop

    with pytest.raises(Stop):  # a partial run, checkpointed at iteration 5, on the driver only
        train(build_config(*spec[0]), root, on_iteration=stop)
    with RayExecutor() as executor:
        report = run_jobs(executor, train_job, jobs)
        failed = run_jobs(executor, boom, [("x",)])
    assert [Run(run_path(root, rid)).file("metrics.csv").read_text() for rid, _ in report.values] == expected
    assert not report.errors and failed.errors == ["x: ZeroDivisionError: a bug in a job"]
    assert len(list(run_path(root, reference.values[0][0]).glob("checkpoint-*"))) == 1  # the driver's old one deleted


def test_attack_jobs_on_ray_get_their_victim_shipped(results, monkeypatch, cluster):
    from attacks.base import AttackConfig
    from bench.core.families import attack_defaults
    from bench.jobs.attack import attack_job
    from bench.jobs.targets import victim_ref

    rid, _ = train(build_config("euclidean_4", "sp", 0, "smoke", {"max_iterations": 5}), results)
    victim = victim_ref(rid, None, 1, root=results)
    jobs = [(victim, "ppo", AttackConfig(**attack_defaults("smoke", "euclidean"), seed=s), results) for s in (0, 1)]
    with RayExecutor() as executor:
        on_ray = run_jobs(executor, attack_job, jobs)
    files = [run_path(results, rid) / "attacks" / f"ppo_p1_s{s}" / "curve.csv" for s in (0, 1)]
    shipped = [f.read_text() for f in files]
    for f in files:
        f.unlink()
        (f.parent / "summary.json").unlink()
    here = run_jobs(make_executor("serial"), attack_job, jobs)
    assert not on_ray.errors and on_ray.values == here.values and shipped == [f.read_text() for f in files]


def _unpickled(log: str) -> "Big":
    with open(log, "a") as fh:
        fh.write("x")
    return Big(log)


class Big:
    """Stands in for a learner: records every unpickling in ``log``."""

    def __init__(self, log: str) -> None:
        self.log = log

    def __reduce__(self):
        return _unpickled, (self.log,)


def worker_pid(big: Big, i: int) -> tuple[int, int]:
    return i, os.getpid()


def test_a_shared_argument_is_shipped_once_and_unpickled_once_per_worker(results, cluster):
    big, log = Big(str(results / "unpickled")), results / "unpickled"
    pids = set()
    with RayExecutor() as executor:
        for _ in range(3):  # three maps, as three iterations of a defense
            out = executor.map(worker_pid, [(big, i) for i in range(8)])
            assert [i for i, _ in out] == list(range(8))
            pids |= {pid for _, pid in out}
    assert 1 <= len(log.read_text()) <= len(pids) < 24  # 24 tasks: once per worker process, not per task


def worker_start_method(_: int) -> str:
    from bench.core.exec.worker_pool import start_method

    return start_method()


def test_worker_processes_are_spawned_inside_ray_workers_not_forked(cluster):
    """A child forked inside a Ray worker inherits its gRPC threads and raylet connection (A3C workers forked
    there lost the Ray worker under load), so worker pools started inside a Ray task spawn."""
    from bench.core.exec.worker_pool import _in_ray_worker

    assert not _in_ray_worker()  # the driver is connected, but not as a worker
    with RayExecutor() as executor:
        assert executor.map(worker_start_method, [(0,), (1,)]) == ["spawn", "spawn"]


def test_a_task_asking_more_cpus_than_the_cluster_has_is_one_error(cluster):
    from bench.core.sb3.learner import SB3Learner
    from bench.core.sb3.settings import SB3Config

    learner = SB3Learner("sumo_ants", {"max_cycles": 10}, SB3Config(n_envs=3, n_steps=16, vec_env="subproc"))
    assert learner.cpus_per_task() == 3 and task_cpus((learner, 1)) == 3

    def play(*_):
        return None

    play.single_cpu = True  # payoff estimation plays in-process
    assert task_cpus((learner, 1), play) == 1
    with RayExecutor() as executor, pytest.raises(BenchError, match="asks for 3 CPUs"):
        executor.map(lambda *_: None, [(learner,), (learner,)])
    batched = SB3Learner("sumo_ants", {"max_cycles": 10}, SB3Config(n_envs=2, n_steps=16, threads=2))
    assert batched.cpus_per_task() == 2  # 2 CPUs in all, but no node has 2: an error, not a wait for ever
    with RayExecutor() as executor:
        with pytest.raises(BenchError, match="asks for 2 CPUs .* largest Ray node has 1"):
            executor.map(lambda *_: None, [(batched,)])
        with pytest.raises(BenchError, match="asks for 2 CPUs .* largest Ray node has 1"):
            list(executor.imap_unordered(lambda *_: None, [(batched,)], 2))


def test_cpus_per_task_of_the_learners():
    from bench.core.game_learner import make_learner
    from bench.core.gaussian import GaussianConfig
    from bench.core.sb3.settings import SB3Config

    assert make_learner("euclidean_1", {}, GaussianConfig()).cpus_per_task() == 1
    assert make_learner("euclidean_1", {}, GaussianConfig(a3c_workers=3), "a3c").cpus_per_task() == 3
    assert make_learner("sumo_ants", {}, SB3Config(n_envs=4, vec_env="dummy")).cpus_per_task() == 1  # in-process
    assert make_learner("sumo_ants", {}, SB3Config(n_envs=4, threads=1)).cpus_per_task() == 1  # the batch default
    assert make_learner("sumo_ants", {}, SB3Config(n_envs=4)).cpus_per_task() == (os.cpu_count() or 1)
    assert make_learner("sumo_ants", {}, SB3Config(n_envs=4, vec_env="subproc")).cpus_per_task() == 4


@pytest.mark.parametrize("name", ["serial", "process"])
def test_job_failures_of_any_kind_are_one_line_and_the_others_finish(name):
    with make_executor(name) as executor:
        report = run_jobs(executor, divide, [(1, 2), (1, 0), ("a", 1)])
    assert report.values == [0.5]
    assert sorted(report.errors) == ["1/0: ZeroDivisionError: division by zero",
                                     "a/1: TypeError: unsupported operand type(s) for /: 'str' and 'int'"]


def divide(a, b):
    return a / b


def qr_sum(n: int) -> float:
    import torch

    return float(torch.linalg.qr(torch.ones(n, n) + torch.eye(n))[1].abs().sum())


def test_process_executor_after_torch_threads_does_not_hang():
    """A child forked after torch's OpenMP threads started hangs in its first parallel kernel: spawn then."""
    import signal

    import torch

    from bench.core.exec.worker_pool import start_method

    threads = torch.get_num_threads()
    torch.set_num_threads(2)
    signal.alarm(300)  # a hang fails the test instead of the CI job
    try:
        expected = [qr_sum(256), qr_sum(257)]  # starts the OpenMP pool here
        assert start_method() == "spawn"
        with make_executor("process") as executor:
            assert executor.map(qr_sum, [(256,), (257,)]) == pytest.approx(expected)
    finally:
        signal.alarm(0)
        torch.set_num_threads(threads)


def test_missing_ray_and_unreachable_address_are_one_line(monkeypatch):
    with pytest.raises(BenchError, match="not host:port"):
        check_reachable("nonsense")
    with pytest.raises(BenchError, match="cannot reach the Ray cluster at RAY_ADDRESS=127.0.0.1:9"):
        check_reachable("127.0.0.1:9", timeout=2)
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray -> ImportError
    with pytest.raises(BenchError, match=r"pip install -e '.\[ray\]'"):
        make_executor("ray")


def test_without_ray_address_a_new_local_ray_starts_never_the_latest_cluster(monkeypatch):
    """Known answer: ``ray.init`` gets ``address='local'`` (a new instance), not None, which would join the
    latest cluster on the machine (under pytest-xdist, the other worker's 1-CPU test cluster); with RAY_ADDRESS
    set, that address."""
    import bench.core.exec.ray as module

    calls = []

    class FakeRay:
        def is_initialized(self) -> bool:
            return False

        def init(self, **kwargs):
            calls.append(kwargs["address"])

        def remote(self, fn):
            return fn

    monkeypatch.setattr(module, "import_ray", FakeRay)
    monkeypatch.setattr(module, "check_reachable", lambda address: None)
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    RayExecutor()
    monkeypatch.setenv("RAY_ADDRESS", "10.0.0.1:6379")
    RayExecutor()
    assert calls == ["local", "10.0.0.1:6379"]
