# Front end of a stereo REU: colour SHOT descriptors (1344 floats each), so
# fewer keypoints per keyframe keep its landmark summaries near 270 kB (no lidar robot
# can use them: descriptor kinds do not match across sensors).
keyframe_period_s: 1.0
# Wheel odometry drifts by a scale error and a heading bias that hold for the
# whole drive, which one independent noise per 1 m edge over-trusts over the
# tens of metres between detections. 5 %/m (2.5 times the per-edge error)
# brought every robot of lunar_team seed 11 under 25 % of odometry's ATE
# (3 %/m: 25.8 % for reu1; 8 %/m: detections' noise leaks in; BENCHMARKS,
# Team run).
odometry_translation_sigma_per_m: 0.05
# Each 1 s increment also measured by registering the vertex's scan to the
# scans of the last 3 m (src/mapping/scan_odometry.h), which does not share
# the wheels' heading drift. information_scale 0.1 keeps the fused
# increments consistent with their errors on lunar_team (mean NEES 3.4 lidar,
# 5.4 stereo; 0.3 gives 17 and 14); BENCHMARKS, Team run, for its effect.
scan_odometry: {enabled: true, map_length_m: 3.0, information_scale: 0.1}
submap_spacing_m: 5.0
submap_length_m: 10.0
loop_closures: true
loop_min_path_m: 20.0
detections: true
team_matching: true
team_gate_m: 0.3   # as configs/mapping/lidar.yaml
team_gate_rad: 0.05
matching:
  preprocess: {max_range_m: 30, voxel_size_m: 0.3, normal_radius_m: 0.75}
  keypoints: {max_keypoints: 50}
  correspondences: {window_radius_m: 30, prior_radius_m: 6}
  constraint: {min_overlap: 0.15, min_icp_inliers: 50, max_fitness_rmse_m: 0.2}
