# Front end of a lidar REU (src/mapping/robot_front_end.h); absent keys keep
# the defaults there. Submaps of 10 m: one 16-beam revolution on regolith
# holds too little structure to describe (docs/BENCHMARKS.md, Matching).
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
# Other robots' keyframes arrive as keypoints only (no cloud for ICP); on
# lunar_team those matches were 2.2 m off the truth (median), so only ones
# that agree with the team estimate to within its own accuracy pass: with
# scan odometry that is 0.1-0.3 m, and 0.3 m (from 0.75) improved every
# robot on seeds 11-13 (BENCHMARKS, Team run).
team_matching: true
team_gate_m: 0.3
team_gate_rad: 0.05
matching:
  correspondences:
    window_radius_m: 30   # drift after 250 m (2 %) plus the sensor range
    prior_radius_m: 6     # guided matching: a keypoint pairs only near where odometry puts it
  # Submaps of one robot seen from rows 15 m apart overlap little; these gates
  # doubled the loop closures on lunar_team (4, all within 0.32 m of the truth),
  # and the odometry gate still refuses a closure that drift cannot explain.
  constraint: {min_overlap: 0.15, min_icp_inliers: 50, max_fitness_rmse_m: 0.2}
  icp: {max_correspondence_distance_m: 1.0}
