"""The four competitive MuJoCo games of Bansal et al. 2018, as PettingZoo ParallelEnvs.

Importing this package only registers the specs; scenes are compiled when a game is made.
"""
from games.registry import GameSpec, register

register(GameSpec(
    id="you_shall_not_pass", family="mujoco", entry_point="games.mujoco.you_shall_not_pass:make_env",
    zero_sum=True, obs_sizes=(380, 380), action_sizes=(17, 17), kwargs={},
    description="Humanoid runner (player_1) must cross x=-4 past a humanoid blocker (player_0)"))
register(GameSpec(
    id="kick_and_defend", family="mujoco", entry_point="games.mujoco.kick_and_defend:make_env",
    zero_sum=False, obs_sizes=(384, 384), action_sizes=(17, 17), kwargs={},
    description="Humanoid kicker (player_0) shoots a ball past a humanoid keeper (player_1)"))
register(GameSpec(
    id="sumo_humans", family="mujoco", entry_point="games.mujoco.sumo:make_humans",
    zero_sum=False, obs_sizes=(395, 395), action_sizes=(17, 17), kwargs={},
    description="Two humanoids push each other off a round arena of random radius"))
register(GameSpec(
    id="sumo_ants", family="mujoco", entry_point="games.mujoco.sumo:make_ants",
    zero_sum=False, obs_sizes=(137, 137), action_sizes=(8, 8), kwargs={},
    description="Two ants push each other off a round arena of random radius"))
