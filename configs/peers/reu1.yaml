# cmap-peer for REU-1 of the lunar_team recording (cmap sim --scenario
# configs/scenarios/lunar_team.yaml): the front end builds its graph from the
# lidar recording, then it optimises with the team over DDS.
robot:
  id: 1
  name: reu1             # the robot's name in the recording's dataset.yaml

data:
  front_end: configs/mapping/lidar.yaml   # dataset: given by --data

consensus:
  mode: full
  # Stages 1-2 only initialise stage 3: with unit weights, as distributed-mapper,
  # and up to 100 sweeps. With the information matrices (odometry rotations
  # 100x stiffer than detections) the chordal initialisation on lunar_team was
  # metres off and stage 3 never converged from it.
  weights: unit
  full_mode_initialisation_sweeps: 100
  # Stage 3 on ~900 poses: stop at 5 mm moves and 1e-5 relative decrease
  # (the defaults, 0.1 mm and 1e-7, take over 1000 block sweeps here).
  refine_step_m: 0.005
  refine_relative_decrease: 1.0e-5

loop:
  startup_wait_s: 120     # the front ends finish at different times; wait for the neighbours
  team_matching_quiet_s: 3
  team_matching_timeout_s: 60
