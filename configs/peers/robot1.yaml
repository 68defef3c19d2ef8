# cmap-peer for robot 1 of a back-end-only team (multi-robot g2o folder, file 1.g2o).
# Every section and key is optional except robot.id; absent keys keep the defaults of
# peers/peer/peer_config.h (which come from consensus::AgentOptions and DdsOptions).
# `cmap-peer --config configs/peers/robot1.yaml --print-config` shows every effective value.
robot:
  id: 1
  name: robot1

dds:
  domain_id: 0            # cmap swarm and the tests override it with --domain
  loopback_only: false    # shared memory + UDP; --loopback for single-host runs
  liveliness_lease_s: 1.0
  participant_lease_s: 2.0

data:
  information: strict     # refuse non-positive-definite information (repair: fix and count)

consensus:
  mode: full
  weights: information

loop:
  startup_wait_s: 5.0
