# Back-end only: sphere2500 (2500 poses, 4949 constraints) cut into 5 contiguous robots of
# 500 poses (consensus::SplitContiguous, written to <out>/data/), one cmap-peer per robot.
# `cmap swarm --scenario configs/scenarios/sphere2500_5.yaml` from the checkout root.
# Schema: peers/swarm/scenario.h. Unknown keys are errors.
name: sphere2500_5

data:
  g2o_file: ../shared/data/pgo3d_benchmarks/sphere2500.g2o
  split_robots: 5

team:
  name: sphere2500_5
  peers: [robot0, robot1, robot2, robot3, robot4]

swarm:
  peer_config_dir: configs/peers
  timeout_s: 300           # converges in 20-40 s on 2 cores (docs/BENCHMARKS.md, DDS section)
  settle_s: 1.0
