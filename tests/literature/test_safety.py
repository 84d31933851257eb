"""A malicious pickle is refused before it runs; bad paths and unknown specs are one-line errors (also from
the command line: exit 1, one line, no traceback). None of these needs the shared files."""
from __future__ import annotations

import os
import pickle
import subprocess
import sys
from pathlib import Path

import pytest

from bench.core.errors import BenchError
from bench.core.specs import resolve_spec
from bench.literature.files import read_patrol_model, read_rllib_filter, safe_unpickle
from bench.literature.importer import import_tree


class _Payload:
    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):  # what a malicious file does: call os.system on load
        return (os.system, (f"touch {self.marker}",))


def _fake_patrol_clone(root: Path, marker: Path) -> Path:
    """A clone whose one PATROL run has an os.system payload as its obs_rms (its model is a valid dict)."""
    run = root / "MuJoCo" / "victim-agents" / "minimax" / "SumoAnts-v0" / "party_0" / "lr_1e-4_x"
    run.mkdir(parents=True)
    (run / "model").write_bytes(pickle.dumps({"model_1/logstd": __import__("numpy").zeros(8, "float32")}))
    (run / "obs_rms").write_bytes(pickle.dumps(_Payload(marker)))
    return root


def test_os_system_pickle_is_refused_before_it_runs(tmp_path: Path) -> None:
    marker = tmp_path / "ran"
    bad = tmp_path / "obs_rms"
    bad.write_bytes(pickle.dumps(_Payload(marker)))
    for reader in (safe_unpickle, read_rllib_filter, read_patrol_model):
        with pytest.raises(BenchError, match=r"refusing to unpickle (posix|os|nt)\.system"):
            reader(bad)
    assert not marker.exists()
    pickle.loads(bad.read_bytes())  # the broken variant, a plain pickle.load, does run it: the test can fail
    assert marker.exists()


def test_import_of_a_malicious_clone_fails_in_one_line_and_runs_nothing(tmp_path: Path) -> None:
    marker = tmp_path / "ran"
    clone = _fake_patrol_clone(tmp_path / "clone", marker)
    with pytest.raises(BenchError, match="refusing to unpickle"):
        import_tree(clone, tmp_path / "out", say=lambda s: None)
    assert not marker.exists() and not (tmp_path / "out").exists()


def _bench(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "bench.cli", *args], capture_output=True, text=True,
                          env={**os.environ, **(env or {})}, timeout=120)


def test_cli_errors_are_one_line(tmp_path: Path) -> None:
    marker = tmp_path / "ran"
    clone = _fake_patrol_clone(tmp_path / "clone", marker)
    for args in (["literature", "import", str(tmp_path / "nowhere")], ["literature", "import", str(clone)]):
        res = _bench(*args, "--out", str(tmp_path / "out"))
        assert res.returncode == 1, res
        assert res.stderr.startswith("error: ") and len(res.stderr.strip().splitlines()) == 1, res.stderr
        assert "Traceback" not in res.stderr + res.stdout
    assert not marker.exists()


@pytest.mark.parametrize("spec, message", [
    ("lit:nobody:sumo_ants:minimax:0", "bad literature spec"),
    ("lit:patrol2023:kick_and_defend:minimax:0", "no literature victim patrol2023:kick_and_defend:minimax"),
    ("lit:patrol2023:sumo_ants:maximin:0", "no literature victim"),
    ("lit:patrol2023:sumo_ants:minimax", "needs a seat"),
    ("lit:patrol2023:sumo_ants:minimax:7", "bad seat"),
    ("lit:retrained:kick_and_defend:guo2021:5", "no literature victim"),
    ("lit:retrained:kick_and_defend:guo2021:0:1", "plays seat 0 only"),
    ("lit:retrained:kick_and_defend:guo2021:0", "not found in"),
])
def test_bad_specs_are_one_line_errors(spec: str, message: str, tmp_path: Path,
                                       monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("BENCH_LIT_DIR", str(tmp_path))
    with pytest.raises(BenchError, match=message) as err:
        resolve_spec(spec)
    assert "\n" not in str(err.value)
