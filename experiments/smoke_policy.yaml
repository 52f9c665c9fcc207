# Policy learning cut down for tests: one world, two strategies, two runs of six episodes.
name: smoke_policy
kind: policy_learning
worlds: [../worlds/env1_open.yaml]
strategies: [large, multiscale]
runs: 2
episodes: 6
time_limit_minutes: 10
discovery_limit_minutes: 120
seed: 3
output: ../results/smoke_policy.h5
maps: {resolution: 1.0, episodes: [0, 5]}
