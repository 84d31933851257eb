"""The Euclidean games' report (games with a reference point): load -> aggregate -> render, in one direction.

``load`` adds the attacks on the Euclidean runs to the shared ``bench.report.runs``; ``aggregate`` (with
``curves`` and ``psro``) computes Table 1, its reductions, robustness, Figure 2's K sweep, the games 6-7 table
and the curves; ``views`` formats the tables, ``readings`` states what each figure shows, and ``render`` draws
the figures and hands ``bench.report.build`` the family's ``Page``. Imports only point down to the shared
pieces of ``bench.report``, never to ``bench.report.mujoco``.
"""
