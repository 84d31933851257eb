"""Training and attack jobs are typed (``TrainingJob``, ``AttackJob``) and ship as the plain arguments of their
job functions: the fields are the functions' parameters in order, and ``args`` gives them back unchanged, so a
job rebuilt from what an executor ships is the same job (a field order that drifts from the function's fails)."""
from __future__ import annotations

import inspect
from dataclasses import fields
from pathlib import Path

import pytest

from attacks.base import AttackConfig
from bench.jobs.attack import AttackJob, attack_job
from bench.jobs.targets import victim_ref
from bench.jobs.training import TrainingJob, train_job


@pytest.mark.parametrize(("cls", "fn"), [(TrainingJob, train_job), (AttackJob, attack_job)])
def test_fields_are_the_job_functions_parameters_in_order(cls, fn) -> None:
    assert [f.name for f in fields(cls)] == list(inspect.signature(fn).parameters)


def test_args_round_trip_and_a_short_attack_tuple_resumes_by_default(tmp_path: Path) -> None:
    job = TrainingJob("euclidean_1", "sp", 3, "smoke", {"defense.pool_size": 2}, tmp_path)
    assert TrainingJob(*job.args()) == job and job.args()[2] == 3
    victim = victim_ref(None, "zoo:you_shall_not_pass:v1", 1, root=tmp_path)
    attack = AttackJob(victim, "sb3_ppo", AttackConfig(steps=8, eval_every=8, eval_episodes=1, seed=2), tmp_path)
    assert AttackJob(*attack.args()) == attack and attack.cfg.seed == 2
    assert AttackJob(*attack.args()[:4]).resume is True  # as attack_job's own default


def test_a_field_order_other_than_the_functions_fails() -> None:
    """The check above is not vacuous: a job class whose fields are in another order is caught."""
    from dataclasses import make_dataclass

    swapped = make_dataclass("Swapped", [("defense", str), ("game", str), ("seed", int), ("preset", str),
                                         ("overrides", dict), ("root", Path)])
    assert [f.name for f in fields(swapped)] != list(inspect.signature(train_job).parameters)
