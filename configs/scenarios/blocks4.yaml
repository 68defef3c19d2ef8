# Back-end only: distributed-mapper's 4-robot blocks world (16 poses per robot, simulated
# noise), one cmap-peer per robot over DDS. `cmap swarm --scenario configs/scenarios/blocks4.yaml`
# from the checkout root. Schema: peers/swarm/scenario.h. Unknown keys are errors.
name: blocks4

data:
  g2o_folder: ../shared/data/multirobot_distributed_mapper/blocks_world/4robots

team:
  name: blocks4
  peers: [robot0, robot1, robot2, robot3]

swarm:
  peer_config_dir: configs/peers
  timeout_s: 60
  settle_s: 1.0
