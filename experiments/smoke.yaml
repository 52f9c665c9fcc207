# The same machinery as the paper's experiments, cut down to finish in well
# under a minute: two worlds, two strategies, two trials, short mapping.
name: smoke
kind: path_efficiency
worlds: [../worlds/env1_open.yaml, ../worlds/env3_two_obstacles.yaml]
strategies: [medium, multiscale]
trials: 2
mapping: {oja_hours: 0.25, adjacency_hours: 0.25}
time_limit_minutes: 20
seed: 1
output: ../results/smoke.h5
maps: {resolution: 0.5}
