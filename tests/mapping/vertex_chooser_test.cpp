#include "mapping/vertex_chooser.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace cmap::mapping {
namespace {

// A rover driving straight along x at `speed` m/s, sampled at 10 Hz from t0.
Trajectory Straight(double speed, double t0, double duration_s) {
  Trajectory odometry;
  for (int i = 0; i * 0.1 <= duration_s + 1e-9; ++i) {
    Pose3 T;
    T.translation.x() = speed * i * 0.1;
    odometry.push_back({t0 + i * 0.1, T});
  }
  return odometry;
}

// The stamps chosen among scans every 0.1 s.
std::vector<double> Chosen(VertexChooser& chooser, double t0, double t1) {
  std::vector<double> chosen;
  for (int i = 0; t0 + i * 0.1 <= t1 + 1e-9; ++i) {
    const double t = t0 + i * 0.1;
    VertexChoice c;
    auto verdict = chooser.Judge(t, &c);
    EXPECT_TRUE(verdict.ok()) << verdict.status().ToString();
    if (verdict.ok() && *verdict == VertexChooser::Verdict::kChosen) {
      chooser.Choose(c);
      chosen.push_back(c.stamp_s);
    }
  }
  return chosen;
}

TEST(VertexChooser, ChoosesByTimeWhenSlowAndByDistanceWhenFast) {
  VertexRule rule;  // 1 s, 2 m, 30 deg
  VertexChooser slow(rule, Straight(0.5, 0.0, 5.0));
  EXPECT_EQ(Chosen(slow, 0.0, 5.0), (std::vector<double>{0.0, 1.0, 2.0, 3.0, 4.0, 5.0}));
  VertexChooser fast(rule, Straight(4.5, 0.0, 2.0));  // 2 m (2.25 m) every 0.5 s
  const std::vector<double> chosen = Chosen(fast, 0.0, 2.0);
  ASSERT_EQ(chosen.size(), 5u);
  EXPECT_NEAR(chosen[1], 0.5, 1e-9);
  VertexChoice c;
  EXPECT_EQ(*fast.Judge(2.05, &c), VertexChooser::Verdict::kOutsideOdometry);
}

// What the live intake relies on: fed the same samples, two choosers choose
// the same scans, whether the odometry came at once or one sample at a time.
TEST(VertexChooser, SampleBySampleChoosesWhatTheWholeOdometryChooses) {
  Trajectory odometry = Straight(2.5, 100.0, 20.0);  // 2 m in 0.8 s
  for (std::size_t i = 0; i < odometry.size(); ++i) {  // and turning now and then
    odometry[i].T_world_body.rotation = Eigen::AngleAxisd(0.3 * std::floor(i / 3.0), Eigen::Vector3d::UnitZ());
  }
  VertexRule rule;
  VertexChooser whole(rule, odometry);
  VertexChooser growing(rule);
  std::vector<double> incremental;
  for (const StampedPose& p : odometry) {
    ASSERT_TRUE(growing.AppendOdometry(p).ok());
    VertexChoice c;
    auto verdict = growing.Judge(p.stamp_s, &c);  // a scan on each sample, judged when it is reached
    ASSERT_TRUE(verdict.ok());
    if (*verdict == VertexChooser::Verdict::kChosen) {
      growing.Choose(c);
      incremental.push_back(c.stamp_s);
    }
  }
  const std::vector<double> at_once = Chosen(whole, 100.0, 120.0);
  ASSERT_EQ(incremental.size(), at_once.size());
  for (std::size_t i = 0; i < at_once.size(); ++i) EXPECT_NEAR(incremental[i], at_once[i], 1e-9) << i;
  EXPECT_GT(incremental.size(), 25u);  // the distance and the angle rules, not only the period
}

TEST(VertexChooser, RefusesOdometryOutOfOrderOrNotFiniteAndNamesAGap) {
  VertexChooser chooser(VertexRule{});
  ASSERT_TRUE(chooser.AppendOdometry({1.0, Pose3()}).ok());
  EXPECT_FALSE(chooser.AppendOdometry({1.0, Pose3()}).ok());
  EXPECT_FALSE(chooser.AppendOdometry({0.5, Pose3()}).ok());
  Pose3 nan;
  nan.translation.y() = std::nan("");
  EXPECT_FALSE(chooser.AppendOdometry({2.0, nan}).ok());
  EXPECT_EQ(chooser.newest_odometry_stamp_s(), 1.0);
  ASSERT_TRUE(chooser.AppendOdometry({3.0, Pose3()}).ok());  // 2 s without a sample
  VertexChoice c;
  EXPECT_FALSE(chooser.Judge(2.0, &c).ok());
  EXPECT_FALSE(chooser.PathAt(3.5).ok());
}

}  // namespace
}  // namespace cmap::mapping
