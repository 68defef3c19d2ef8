// peers/peer/peer_ros2_output: a peer's estimate as ROS 2 sees it. The map -> odom
// transform is the optimised pose composed with the recording's odometry at the newest
// vertex; and a running team of cmap-peers with `ros2: {enabled: true}` (domain 172) is
// received by a subscriber written only against ROS 2's names: each robot's Path holds its
// estimate; and the team map's two clouds (domain 221) reach such a subscriber, decoded by
// their PointCloud2 fields alone.
#include "peers/peer/peer_ros2_output.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <set>

#include "io/dataset.h"
#include "io/trajectory_interpolation.h"
#include "map/map_io.h"
#include "nav_msgsPubSubTypes.h"
#include "peer_team.h"
#include "ros2/ros2_subscriber.h"
#include "sensor_msgsPubSubTypes.h"
#include "test_paths.h"
#include "tf2_msgsPubSubTypes.h"

namespace cmap::peers {
namespace {

namespace fs = std::filesystem;

Pose3 Yawed(double yaw, const Eigen::Vector3d& t) {
  return Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())), t);
}

// A recording of robot "rov" with odometry only (11 samples, 0.1 s apart, from stamp 100).
void WriteOdometryRecording(const fs::path& dir) {
  Dataset d;
  d.name = "ros2_outputs";
  RobotDataset r;
  r.name = "rov";
  r.odom_frame = "rov/odom";
  r.body_frame = "rov/base_link";
  r.sensor.frame = "rov/lidar";
  for (int i = 0; i <= 10; ++i)
    r.odometry.push_back({100.0 + 0.1 * i, Yawed(0.05 * i, {0.2 * i, 0.0, 0.0})});
  d.robots = {r};
  ASSERT_TRUE(WriteDatasetMetadata(dir.string(), d).ok());
}

TEST(PeerRos2Output, MapToOdomComposesTheNewestVertexWithTheOdometryThere) {
  cmap::testing::ScratchDir dir("peer_ros2_output");
  WriteOdometryRecording(dir.path());
  PeerConfig config;
  config.robot_name = "rov";
  config.dataset = dir.path().string();
  config.dds.domain_id = 173;
  config.dds.loopback_only = true;
  config.ros2.enabled = true;
  auto output = PeerRos2Output::Create(config);
  ASSERT_TRUE(output.ok()) << output.status().ToString();

  RobotSubgraph problem;
  std::map<Key, Pose3> estimate;
  std::map<Key, double> stamps;
  for (int i = 0; i < 3; ++i) {
    const Key key = MakeKey(0, i);
    ASSERT_TRUE(problem.inner.AddPose(key, Pose3()).ok());
    estimate[key] = Yawed(0.3 + 0.1 * i, {5.0 + i, 2.0, 0.5});
    stamps[key] = 100.0 + 0.25 * (2 - i) + 0.05;  // newest stamp first: the path is sorted
  }
  estimate[MakeKey(1, 0)] = Pose3();  // another robot's pose: not in this robot's path
  const ros2::PeerRos2Outputs out = (*output)->Outputs(problem, estimate, stamps);
  EXPECT_EQ(out.path.frame_id, "map");
  ASSERT_EQ(out.path.poses.size(), 3u);
  EXPECT_DOUBLE_EQ(out.path.poses.front().stamp_s, 100.05);
  EXPECT_DOUBLE_EQ(out.path.poses.back().stamp_s, 100.55);
  ASSERT_TRUE(out.T_map_odom.has_value());
  EXPECT_EQ(out.T_map_odom->parent_frame, "map");
  EXPECT_EQ(out.T_map_odom->child_frame, "rov/odom");
  EXPECT_DOUBLE_EQ(out.T_map_odom->stamp_s, 100.55);
  // The vertex at 100.55 is key 0; odometry there lies halfway between samples 5 and 6.
  const Pose3 T_odom_body =
      *PoseAt(ReadDataset(dir.path().string())->robots[0].odometry, 100.55, 1.0);
  const Pose3 T_map_body = out.T_map_odom->T_parent_child * T_odom_body;
  EXPECT_LT(TranslationDistance(T_map_body, estimate[MakeKey(0, 0)]), 1e-9);
  EXPECT_LT(RotationAngle(T_map_body, estimate[MakeKey(0, 0)]), 1e-9);
}

TEST(PeerRos2Output, ARunningTeamsPathsReachARos2Subscriber) {
  SwarmScenario s;
  s.g2o_file =
      cmap::testing::SharedData("multirobot_distributed_mapper/blocks_world/4robots/fullGraph.g2o")
          .string();
  s.split_robots = 2;
  const auto data =
      PrepareTeamData(s, "", (testing::BinaryDir() / "test_peers" / "ros2_outputs_data").string());
  ASSERT_TRUE(data.ok()) << data.status().ToString();
  ros2_test::Collector<nav_msgs::msg::Path> paths[2];
  ros2_test::Collector<tf2_msgs::msg::TFMessage> tf;
  ros2_test::Ros2Subscriber ros(172);
  for (int r = 0; r < 2; ++r) {
    ros.Read<nav_msgs::msg::PathPubSubType>("rt/robot" + std::to_string(r) + "/path",
                                            "nav_msgs::msg::dds_::Path_", false, &paths[r]);
  }
  ros.Read<tf2_msgs::msg::TFMessagePubSubType>("rt/tf", "tf2_msgs::msg::dds_::TFMessage_", false,
                                               &tf);
  testing::PeerTeam team("ros2_outputs", 172, *data,
                         "ros2: {enabled: true, publish_period_s: 0.1}\n");
  team.StartAll();
  ASSERT_TRUE(testing::WaitFor([&] { return team.Converged({0, 1}); }, 30.0));
  for (int r = 0; r < 2; ++r) {
    SCOPED_TRACE("robot " + std::to_string(r));
    const auto estimate = ReadTum(team.OutDir(r) + "/estimate.tum");
    ASSERT_TRUE(estimate.ok()) << estimate.status().ToString();
    // A path published after the estimate file: the newest, once a period has passed.
    ASSERT_TRUE(testing::WaitFor([&] { return paths[r].samples().size() >= 2; }, 5.0));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    const nav_msgs::msg::Path path = paths[r].samples().back();
    EXPECT_EQ(path.header().frame_id(), "map");
    ASSERT_EQ(path.poses().size(), estimate->size());
    for (std::size_t i = 0; i < estimate->size(); ++i) {
      const auto& p = path.poses()[i].pose().position();
      EXPECT_NEAR(path.poses()[i].header().stamp().sec(), (*estimate)[i].stamp_s, 1e-9);
      EXPECT_NEAR(p.x(), (*estimate)[i].T_world_body.translation.x(), 1e-6);
      EXPECT_NEAR(p.y(), (*estimate)[i].T_world_body.translation.y(), 1e-6);
    }
  }
  EXPECT_TRUE(tf.samples().empty()) << "a g2o team has no odometry, so no map -> odom";
}

// Robot 1, "rov", with its ROS 2 outputs on `domain` over loopback; no data.
PeerConfig Ros2Config(int domain) {
  PeerConfig config;
  config.robot_id = 1;
  config.robot_name = "rov";
  config.ros2.enabled = true;
  config.dds.domain_id = domain;
  config.dds.loopback_only = true;
  return config;
}

// A PointCloud2's points read by its field names and offsets (x, y, z float32; rgb float32
// holding 0x00RRGGBB), as any ROS 2 client reads it: none of CMAP's conversions.
struct DecodedPoint {
  float x, y, z;
  std::uint32_t rgb;
};
std::vector<DecodedPoint> Decode(const sensor_msgs::msg::PointCloud2& cloud) {
  std::map<std::string, std::uint32_t> offset;
  for (const auto& f : cloud.fields()) {
    EXPECT_EQ(f.datatype(), 7) << f.name() << " is not FLOAT32";
    offset[f.name()] = f.offset();
  }
  EXPECT_EQ(offset.count("x") + offset.count("y") + offset.count("z") + offset.count("rgb"), 4u);
  std::vector<DecodedPoint> points;
  const auto read = [&](std::size_t i, const std::string& name, void* out) {
    std::memcpy(out, cloud.data().data() + i * cloud.point_step() + offset[name], 4);
  };
  for (std::size_t i = 0; i < std::size_t{cloud.width()} * cloud.height(); ++i) {
    DecodedPoint p{};
    read(i, "x", &p.x);
    read(i, "y", &p.y);
    read(i, "z", &p.z);
    read(i, "rgb", &p.rgb);
    points.push_back(p);
  }
  return points;
}

std::uint32_t Packed(const map::Rgb& c) { return std::uint32_t{c[0]} << 16 | std::uint32_t{c[1]} << 8 | c[2]; }

// 4 m x 4 m of voxel centroids every 0.2 m (robot 1 west of x = 2, robot 2 east) and a
// 10 x 10 elevation grid of 0.2 m cells rising 0.1 m per column.
MapSnapshot SyntheticMap() {
  MapSnapshot m;
  m.cloud.points_in_world.resize(3, 400);
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 20; ++j) {
      m.cloud.points_in_world.col(i * 20 + j) << 0.1f + 0.2f * i, 0.1f + 0.2f * j, 0.1f;
      m.cloud.majority_robot.push_back(i < 10 ? 1 : 2);
      m.cloud.point_count.push_back(5);
    }
  }
  m.elevation.cell_size_m = 0.2;
  m.elevation.height_m.resize(10, 10);
  m.elevation.variance_m2 = Eigen::MatrixXf::Constant(10, 10, 0.01f);
  m.elevation.count = Eigen::MatrixXi::Constant(10, 10, 3);
  for (int ix = 0; ix < 10; ++ix) m.elevation.height_m.row(ix).setConstant(0.1f * ix);
  m.elevation.height_m(9, 9) = std::numeric_limits<float>::quiet_NaN();  // not observed
  return m;
}

TEST(PeerRos2Output, TheTeamMapReachesARos2SubscriberAsTwoClouds) {
  ros2_test::Collector<sensor_msgs::msg::PointCloud2> cloud, elevation;
  ros2_test::Ros2Subscriber ros(221);
  ros.Read<sensor_msgs::msg::PointCloud2PubSubType>("rt/rov/map_cloud", "sensor_msgs::msg::dds_::PointCloud2_",
                                                    true, &cloud);
  ros.Read<sensor_msgs::msg::PointCloud2PubSubType>("rt/rov/elevation_cloud",
                                                    "sensor_msgs::msg::dds_::PointCloud2_", true, &elevation);
  PeerConfig config = Ros2Config(221);
  config.ros2.map_voxel_m = 0.5;
  auto out = PeerRos2Output::Create(config);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  ASSERT_TRUE((*out)->PublishMap(SyntheticMap(), 42.0).ok());
  ASSERT_TRUE(testing::WaitFor([&] { return !cloud.samples().empty() && !elevation.samples().empty(); }, 10.0));
  const sensor_msgs::msg::PointCloud2 c = cloud.samples().back();
  EXPECT_EQ(c.header().frame_id(), "map");
  EXPECT_EQ(c.header().stamp().sec(), 42);
  // Thinned to one centroid per 0.5 m cube: cells 0..7 along x and y, the first of each.
  const std::vector<DecodedPoint> points = Decode(c);
  ASSERT_EQ(points.size(), 64u);
  std::set<std::pair<int, int>> cubes;
  for (const DecodedPoint& p : points) {
    EXPECT_TRUE(cubes.insert({int(std::floor(p.x / 0.5)), int(std::floor(p.y / 0.5))}).second);
    EXPECT_FLOAT_EQ(p.z, 0.1f);
    EXPECT_EQ(p.rgb, Packed(map::RobotColour(p.x < 2.0f ? 1 : 2))) << p.x;
  }
  // Every third cell (0.5 m / 0.2 m, rounded) of the observed ones, at its height.
  const std::vector<DecodedPoint> cells = Decode(elevation.samples().back());
  EXPECT_EQ(cells.size(), 15u);  // 4 x 4, less the unobserved (9, 9)
  for (const DecodedPoint& p : cells) {
    const int ix = int(std::floor(p.x / 0.2));
    EXPECT_EQ(ix % 3, 0);
    EXPECT_NEAR(p.z, 0.1 * ix, 1e-6);
  }
}

// The team's trajectories: the newest of each other robot in the team's frame, under this
// peer's namespace, at the recording's stamps (a g2o team's at their key index); one in a
// frame of its own (no separator) is not drawn.
TEST(PeerRos2Output, OtherRobotsTrajectoriesInTheTeamFrameAreShownUnderItsNamespace) {
  ros2_test::Collector<nav_msgs::msg::Path> two, three;
  ros2_test::Ros2Subscriber ros(222);
  ros.Read<nav_msgs::msg::PathPubSubType>("rt/rov/team/robot2/path", "nav_msgs::msg::dds_::Path_", false, &two);
  ros.Read<nav_msgs::msg::PathPubSubType>("rt/rov/team/robot3/path", "nav_msgs::msg::dds_::Path_", false, &three);
  PeerConfig config = Ros2Config(222);
  config.ros2.publish_period_s = 0.05;
  auto out = PeerRos2Output::Create(config);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  const auto trajectory = [](RobotId robot, std::uint32_t publication, double x, std::uint32_t separators) {
    MapTrajectory t;
    t.robot = robot;
    t.publication = publication;
    t.num_separators = separators;
    for (std::uint64_t i = 0; i < 3; ++i) t.T_team_keyframe[MakeKey(robot, i)] = Yawed(0.0, {x + double(i), 0.0, 0.0});
    return t;
  };
  MapTrajectory recorded = trajectory(2, 2, 10.0, 1);
  for (std::uint64_t i = 0; i < 3; ++i) recorded.stamp_s[MakeKey(2, i)] = 1000.25 + 10.0 * double(i);
  (*out)->AddTeamTrajectory(recorded);
  (*out)->AddTeamTrajectory(trajectory(2, 1, 20.0, 1));  // older: ignored
  (*out)->AddTeamTrajectory(trajectory(3, 1, 30.0, 0));  // its own frame
  (*out)->AddTeamTrajectory(trajectory(1, 9, 40.0, 1));  // this robot's own: not a team path
  const RobotSubgraph none;
  double now = 0.0;
  ASSERT_TRUE(testing::WaitFor([&] {
    EXPECT_TRUE((*out)->MaybePublish(now += 1.0, none, {}, {}).ok());
    return !two.samples().empty();
  }, 10.0));
  const nav_msgs::msg::Path path = two.samples().back();
  EXPECT_EQ(path.header().frame_id(), "map");
  ASSERT_EQ(path.poses().size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(path.poses()[i].pose().position().x(), 10.0 + i);
    EXPECT_EQ(path.poses()[i].header().stamp().sec(), 1000 + 10 * i) << "the recording's stamp";
    EXPECT_EQ(path.poses()[i].header().stamp().nanosec(), 250000000u);
  }
  (*out)->AddTeamTrajectory(trajectory(2, 3, 10.0, 1));  // a g2o team's: no stamps
  ASSERT_TRUE(testing::WaitFor([&] {
    EXPECT_TRUE((*out)->MaybePublish(now += 1.0, none, {}, {}).ok());
    return !two.samples().empty() && two.samples().back().poses().size() == 3 &&
           two.samples().back().poses()[2].header().stamp().sec() == 2;
  }, 10.0)) << "stamped by key index";
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_TRUE(three.samples().empty()) << "robot 3 has no separator: no place in the team's frame";
}

}  // namespace
}  // namespace cmap::peers
