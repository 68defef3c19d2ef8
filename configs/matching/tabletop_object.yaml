# Submap matching for sparse scans of a small object (about 20 cm across, a few
# hundred points 3-5 mm apart, such as PCL's bun0/bun4 bunny scans). Keys not
# listed keep the lidar defaults of default.yaml. Lengths in metres.
preprocess:
  min_range_m: 0.0
  max_range_m: 10.0
  voxel_size_m: 0.003
  normal_radius_m: 0.012
keypoints:
  harris_radius_m: 0.01
  harris_threshold: 0.0
descriptors:
  fpfh_radius_m: 0.03
  shot_radius_m: 0.03
landmarks:
  dedup_radius_m: 0.002
  index_cell_size_m: 0.1
correspondences:
  window_radius_m: 1.0
ransac:
  inlier_threshold_m: 0.006
  min_inliers: 4
icp:
  source_voxel_size_m: 0.003
  max_correspondence_distance_m: 0.02
  final_correspondence_distance_m: 0.006
  cauchy_scale_m: 0.002
  convergence_translation_m: 1.0e-5
constraint:
  min_icp_inliers: 50
  max_fitness_rmse_m: 0.003
  min_sigma_m: 0.0001
  max_keypoint_rmse_m: 0.003
