# Experiment 2 of the paper: policy learning from scratch in the open arena
# (docs/model.md, Experiment 2). Per strategy 5 runs of 51 episodes: episode 0 explores
# until the goal, episodes 1-50 exploit with Oja, adjacency and TD learning on.
name: exp2_policy_learning
kind: policy_learning
worlds: [../worlds/env1_open.yaml]
strategies: [small, medium, large, multiscale]
runs: 5
episodes: 51
time_limit_minutes: 120
seed: 2
output: ../results/paper/exp2_policy_learning.h5
maps: {resolution: 0.5, episodes: [0, 5, 50]}
