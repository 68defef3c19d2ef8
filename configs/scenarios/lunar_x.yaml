# The seed paper's X crossing: two lidar REUs drive straight lines that cross near the
# reference box, see each other around the crossing, and drift ~2 % apart in odometry.
# Schema: docs/DATASET.md ("Scenario files"). Unknown keys are errors.
name: lunar_x
seed: 7
duration_s: 300

world:
  size_m: 400
  resolution_m: 0.25
  reference_box: {center_m: [0.0, 12.0], size_m: [1.0, 1.0, 1.0], yaw_deg: 30}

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
      type: waypoints
      speed_mps: 0.9
      waypoints_m: [[-100, -100], [100, 100]]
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
      type: waypoints
      speed_mps: 0.8
      waypoints_m: [[110, -90], [-90, 110]]
    odometry: {scale_error: -0.015, yaw_bias_rad_per_m: -0.0005}
    detector: {max_range_m: 20, horizontal_fov_deg: 360, vertical_fov_deg: 40}

team:
  name: lunar_x
  peers: [reu1, reu2]
