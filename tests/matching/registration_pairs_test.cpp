// Issue 6's accuracy protocol on the real lidar pairs of ../shared/data: 20
// seeded re-posings of the source (10-45 degrees about a random axis, 0.5-3 m)
// are each registered globally, with no pose guess, and must land within 2
// degrees and 5 cm of the published reference in at least 19 of 20.
//
// References: fast_gicp pair - small_gicp's T_target_source.txt (its README
// finds it the better of the two published matrices); car_cloud401 -> 400 -
// gT of carCloudList.csv, which maps 401 into the 400 frame.
// `cmap bench match --accuracy` runs the same protocol on all four pairs.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iostream>
#include <sstream>

#include "lidar_pair.h"
#include "matching/registration_eval.h"

namespace cmap::matching {
namespace {

// The gT row of `reading` in libpointmatcher's carCloudList.csv.
StatusOr<Pose3> CarReference(const std::string& list_path, const std::string& reading) {
  std::ifstream in(list_path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(reading, 0) != 0) continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line.substr(reading.size()));
    Eigen::Matrix4d m;
    for (int i = 0; i < 16; ++i) fields >> m(i / 4, i % 4);
    if (!fields) return InvalidArgument(list_path + ": bad row for " + reading);
    return Pose3::FromMatrix(m).Normalized();
  }
  return NotFound(reading + " not in " + list_path);
}

void ExpectNineteenOfTwenty(const PointCloud& source, const PointCloud& target,
                            const Pose3& reference, const char* name) {
  const ReposeOptions protocol;  // 20 trials, 10-45 deg, 0.5-3 m, 2 deg / 5 cm
  const StatusOr<ReposeSummary> summary =
      RunReposeTrials(source, target, reference, MatchingOptions{}, protocol);
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  for (std::size_t i = 0; i < summary->trials.size(); ++i) {
    const ReposeTrial& t = summary->trials[i];
    if (t.success) continue;
    std::cout << name << " trial " << i
              << " missed: " << MatchTerminationName(t.constraint.termination) << " "
              << t.constraint.message << ", error " << t.rotation_error_deg << " deg "
              << t.translation_error_m << " m\n";
  }
  std::cout << name << ": " << summary->successes << "/" << protocol.trials << " recovered, median "
            << summary->median_rotation_error_deg << " deg, " << summary->median_translation_error_m
            << " m\n";
  EXPECT_GE(summary->successes, 19) << name;
}

TEST(RegistrationPairs, FastGicpOutdoorLidarPair) {
  const testing::LidarPair* pair = testing::GetLidarPair();
  ASSERT_NE(pair, nullptr);
  ExpectNineteenOfTwenty(pair->source, pair->target, pair->T_target_source, "fast_gicp");
}

TEST(RegistrationPairs, LibpointmatcherCarPair) {
  const auto dir = cmap::testing::SharedData("pointclouds_libpointmatcher");
  const StatusOr<PointCloud> source = ReadPointCloud((dir / "car_cloud401.csv").string());
  const StatusOr<PointCloud> target = ReadPointCloud((dir / "car_cloud400.csv").string());
  const StatusOr<Pose3> reference =
      CarReference((dir / "carCloudList.csv").string(), "car_cloud401.csv");
  ASSERT_TRUE(source.ok() && target.ok())
      << source.status().ToString() << target.status().ToString();
  ASSERT_TRUE(reference.ok()) << reference.status().ToString();
  ExpectNineteenOfTwenty(*source, *target, *reference, "car_cloud401->400");
}

}  // namespace
}  // namespace cmap::matching
