# Front end of a stereo REU: colour SHOT descriptors (1344 floats each), so
# fewer keypoints per keyframe keep its landmark summaries small (no lidar
# robot can use them: descriptor kinds do not match across sensors).
keyframe_period_s: 1.0
# Wheel odometry drifts by a scale error and a heading bias that hold for the
# whole drive, which one independent noise per 1 m edge over-trusts over the
# tens of metres between detections; the sigma is inflated to cover it, and
# not further, or the detections' noise bends the trajectories instead
# (docs/BENCHMARKS.md, "Before scan odometry", for the sweep behind it).
odometry_translation_sigma_per_m: 0.05
# Each increment is also measured by registering the vertex's scan to the
# scans of the last map_length_m (src/mapping/scan_odometry.h), which does not
# share the wheels' heading drift. information_scale was chosen by consistency
# (the fused increments' NEES near their 6 degrees of freedom), not by ATE: a
# larger scale scores better on one scenario but claims more certainty than
# the registrations have (docs/BENCHMARKS.md, "Scan odometry").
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
# Attitude priors: roll and pitch of every keyframe from the IMU-levelled
# odometry, this standard deviation each. They keep the team estimate level,
# which the elevation map needs (docs/BENCHMARKS.md, "The team map"); 0 turns
# them off, for a recording whose tilt is not gravity-referenced.
attitude_prior_sigma_rad: 0.0035
