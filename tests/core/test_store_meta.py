"""meta.json says where a run came from: the code's commit and whether it was modified, and the game's rules
version (so results of an older MuJoCo default cannot be mixed with new ones silently)."""
import json

import games
from bench.core.store import Run, source_revision


def test_meta_records_rules_version_and_source_revision(tmp_path):
    run = Run(tmp_path / "r")
    run.create({"game": "sumo_ants"}, 0)
    meta = json.loads((tmp_path / "r" / "meta.json").read_text())
    assert meta["game_version"] == games.spec("sumo_ants").version == 2
    assert set(source_revision()) == {"git_commit", "git_dirty"} and "git_dirty" in meta


def test_an_unregistered_game_has_no_version(tmp_path):
    run = Run(tmp_path / "r")
    run.create({"game": "chess"}, 0)
    assert json.loads((tmp_path / "r" / "meta.json").read_text())["game_version"] is None
