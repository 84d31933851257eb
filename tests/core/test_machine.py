"""``bench.machine``: the CPU model and load that reproduce prints beside its wall time."""
from pathlib import Path

from bench.machine import cpu_model, describe, machine_record


def test_cpu_model_reads_the_first_model_name(tmp_path: Path) -> None:
    info = tmp_path / "cpuinfo"
    info.write_text("processor\t: 0\nvendor_id\t: AuthenticAMD\nmodel name\t: AMD  EPYC 7B13\n\n"
                    "processor\t: 1\nmodel name\t: other\n")
    assert cpu_model(info) == "AMD EPYC 7B13"


def test_cpu_model_without_cpuinfo_falls_back(tmp_path: Path) -> None:
    assert cpu_model(tmp_path / "absent") != ""


def test_record_and_line_say_model_cpus_and_load() -> None:
    record = machine_record([1.0, 2.5, 3.0])
    assert record["cpus"] >= 1 and record["loadavg_start"] == [1.0, 2.5, 3.0]
    line = describe(record)
    assert record["cpu_model"] in line and "2.50 at start" in line
    assert "n/a at start" in describe({**record, "loadavg_start": None})


def test_the_benchmark_lines_come_from_the_one_machine_and_revision_record(monkeypatch) -> None:
    import bench.core.store as store
    from bench.machine import cpu_model, machine_line, revision_line

    assert machine_line().startswith(f"{cpu_model()}, ") and "load average" in machine_line()
    monkeypatch.setattr(store, "source_revision", lambda: {"git_commit": "0123abcd" * 5, "git_dirty": True})
    assert revision_line() == "0123abc (uncommitted changes)"
    monkeypatch.setattr(store, "source_revision", lambda: {"git_commit": "unknown", "git_dirty": None})
    assert revision_line() == "unknown"
