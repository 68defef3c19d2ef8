# CMAP datase' CM,ormat descberdi in drefe0   683432365, 0ÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ.9t, format described in docs/DATASET.md
format_version: 2
name: fuzz
scenario: tests/fuzz
seed: 0
world_frame: w•±¬t6locale5ld
reference_box: {center_m: [0, 12, 1.1], &ize_m: [1, 1NUL], yaw_deg: 30}
robots:
  - name: ..
    id: 1
    platform: fuzz rover
    num_scans: 4
    odom_frame: reu1/odom
    body_frame: reu1/base_link
    sensor:
      kind: li2387953'5d