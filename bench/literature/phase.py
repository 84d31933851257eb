"""The positive control as jobs over the executors: the literature phase of ``bench reproduce --suite mujoco``.

Per game of the reproduction and adversary a retrained victim was retrained against, one job (``ControlJob``)
plays the cells of ``bench.literature.control`` that can play here: each imported retrained victim of that game
and adversary, and the zoo victim it started from, against that adversary on the same episode seeds. A job
plays nothing where the adversary or every retrained victim of its pair is missing, so only what is imported is
planned; the zoo victim's cell comes with the first seed, because a retrained row means nothing without its
reference. The cells go to ``<results root>/literature/cells/`` (``bench report`` of the root reads them there,
``bench.report.mujoco.literature.REPRODUCE_FOLDER``), one file per cell, so a rerun plays only the missing ones.
The play is ``control.play_cells``, the same as ``bench literature control``'s.

A job declares the files it ships (``shipping``): its own stored cells, so a sandboxed job (Ray) resumes too
and the driver writes back the new ones. Policy files (adversaries, literature victims, zoo agents) are read
where the job runs, as for the transfer jobs (``bench.adversaries.transfer``).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from bench.adversaries.resolve import find as find_adversary
from bench.core.errors import BenchError
from bench.core.exec.sandbox import SANDBOX_ROOT, InSandbox, real_root
from bench.jobs.mapping import Shipping
from bench.literature import catalog as cat
from bench.literature.control import ZOO, cell_file, play_cells
from bench.literature.importer import lit_dirs
from bench.literature.resolve import find as find_victim
from bench.report.mujoco.literature import REPRODUCE_FOLDER as FOLDER

EPISODES = {"smoke": 2, "small": 200, "paper": 500}
"""Episodes per positive-control cell in ``bench reproduce --suite mujoco``, per preset (``paper``: the issue's
500 per cell)."""
SEED = 0


def _imported(game: str, adv: str, seed: int) -> bool:
    victim = cat.find_victim(cat.RETRAINED, game, f"{adv}:{seed}")
    try:
        find_victim(victim, victim.seats[0])
        return True
    except BenchError:
        return False


def playable(game: str, adv: str) -> list[str]:
    """The victim names (``control.cells``' third field) of ``game`` and ``adv`` that can play here: the zoo
    victim and each imported retrained seed, or none without the adversary or any retrained seed."""
    try:
        find_adversary(adv, game)
    except BenchError:
        return []
    seeds = [f"{adv}:{s}" for s in cat.SEEDS if _imported(game, adv, s)]
    return [ZOO, *seeds] if seeds else []


@dataclass(frozen=True)
class ControlJob:
    """One game and adversary's positive-control cells, as a job over the executors."""

    game: str
    adversary: str
    names: tuple[str, ...]
    """The victims to play, zoo first (``playable``)."""
    episodes: int
    seed: int
    mode: str
    root: Path | InSandbox

    @property
    def label(self) -> str:
        return f"literature/{self.game}/{self.adversary}"

    def files(self, root: Path) -> list[Path]:
        """Its cells' files under ``root``."""
        return [cell_file(root / FOLDER, self.game, self.adversary, n, self.episodes, self.seed, self.mode)
                for n in self.names]

    def done(self) -> bool:
        """Whether every cell is stored."""
        return all(p.is_file() for p in self.files(_driver_root(self.root)))

    def shipping(self) -> Shipping:
        """Its stored cells (a missing one ships nothing); the new ones come back through the driver."""
        root = _driver_root(self.root)
        mounts = {p.relative_to(root).as_posix(): p for p in self.files(root)}
        return Shipping((replace(self, root=SANDBOX_ROOT),), mounts, 1, root)


def control_job(job: ControlJob) -> dict[str, Any]:
    """Picklable job function for executors: play the job's missing cells; how many it played and kept."""
    plan = [(job.game, job.adversary, n) for n in job.names]
    played = play_cells(plan, job.episodes, job.seed, job.mode, _driver_root(job.root) / FOLDER, say=lambda _: None)
    return {"game": job.game, "adversary": job.adversary, "played": played, "kept": len(plan) - played}


def _driver_root(root: Path | InSandbox) -> Path:
    return real_root(root, "literature")


def control_jobs(modes: dict[str, str], preset: str, root: Path) -> list[tuple[ControlJob]]:
    """One job per game of ``modes`` (game -> the action mode its runs evaluate in) with retrained victims and
    adversary with anything to play (``playable``), at ``preset``'s episodes and seed 0; none where nothing is
    imported."""
    episodes = EPISODES.get(preset, EPISODES["small"])
    jobs = []
    for game, mode in modes.items():
        if game not in cat.RETRAINED_FOLDERS:
            continue
        for adv in cat.ATTACK_FOLDERS:
            names = playable(game, adv)
            if names:
                jobs.append((ControlJob(game, adv, tuple(names), episodes, SEED, mode, root),))
    return jobs


def skipped_line() -> str:
    """Why the phase has no job, in one line: no literature victim imported at all, or none of these games
    whose adversary is imported."""
    if not any(any(d.glob("*.json")) for d in lit_dirs() if d.is_dir()):
        return "literature: no literature victims imported (bench literature import PATH); skipped"
    return ("literature: no retrained victim of these games whose adversary is imported (bench adversaries "
            "import PATH); skipped")
