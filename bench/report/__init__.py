"""``bench report``: a pure function from run folders to tables, figures and HTML pages (``build``).

The layout reads top to bottom: ``check`` (``bench report --check``) over ``build``, which joins the two game
families' packages, ``euclidean/`` and ``mujoco/``, each load -> aggregate -> render; under them the shared
pieces: the runs (``runs``), provenance, statistics (``paired``, ``separation``, ``ranks``, ``hypotheses``,
``iqm``, ``arithmetic``, ``bands``), formatting (``fmt``, ``page``), writers (``writers``, ``html``, ``files``) and ``basics``. Imports
only point down; this file imports nothing, so using a shared piece loads no other.
"""
