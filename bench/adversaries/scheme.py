"""The ``adv`` scheme of ``bench.core.specs``: ``adv:<source>:<game>[:<seat>]`` (see ``resolve``)."""
from __future__ import annotations

from bench.adversaries import resolve as _r
from bench.core.specs import ModuleScheme

SCHEME = ModuleScheme(_r)
