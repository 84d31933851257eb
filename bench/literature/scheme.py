"""The ``lit`` scheme of ``bench.core.specs`` (grammar in ``bench.literature``, logic in ``resolve``)."""
from __future__ import annotations

from bench.core.specs import ModuleScheme
from bench.literature import resolve as _r

SCHEME = ModuleScheme(_r)
