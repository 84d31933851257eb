"""What the transfer load step reads beside the rates: each victim's digest and the action mode played."""
import hashlib
import json
from pathlib import Path

from bench.report.mujoco.transfer import MEAN, SAMPLED, action_mode, victim_digest


def test_digest_of_the_weights_else_the_recorded_hash(tmp_path: Path) -> None:
    victims = tmp_path / "victims"
    victims.mkdir()
    assert victim_digest(tmp_path, 0) == ""
    (victims / "player_0.json").write_text(json.dumps({"sha256": "abc"}))
    assert victim_digest(tmp_path, 0) == "abc"  # weights not committed: the hash recorded at export
    (victims / "player_0.safetensors").write_bytes(b"weights")
    assert victim_digest(tmp_path, 0) == hashlib.sha256(b"weights").hexdigest()


def test_the_mode_is_the_files_own_else_its_runs_evaluation_mode(tmp_path: Path) -> None:
    assert action_mode({}, tmp_path) == "not recorded"
    (tmp_path / "config.json").write_text(json.dumps({"learner": {"eval_deterministic": False}}))
    assert action_mode({}, tmp_path) == SAMPLED
    assert action_mode({"deterministic": True}, tmp_path) == MEAN
