"""The engine: policies and their files, learners, payoff estimation, executors, the run store, configs."""
