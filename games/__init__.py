"""The games layer: PettingZoo ParallelEnvs and their specs. Imports nothing else of the project."""
from games.registry import GameSpec, UnknownGameError, all_specs, make, register, spec

__all__ = ["GameSpec", "UnknownGameError", "all_specs", "make", "register", "spec"]
