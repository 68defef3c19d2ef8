# CMAP dataset, format described in docs/DATASET.md
format_version: 2
name: fuzz
scenario: tests/fuzz
seed: 0
world_frame: world
reference_box: {center_m: [0, 12, 1.1], size_m: [1, 1, 1], yaw_deg: 30}
robots:
  - name: ..
    id: 1
    platform: fuzz rover
    num_scans: 2
    odom_frame: reu1/odom
    body_frame: reu1/base_link
    sensor:
      kind: lidar
      frame: reu1/lidar
      rate_hz: 10
      point_type: xyz
    T_world_odom: {translation_m: [-100.0, -99.9, 0.74], rotation_xyzw: [0, 0, 0.382683432365, 0.923879532511]}
