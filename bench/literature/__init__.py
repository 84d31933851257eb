"""Defended victims from the literature, imported from their authors' original files into safe policy files.

Two public repositories ship victims that a published defense trained:

- ``Henrygwb/rl_robust_minimax`` (PATROL, Guo, Wang et al., USENIX Security 2023), ``MuJoCo/victim-agents``:
  PATROL's minimax victims and the self-play baseline of the same code (RLlib, about 300M steps), 11 policies;
- ``nuwuxian/rl_adv_valuediff`` (Guo et al., ICML 2021), ``MuJoCo/retrained-victim``: the zoo victim retrained
  against Guo et al.'s adversary (``our_attack``) and against Gleave et al.'s (``ucb``), 4 games x 2 x 3 seeds.

``bench literature import PATH`` converts them (``bench.literature.importer``); the ``lit`` spec scheme names
them wherever a policy spec works (``--victim``, ``--opponent``, ``bench versus``)::

    lit:patrol2023:<game>:<method>[:<seat>]     method: minimax | selfplay | selfplay-lr5e-3 (sumo_ants only)
    lit:retrained:<game>:<adversary>:<seed>[:<seat>]   adversary: guo2021 | gleave2020, seed: 0 | 1 | 2

e.g. ``lit:patrol2023:you_shall_not_pass:minimax:1`` (PATROL's runner), ``lit:retrained:kick_and_defend:guo2021:0``
(the kicker retrained against guo2021's keeper). A seat is ``0``/``1``/``player_<p>``; PATROL's policies exist
per seat (``party_<p>`` is seat p; the Sumo self-play runs are one policy for both seats); a retrained victim
plays the seat its adversary attacked. Whether a victim plays mean or sampled actions is the caller's action
mode, recorded in every row of the commands that play it.
"""
