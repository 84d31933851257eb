"""The MuJoCo games' report (no reference point, win rates): load -> aggregate -> render, in one direction.

``load`` (with ``transfer``) adds the attack runs, cross-play records, videos and the published adversaries'
transfer files to the shared ``bench.report.runs``; ``aggregate`` (with ``table2`` and ``published``) computes
Table 2, Figure 1, Table 3 and the robustness tables; ``views`` and ``published_render`` format the tables,
and ``render`` draws Figure 1 and hands ``bench.report.build`` the family's ``Page``. Imports only point down
to the shared pieces of ``bench.report``, never to ``bench.report.euclidean``.
"""
