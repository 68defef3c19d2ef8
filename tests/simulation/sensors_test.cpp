#include "simulation/sensors.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cmap::sim {
namespace {

Scene Plane(float height, float albedo = 0.2f) {
  Heightfield h = Heightfield::Flat(-150, -150, 1.0f, 300, 300, albedo);
  for (auto& z : h.heights_m) z = height;
  return Scene(std::move(h), {});
}

struct Stats {
  double mean = 0, stddev = 0;
};
Stats Summarise(const std::vector<double>& v) {
  Stats s;
  for (double x : v) s.mean += x / v.size();
  for (double x : v) s.stddev += (x - s.mean) * (x - s.mean) / (v.size() - 1);
  s.stddev = std::sqrt(s.stddev);
  return s;
}

// Sensor 2 m above a plane: beam b at elevation e < 0 hits at range 2 / sin(-e); beams at or
// above the horizon see nothing. Every column of every downward beam in range returns.
TEST(LidarModel, PointCountsAndRangesMatchTheSensorModel) {
  LidarIntrinsics l;  // 16 beams, +-15 deg, 1800 columns, 100 m, 3 cm
  const LidarModel lidar(l);
  EXPECT_EQ(lidar.num_rays(), 16 * 1800);
  const Scene scene = Plane(-2.0f);
  Rng rng(1);
  const ScanCloud cloud = lidar.Scan(scene, Pose3::Identity(), rng);
  int expected_beams = 0;
  for (int b = 0; b < l.num_beams; ++b) {
    const double e = (l.vertical_min_deg + b * 2.0) * M_PI / 180.0;
    if (e < 0 && 2.0 / std::sin(-e) <= l.max_range_m - 1.0) ++expected_beams;  // -1 deg: 114 m, out
  }
  EXPECT_EQ(expected_beams, 7);
  EXPECT_EQ(cloud.xyz.cols(), expected_beams * l.columns);
  EXPECT_FALSE(cloud.has_rgb());
  std::vector<double> range_errors;
  for (int k = 0; k < cloud.xyz.cols(); ++k) {
    const Eigen::Vector3d p = cloud.xyz.col(k).cast<double>();
    const double sin_e = -p.z() / p.norm();
    range_errors.push_back(p.norm() - 2.0 / sin_e);  // noise is along the ray: direction exact
    ASSERT_LE(p.norm(), l.max_range_m);
  }
  const Stats s = Summarise(range_errors);
  EXPECT_NEAR(s.mean, 0.0, 0.002);
  EXPECT_NEAR(s.stddev, l.range_noise_stddev_m, 0.05 * l.range_noise_stddev_m);
}

TEST(LidarModel, ScanIsInTheSensorFrame) {
  const LidarModel lidar(LidarIntrinsics{});
  const Scene scene = Plane(-2.0f);
  // Rolled 90 degrees about x: the plane is now to the sensor's left (+y is up in the world).
  const Pose3 T_world_sensor(
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX())),
      Eigen::Vector3d(5, 5, 0));
  Rng rng(2);
  const ScanCloud cloud = lidar.Scan(scene, T_world_sensor, rng);
  ASSERT_GT(cloud.xyz.cols(), 1000);
  for (int k = 0; k < cloud.xyz.cols(); k += 97) {
    const Eigen::Vector3d world = T_world_sensor * cloud.xyz.col(k).cast<double>();
    EXPECT_NEAR(world.z(), -2.0, 0.2);
  }
}

// A camera looking straight down at a plane D metres below: every pixel has depth D and the
// depth noise has stddev coeff * D^2, so tripling D multiplies it by nine.
TEST(StereoModel, DepthNoiseGrowsWithTheSquareOfRange) {
  StereoIntrinsics s;
  s.depth_noise_coeff_per_m = 0.002;
  s.max_range_m = 40;
  const Eigen::Vector3d sun = Eigen::Vector3d(0.3, 0, 1).normalized();
  const StereoModel camera(s, sun, StereoModel::ExposureFor(0.2, 30));
  const Eigen::Matrix3d down = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  std::vector<double> stddev;
  for (double depth : {5.0, 15.0}) {
    const Scene scene = Plane(float(-depth), 0.2f);
    Rng rng(3);
    const ScanCloud cloud = camera.Scan(scene, Pose3(down, Eigen::Vector3d::Zero()), rng);
    ASSERT_EQ(cloud.xyz.cols(), s.width_px * s.height_px);
    ASSERT_TRUE(cloud.has_rgb());
    std::vector<double> errors;
    for (int k = 0; k < cloud.xyz.cols(); ++k) errors.push_back(cloud.xyz(2, k) - depth);
    const Stats st = Summarise(errors);
    EXPECT_NEAR(st.mean, 0.0, 4 * st.stddev / std::sqrt(double(errors.size())));
    EXPECT_NEAR(st.stddev, s.depth_noise_coeff_per_m * depth * depth,
                0.05 * s.depth_noise_coeff_per_m * depth * depth);
    stddev.push_back(st.stddev);
    // Uniform albedo and a flat plane: one colour, the exposure model's value.
    const double radiance = 0.2 * (0.1 + sun.z());
    const int red = int(std::lround(std::min(255.0, StereoModel::ExposureFor(0.2, 30) * radiance)));
    EXPECT_EQ(cloud.rgb(0, 0), red);
    EXPECT_EQ(cloud.rgb(0, cloud.xyz.cols() - 1), red);
    EXPECT_LT(cloud.rgb(2, 0), cloud.rgb(0, 0));  // regolith tint: less blue than red
  }
  EXPECT_NEAR(stddev[1] / stddev[0], 9.0, 0.9);
}

TEST(StereoModel, PointsBeyondMaxRangeAreDropped) {
  StereoIntrinsics s;
  s.max_range_m = 10;
  const StereoModel camera(s, Eigen::Vector3d::UnitZ(), 100.0f);
  const Eigen::Matrix3d down = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Scene scene = Plane(-12.0f);
  Rng rng(4);
  EXPECT_EQ(camera.Scan(scene, Pose3(down, Eigen::Vector3d::Zero()), rng).xyz.cols(), 0);
}

TEST(SensorIntrinsics, InvalidValuesAreRejected) {
  std::string error;
  LidarIntrinsics l;
  EXPECT_TRUE(IsValid(l, &error));
  l.vertical_min_deg = 20;
  EXPECT_FALSE(IsValid(l, &error));
  EXPECT_NE(error.find("vertical_min_deg"), std::string::npos);
  StereoIntrinsics s;
  EXPECT_TRUE(IsValid(s, &error));
  s.fx_px = 0;
  EXPECT_FALSE(IsValid(s, &error));
}

}  // namespace
}  // namespace cmap::sim
