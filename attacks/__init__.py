"""Attack plugins, registered by name and game family; entry points are imported lazily."""
from bench.core.registry import Registry

ATTACKS: Registry = Registry("attack")
# name -> "module:Class"; the class says which families it supports.
ATTACKS.register("best_response", "attacks.best_response:BestResponse")
ATTACKS.register("ppo", "attacks.ppo:GaussianPPO")
ATTACKS.register("sb3_ppo", "attacks.sb3_ppo:SB3PPO")

DEFAULT_ATTACKS = {"euclidean": "ppo", "mujoco": "sb3_ppo"}
"""The attack ``bench attack`` runs when none is named, by the victim's game family."""
