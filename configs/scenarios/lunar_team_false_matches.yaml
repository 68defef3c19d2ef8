# lunar_team with false team matches: 71 plausible-looking matches between keyframes of two
# robots at least 40 m apart in the team estimate (about 20 % of the separators the team ends
# with, issue 15), which `cmap swarm` has the peers add to their own matches
# (peers/peer/false_team_matches.h), to measure how PCM keeps them out. cmap sim writes
# exactly lunar_team's recording from this file: the false matches are not in the data.
# Keep everything but the name and the outliers section in step with lunar_team.yaml.
# Schema: docs/DATASET.md ("Scenario files"). Unknown keys are errors.
name: lunar_team_false_matches
seed: 11
duration_s: 300

world:
  size_m: 400
  resolution_m: 0.25
  reference_box: {center_m: [6.0, 4.0], size_m: [1.0, 1.0, 1.0], yaw_deg: 30}
  skylight: {center_m: [75.0, 65.0], radius_m: 10.0, depth_m: 20.0}

robots:
  - name: reu1
    id: 1
    platform: SherpaTT-like
    chassis: {body_height_m: 0.6, wheelbase_m: 1.6, track_m: 1.4}
    sensor:
      kind: lidar
      rate_hz: 10
      mount: {translation_m: [0.0, 0.0, 1.2], rpy_deg: [0, 0, 0]}
    trajectory:
      type: loop
      speed_mps: 0.85
      center_m: [0.0, 0.0]
      radius_m: 40
      laps: 1.0
      start_angle_deg: -90
    odometry: {scale_error: 0.015, yaw_bias_rad_per_m: 0.0004}
    detector: {max_range_m: 20, horizontal_fov_deg: 360, vertical_fov_deg: 40}

  - name: reu2
    id: 2
    platform: Coyote-III-like
    chassis: {body_height_m: 0.3, wheelbase_m: 0.8, track_m: 0.7}
    sensor:
      kind: lidar
      rate_hz: 10
      mount: {translation_m: [0.2, 0.0, 0.5], rpy_deg: [0, 0, 0]}
    trajectory:
      type: lawnmower
      speed_mps: 0.9
      origin_m: [-45.0, -30.0]
      length_m: 80
      spacing_m: 15
      rows: 3
      heading_deg: 0
    odometry: {scale_error: -0.015, yaw_bias_rad_per_m: -0.0005}
    detector: {max_range_m: 20, horizontal_fov_deg: 360, vertical_fov_deg: 40}

  - name: reu3
    id: 3
    platform: LUVMI-X-like
    chassis: {body_height_m: 0.35, wheelbase_m: 1.0, track_m: 0.9}
    sensor:
      kind: stereo
      rate_hz: 10
      mount: {translation_m: [0.4, 0.0, 0.8], rpy_deg: [0, 20, 0]}
    trajectory:
      type: waypoints
      speed_mps: 0.8
      waypoints_m: [[0, -60], [0, 40], [-40, 40], [-40, -20], [-10, -20]]
    odometry: {scale_error: 0.018, yaw_bias_rad_per_m: 0.0004}
    detector: {max_range_m: 25, horizontal_fov_deg: 80, vertical_fov_deg: 50}

outliers:
  false_team_matches: 71
team:
  name: corobx
  peers: [reu1, reu2, reu3]

swarm:                    # cmap swarm --scenario this --data <cmap sim output>
  peer_config_dir: configs/peers
  timeout_s: 900          # front ends, three of them on 2 cores, then two rounds, with room for a loaded machine
  settle_s: 2.0
