"""A game family's share of the report, as its render step hands it to ``bench.report.build``: its tables (not
yet written), its figures (written), their titles and one-line readings, and what its HTML page shows besides.
The build step writes the tables, ``tables/report.md`` and the HTML pages from the pages of every family, so
neither family's package knows of the other."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from bench.report.fmt import Table


@dataclass(frozen=True)
class Page:
    family: str
    """The family's name in ``bench.core.families.FAMILIES`` (its page is ``<family>.html``)."""
    tables: tuple[Table, ...] = ()
    """Tables that have data, in the report's order."""
    figures: dict[str, list[Path]] = field(default_factory=dict)
    """Figure stem -> its written files (PNG first)."""
    titles: dict[str, str] = field(default_factory=dict)
    readings: dict[str, str] = field(default_factory=dict)
    """Figure stem -> the sentence a careful reader says on seeing it (``readings`` of the family)."""
    lead: str = ""
    """A sentence for the head of ``tables/report.md`` (the Euclidean convergence criterion), or nothing."""
    videos: tuple[str, ...] = ()
    """Videos shown on the family's page (paths relative to the results root)."""
    lead_figure: str = ""
    """The figure the report's index shows first, the family's answer at a glance (empty: its first figure)."""
    verdicts: dict[str, tuple[str, ...]] = field(default_factory=dict)
    """Table stem -> the lines that say what the table concludes, computed from the data; the index shows them
    beside the figures' readings so a reader gets the answer before the detail. A table without any is linked."""
