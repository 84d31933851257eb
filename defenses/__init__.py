"""Defense plugins: one small file per method, registered by name, imported lazily.

To add a defense, write ``defenses/mine.py`` with a ``Defense`` subclass and register it here.
"""
from bench.core.registry import Registry

DEFENSES: Registry = Registry("defense")
DEFENSES.register("sp", "defenses.sp:SelfPlay")
DEFENSES.register("sp_a3c", "defenses.sp_a3c:SelfPlayA3C")
DEFENSES.register("patrol", "defenses.patrol:Patrol")
DEFENSES.register("mmfatrol", "defenses.mmfatrol:MMFatrol")
DEFENSES.register("psro", "defenses.psro:PSRO")
