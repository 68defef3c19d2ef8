# Front end of a lidar REU (src/mapping/robot_front_end.h); absent keys keep
# the defaults there. Submaps of 10 m: one 16-beam revolution on regolith
# holds too little structure to describe (docs/BENCHMARKS.md, Matching).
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
# Other robots' keyframes arrive as keypoints only (no cloud for ICP), which
# on regolith gives matches far worse than the team estimate, so only ones
# that agree with the estimate to within its own accuracy pass
# (docs/BENCHMARKS.md, "Scan odometry", the team gate).
team_matching: true
team_gate_m: 0.3
team_gate_rad: 0.05
matching:
  correspondences:
    window_radius_m: 30   # a few per cent of drift over a drive plus the sensor range
    prior_radius_m: 6     # guided matching: a keypoint pairs only near where odometry puts it
  # Submaps of one robot seen from rows 15 m apart overlap little, so these
  # gates accept less overlap than the defaults; the odometry gate still
  # refuses a closure that drift cannot explain.
  constraint: {min_overlap: 0.15, min_icp_inliers: 50, max_fitness_rmse_m: 0.2}
  icp: {max_correspondence_distance_m: 1.0}
# Attitude priors: roll and pitch of every keyframe from the IMU-levelled
# odometry, this standard deviation each. They keep the team estimate level,
# which the elevation map needs (docs/BENCHMARKS.md, "The team map"); 0 turns
# them off, for a recording whose tilt is not gravity-referenced.
attitude_prior_sigma_rad: 0.0035
