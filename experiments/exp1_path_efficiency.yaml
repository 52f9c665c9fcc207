# Experiment 1 of the paper: path efficiency of pretrained, frozen networks
# (docs/model.md, Experiment 1). Per world: 3 h of Oja-only and 3 h of adjacency-only
# exploration, goal discovery and one replay, then 20 frozen trials per strategy.
name: exp1_path_efficiency
kind: path_efficiency
worlds:
  - ../worlds/env1_open.yaml
  - ../worlds/env2_one_obstacle.yaml
  - ../worlds/env3_two_obstacles.yaml
  - ../worlds/env4_occluded_goal.yaml
strategies: [small, medium, large, multiscale]
trials: 20
mapping: {oja_hours: 3.0, adjacency_hours: 3.0}
time_limit_minutes: 120
seed: 1
output: ../results/paper/exp1_path_efficiency.h5
maps: {resolution: 0.25}
