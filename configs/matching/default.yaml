# Submap matching (src/matching): the defaults of src/matching/options.h, for a
# rover's spinning lidar. Every key is optional (absent keys keep the default);
# an unknown key is an error. Lengths in metres, angles in radians.
# tests/matching/options_yaml_test.cpp keeps this file equal to the defaults.
preprocess:
  min_range_m: 0.5
  max_range_m: 80
  voxel_size_m: 0.5
  normal_radius_m: 1
  min_normal_neighbors: 5
  min_normal_planarity: 0.05
  min_points: 30
keypoints:
  detector: harris3d
  harris_radius_m: 0.75
  harris_threshold: 0
  iss_salient_radius_m: 1.5
  iss_non_max_radius_m: 1
  iss_gamma_21: 0.975
  iss_gamma_32: 0.975
  iss_min_neighbors: 5
  max_keypoints: 800
  min_keypoints: 3
descriptors:
  fpfh_radius_m: 2.5
  shot_radius_m: 2.5
landmarks:
  dedup_radius_m: 0.5
  dedup_max_descriptor_distance: 0.15
  index_cell_size_m: 10
correspondences:
  window_radius_m: 80
  prior_radius_m: 0
  mutual_check: true
  max_descriptor_distance: 0.6
  min_correspondences: 3
ransac:
  max_iterations: 20000
  inlier_threshold_m: 0.6
  edge_length_tolerance: 0.1
  confidence: 0.9999
  min_inliers: 5
icp:
  source_voxel_size_m: 0.5
  max_correspondence_distance_m: 2
  final_correspondence_distance_m: 0.3
  cauchy_scale_m: 0.1
  max_iterations: 50
  convergence_translation_m: 0.001
  convergence_rotation_rad: 0.0001
constraint:
  min_icp_inliers: 100
  min_overlap: 0.3
  max_fitness_rmse_m: 0.15
  min_sigma_m: 0.01
  information_scale: 1
  min_eigenvalue_ratio: 1e-06
  min_keypoint_inliers: 8
  max_keypoint_rmse_m: 0.3
random_seed: 42
