# cmap-peer for REU-3 of the lunar_team recording (cmap sim --scenario
# configs/scenarios/lunar_team.yaml): the front end builds its graph from the
# stereo recording, then it optimises with the team over DDS.
robot:
  id: 3
  name: reu3             # the robot's name in the recording's dataset.yaml

data:
  front_end: configs/mapping/stereo.yaml   # dataset: given by --data

consensus:
  mode: full
  # Stages 1-2 only initialise stage 3: with unit weights, as distributed-mapper.
  # With the information matrices, odometry rotations far stiffer than
  # detections pull the chordal initialisation metres off, and stage 3 did not
  # converge from there (docs/BENCHMARKS.md, "Before scan odometry").
  weights: unit
  full_mode_initialisation_sweeps: 100
  # Stage 3 stops at 1 mm moves and 1e-6 relative decrease: coarse sweeps (the
  # default) make that cheap, and the looser 5 mm / 1e-5 stopped far from the
  # optimum (docs/BENCHMARKS.md, team run, for the gap it reaches).
  refine_step_m: 0.001
  refine_relative_decrease: 1.0e-6

loop:
  startup_wait_s: 120     # the front ends finish at different times; wait for the neighbours
  team_matching_quiet_s: 3
  team_matching_timeout_s: 60

# The team map (peers/peer/peer_map.h): every keyframe's chunk is built in the
# background from every scan_stride-th scan of its period, downsampled on
# voxel_size_m, published once; the map is written to <out>/map/ after each
# round (docs/ARCHITECTURE.md, "The team map over DDS", says why these values).
map:
  enabled: true
  voxel_size_m: 0.2
  scan_stride: 2
  elevation_cell_size_m: 0.2
