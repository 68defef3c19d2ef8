#include "simulation/recording.h"

#include <gtest/gtest.h>

namespace cmap::sim {
namespace {

// The defaults plan today's idealised recording: odometry at each scan, clocks from 0.
TEST(PlanRecording, DefaultsAreTheIdealisedRecording) {
  const RobotRecording r = PlanRecording(RecordingOptions{}, "a", 10.0, 3.0);
  EXPECT_EQ(r.num_scans, 31);
  EXPECT_EQ(r.odometry_rate_hz, 10.0);
  EXPECT_EQ(r.first_odometry, 0);
  EXPECT_EQ(r.last_odometry, 30);
  Rng rng(1);
  const std::vector<double> stamps = ScanStamps(r, rng);
  ASSERT_EQ(stamps.size(), 31u);
  for (int k = 0; k < 31; ++k) EXPECT_EQ(stamps[k], k / 10.0) << k;  // bit for bit
}

// Odometry and ground truth reach jitter + |offset| beyond the scans at both ends, so
// every scan stamp can be read on either.
TEST(PlanRecording, OdometryCoversEveryScanStampOnEitherClock) {
  RecordingOptions o;
  o.odometry_rate_hz = 50;
  o.scan_stamp_jitter_s = 0.004;
  o.start_epoch_s = 1e9;
  o.robot_start_s = {{"a", 6.5}};
  o.clock_offsets_s = {{"a", -0.03}};
  const RobotRecording r = PlanRecording(o, "a", 10.0, 3.0);
  EXPECT_EQ(r.start_s, 6.5);
  EXPECT_EQ(r.offset_s, -0.03);
  EXPECT_EQ(r.first_odometry, -2);  // 0.034 s at 50 Hz
  EXPECT_EQ(r.last_odometry, 152);
  Rng rng(7);
  const std::vector<double> stamps = ScanStamps(r, rng);
  for (int k = 0; k < r.num_scans; ++k) {
    const double nominal = 1e9 + 6.5 + k / 10.0 - 0.03;
    EXPECT_LE(std::abs(stamps[k] - nominal), 0.004 + 1e-6) << k;
    if (k > 0) EXPECT_GT(stamps[k], stamps[k - 1]);
  }
  EXPECT_LE(r.RobotStamp(r.TeamTime(r.first_odometry / 50.0)), stamps.front());
  EXPECT_GE(r.RobotStamp(r.TeamTime(r.last_odometry / 50.0)), stamps.back());
  EXPECT_LE(r.TrueStamp(r.TeamTime(r.first_odometry / 50.0)), stamps.front());
  EXPECT_GE(r.TrueStamp(r.TeamTime(r.last_odometry / 50.0)), stamps.back());
}

TEST(RecordingOptions, RefusesValuesOutOfRangeNamingTheKey) {
  auto refused = [](RecordingOptions o, const std::string& key) {
    std::string error;
    EXPECT_FALSE(o.IsValid(&error)) << key;
    EXPECT_NE(error.find(key), std::string::npos) << error;
  };
  RecordingOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.odometry_rate_hz = -1;
  refused(o, "recording.odometry_rate_hz");
  o = {};
  o.scan_stamp_jitter_s = -0.001;
  refused(o, "recording.scan_stamp_jitter_s");
  o = {};
  o.start_epoch_s = -5;
  refused(o, "recording.start_epoch_s");
  o = {};
  o.robot_start_s = {{"b", -1}};
  refused(o, "recording.robot_start_s.b");
  o = {};
  o.clock_offsets_s = {{"b", 100}};
  refused(o, "recording.clock_offsets_s.b");
}

}  // namespace
}  // namespace cmap::sim
