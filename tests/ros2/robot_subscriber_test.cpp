// RobotSubscriber: a robot's live ROS 2 topics into CMAP. What a RobotPublisher (and so
// `cmap replay`) writes arrives with equal content, the extrinsic included for a subscriber
// that starts after it was sent; malformed messages from a raw writer (generated types
// written directly, as a foreign driver would) are counted by reason while the good ones
// after them still arrive; the queues stay bounded by dropping the oldest. DDS domains
// 210..214 and 224, one per test (ctest runs them in parallel), loopback only.
#include "peers/ros2/robot_subscriber.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <thread>

#include "geometry_msgsPubSubTypes.h"
#include "nav_msgsPubSubTypes.h"
#include "peers/ros2/conversions.h"
#include "peers/ros2/replay.h"
#include "peers/ros2/robot_publisher.h"
#include "peers/ros2/ros2_participant.h"
#include "sensor_msgsPubSubTypes.h"
#include "test_paths.h"

namespace cmap::peers::ros2 {
namespace {

using ::testing::ElementsAre;
using ::testing::Pair;

constexpr double kTimeoutS = 20.0;

Ros2DdsOptions Loopback(int domain) { return {domain, true}; }

RobotSubscriberOptions SubscriberOptions(int domain) {
  RobotSubscriberOptions o;
  o.robot = "rov";
  o.input.cloud_frame = "rov/lidar";
  o.input.odom_frame = "rov/odom";
  o.input.body_frame = "rov/base_link";
  o.dds = Loopback(domain);
  return o;
}

// Polls `done` every 20 ms for up to kTimeoutS; its last value.
bool Eventually(const std::function<bool()>& done) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(kTimeoutS);
  while (!done() && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return done();
}

StampedCloud Cloud(double stamp_s, int points) {
  StampedCloud c;
  c.stamp_s = stamp_s;
  c.frame_id = "rov/lidar";
  c.cloud_in_sensor.xyz = Eigen::Matrix3Xf::Random(3, points) * 30.0f;
  c.cloud_in_sensor.rgb =
      (Eigen::Matrix3Xf::Random(3, points).array().abs() * 255).cast<std::uint8_t>();
  c.intensity.resize(points);
  for (int i = 0; i < points; ++i) c.intensity[i] = 0.25f * i;
  return c;
}

OdometrySample Odometry(double stamp_s) {
  return {stamp_s, "rov/odom", "rov/base_link",
          Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * stamp_s, Eigen::Vector3d::UnitZ())),
                Eigen::Vector3d(stamp_s, 0.5 * stamp_s, 0.1))};
}

DetectionSample Detection(double stamp_s, const std::string& target) {
  Matrix6d covariance = Matrix6d::Identity() * 0.01;
  covariance(0, 4) = covariance(4, 0) = 0.002;
  return {stamp_s, "rov", target,
          Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX())),
                Eigen::Vector3d(4.0, -1.0, stamp_s)),
          covariance};
}

const Pose3 kBodySensor(Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY())),
                        Eigen::Vector3d(0.3, 0.0, 1.2));

void ExpectPoseEq(const Pose3& actual, const Pose3& expected) {
  EXPECT_EQ(actual.translation, expected.translation);
  EXPECT_NEAR(actual.rotation.angularDistance(expected.rotation), 0.0, 1e-12);
}

TEST(RobotSubscriber, ReceivesEveryCloudOdometrySampleDetectionAndTheExtrinsic) {
  auto publisher = RobotPublisher::Create("rov", Loopback(210));
  ASSERT_TRUE(publisher.ok()) << publisher.status().ToString();
  // Before the subscriber exists: transient local must still bring it. Another robot's
  // transform on the shared topic is not this robot's extrinsic.
  ASSERT_TRUE((*publisher)
                  ->PublishStaticTransforms({{1.0, "other/base_link", "rov/lidar", Pose3()},
                                             {1.0, "rov/base_link", "rov/lidar", kBodySensor}})
                  .ok());
  auto subscriber = RobotSubscriber::Create(SubscriberOptions(210));
  ASSERT_TRUE(subscriber.ok()) << subscriber.status().ToString();
  RobotSubscriber& sub = **subscriber;
  ASSERT_TRUE((*publisher)->WaitForSubscribers(1, kTimeoutS));
  ASSERT_TRUE((*publisher)->WaitForDetectionSubscribers(1, kTimeoutS));
  ASSERT_TRUE(sub.WaitForPublishers(kTimeoutS));
  ASSERT_TRUE(sub.WaitForDetectionsPublisher(kTimeoutS));

  std::vector<StampedCloud> clouds;
  std::vector<OdometrySample> odometry;
  std::vector<DetectionSample> detections;
  for (int i = 0; i < 12; ++i) {
    const double t = 10.0 + 0.1 * i;
    odometry.push_back(Odometry(t));
    ASSERT_TRUE((*publisher)->PublishOdometry(odometry.back()).ok());
    if (i % 4 == 0) {
      clouds.push_back(Cloud(t, 300 + i));
      ASSERT_TRUE((*publisher)->PublishCloud(clouds.back()).ok());
    }
    if (i % 5 == 0) {
      // Two robots seen at one stamp: both kept.
      for (const char* target : {"reu1", "reu2"}) {
        detections.push_back(Detection(t, target));
        ASSERT_TRUE((*publisher)->PublishDetection(detections.back()).ok());
      }
    }
    ASSERT_TRUE((*publisher)->Flush(kTimeoutS));  // keep-last 5 writers: none overwritten
  }

  std::vector<StampedCloud> got_clouds;
  std::vector<OdometrySample> got_odometry;
  std::vector<DetectionSample> got_detections;
  const auto all_arrived = [&] {
    for (auto& c : sub.TakeClouds()) got_clouds.push_back(std::move(c));
    for (auto& o : sub.TakeOdometry()) got_odometry.push_back(o);
    for (auto& d : sub.TakeDetections()) got_detections.push_back(d);
    return got_clouds.size() == clouds.size() && got_odometry.size() == odometry.size() &&
           got_detections.size() == detections.size() && sub.SensorExtrinsic().has_value();
  };
  EXPECT_TRUE(Eventually(all_arrived));

  ASSERT_EQ(got_clouds.size(), clouds.size());
  for (std::size_t i = 0; i < clouds.size(); ++i) {
    SCOPED_TRACE("cloud " + std::to_string(i));
    EXPECT_NEAR(got_clouds[i].stamp_s, clouds[i].stamp_s, 1e-6);
    EXPECT_EQ(got_clouds[i].frame_id, "rov/lidar");
    EXPECT_EQ(got_clouds[i].cloud_in_sensor.xyz, clouds[i].cloud_in_sensor.xyz);
    EXPECT_EQ(got_clouds[i].cloud_in_sensor.rgb, clouds[i].cloud_in_sensor.rgb);
    EXPECT_EQ(got_clouds[i].intensity, clouds[i].intensity);
  }
  ASSERT_EQ(got_odometry.size(), odometry.size());
  for (std::size_t i = 0; i < odometry.size(); ++i) {
    SCOPED_TRACE("odometry " + std::to_string(i));
    EXPECT_NEAR(got_odometry[i].stamp_s, odometry[i].stamp_s, 1e-6);
    EXPECT_EQ(got_odometry[i].odom_frame, "rov/odom");
    EXPECT_EQ(got_odometry[i].body_frame, "rov/base_link");
    ExpectPoseEq(got_odometry[i].T_odom_body, odometry[i].T_odom_body);
  }
  ASSERT_EQ(got_detections.size(), detections.size());
  for (std::size_t i = 0; i < detections.size(); ++i) {
    SCOPED_TRACE("detection " + std::to_string(i));
    EXPECT_NEAR(got_detections[i].stamp_s, detections[i].stamp_s, 1e-6);
    EXPECT_EQ(got_detections[i].observer, "rov");
    EXPECT_EQ(got_detections[i].target, detections[i].target);
    ExpectPoseEq(got_detections[i].T_observer_target, detections[i].T_observer_target);
    EXPECT_EQ(got_detections[i].covariance, detections[i].covariance);
  }
  ASSERT_TRUE(sub.SensorExtrinsic().has_value());
  ExpectPoseEq(*sub.SensorExtrinsic(), kBodySensor);

  const RobotSubscriberStats stats = sub.stats();
  EXPECT_EQ(stats.clouds, 3);
  EXPECT_EQ(stats.odometry, 12);
  EXPECT_EQ(stats.detections, 6);
  EXPECT_EQ(stats.clouds_dropped + stats.odometry_dropped + stats.detections_dropped, 0);
  EXPECT_TRUE(stats.rejected.empty());
  EXPECT_NEAR(stats.newest_cloud_stamp_s, 10.8, 1e-6);
  EXPECT_NEAR(stats.newest_odometry_stamp_s, 11.1, 1e-6);
}

// Writes generated messages as they are, through nothing of RobotPublisher.
struct RawWriter {
  explicit RawWriter(int domain) {
    auto created = Ros2Participant::Create("raw", Loopback(domain));
    EXPECT_TRUE(created.ok()) << created.status().ToString();
    participant = std::move(*created);
    points = *participant->CreateWriter<sensor_msgs::msg::PointCloud2PubSubType>(PointsTopic("rov"),
                                                                                 kSensorQos);
    odom =
        *participant->CreateWriter<nav_msgs::msg::OdometryPubSubType>(OdomTopic("rov"), kSensorQos);
    detections =
        *participant->CreateWriter<geometry_msgs::msg::PoseWithCovarianceStampedPubSubType>(
            DetectionsTopic("rov"), kDetectionQos);
  }
  // Writes and waits until it is acknowledged: the writers keep only the last 5.
  template <typename Msg>
  void Write(eprosima::fastdds::dds::DataWriter* writer, Msg msg) {
    ASSERT_TRUE(writer->write(&msg));
    ASSERT_TRUE(WaitForAcknowledgments({writer}, kTimeoutS));
  }
  std::unique_ptr<Ros2Participant> participant;
  eprosima::fastdds::dds::DataWriter* points = nullptr;
  eprosima::fastdds::dds::DataWriter* odom = nullptr;
  eprosima::fastdds::dds::DataWriter* detections = nullptr;
};

TEST(RobotSubscriber, CountsEachMalformedMessageByReasonAndKeepsTheGoodOnesAfterIt) {
  auto subscriber = RobotSubscriber::Create(SubscriberOptions(211));
  ASSERT_TRUE(subscriber.ok()) << subscriber.status().ToString();
  RobotSubscriber& sub = **subscriber;
  RawWriter raw(211);
  ASSERT_TRUE(WaitForReaders({raw.points, raw.odom, raw.detections}, 1, kTimeoutS));
  ASSERT_TRUE(sub.WaitForPublishers(kTimeoutS));
  ASSERT_TRUE(sub.WaitForDetectionsPublisher(kTimeoutS));

  sensor_msgs::msg::PointCloud2 bad_cloud = ToRos2(Cloud(1.0, 50));
  bad_cloud.row_step(bad_cloud.row_step() + 4);  // the data no longer fills the rows
  raw.Write(raw.points, bad_cloud);
  raw.Write(raw.points, ToRos2(Cloud(2.0, 50)));

  nav_msgs::msg::Odometry nan_pose = ToRos2(Odometry(1.0));
  nan_pose.pose().pose().position().x(std::nan(""));
  raw.Write(raw.odom, nan_pose);
  raw.Write(raw.odom, ToRos2(Odometry(2.0)));
  raw.Write(raw.odom, ToRos2(Odometry(1.5)));  // backwards
  raw.Write(raw.odom, ToRos2(Odometry(2.0)));  // equal: backwards too
  raw.Write(raw.odom, ToRos2(Odometry(3.0)));

  geometry_msgs::msg::PoseWithCovarianceStamped indefinite = ToRos2(Detection(1.0, "reu1"));
  indefinite.pose().covariance()[7 * 2] = -0.01;  // a negative variance of z
  raw.Write(raw.detections, indefinite);
  raw.Write(raw.detections, ToRos2(Detection(2.0, "reu1")));

  EXPECT_TRUE(Eventually([&] {
    const RobotSubscriberStats s = sub.stats();
    return s.clouds == 1 && s.odometry == 2 && s.detections == 1 && s.rejected.size() == 4;
  }));
  const RobotSubscriberStats stats = sub.stats();
  EXPECT_THAT(
      stats.rejected,
      ElementsAre(Pair("detections/indefinite_covariance", 1), Pair("odom/non_finite_pose", 1),
                  Pair("odom/stamp_backwards", 2), Pair("points/data_length_mismatch", 1)));
  EXPECT_THAT(stats.first_rejection.at("odom"), ::testing::StartsWith("non_finite_pose: "));
  EXPECT_THAT(stats.first_rejection.at("points"), ::testing::HasSubstr("row_step"));
  const auto clouds = sub.TakeClouds();
  ASSERT_EQ(clouds.size(), 1u);
  EXPECT_EQ(clouds[0].stamp_s, 2.0);
  const auto odometry = sub.TakeOdometry();
  ASSERT_EQ(odometry.size(), 2u);
  EXPECT_EQ(odometry[0].stamp_s, 2.0);
  EXPECT_EQ(odometry[1].stamp_s, 3.0);
  const auto detections = sub.TakeDetections();
  ASSERT_EQ(detections.size(), 1u);
  EXPECT_EQ(detections[0].stamp_s, 2.0);
}

// A driver with ROS 2's SensorDataQoS (best effort) is heard only by a best-effort reader.
TEST(RobotSubscriber, BestEffortSensorsHearADriverPublishingBestEffort) {
  RobotSubscriberOptions reliable_options = SubscriberOptions(224), best_effort_options = SubscriberOptions(224);
  best_effort_options.best_effort_sensors = true;
  auto reliable = RobotSubscriber::Create(reliable_options);
  auto best_effort = RobotSubscriber::Create(best_effort_options);
  ASSERT_TRUE(reliable.ok() && best_effort.ok());
  auto driver = Ros2Participant::Create("sensor_data_qos", Loopback(224));
  ASSERT_TRUE(driver.ok());
  const Ros2TopicQos sensor_data{false, 5, true};
  auto odom = (*driver)->CreateWriter<nav_msgs::msg::OdometryPubSubType>(OdomTopic("rov"), sensor_data);
  ASSERT_TRUE(odom.ok());
  ASSERT_TRUE(WaitForReaders({*odom}, 1, kTimeoutS));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // a reliable reader would match by now too
  for (int i = 0; i < 20; ++i) {
    nav_msgs::msg::Odometry m = ToRos2(Odometry(1.0 + 0.1 * i));
    ASSERT_TRUE((*odom)->write(&m));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(Eventually([&] { return (*best_effort)->stats().odometry >= 15; }));  // best effort: a few may go
  EXPECT_EQ((*reliable)->stats().odometry, 0) << "a reliable reader does not match a best-effort writer";
}

TEST(RobotSubscriber, BeyondMaxCloudsTheOldestAreDroppedAndCounted) {
  RobotSubscriberOptions options = SubscriberOptions(212);
  options.max_clouds = 3;
  auto subscriber = RobotSubscriber::Create(options);
  ASSERT_TRUE(subscriber.ok()) << subscriber.status().ToString();
  auto publisher = RobotPublisher::Create("rov", Loopback(212));
  ASSERT_TRUE(publisher.ok()) << publisher.status().ToString();
  ASSERT_TRUE((*publisher)->WaitForSubscribers(1, kTimeoutS));
  ASSERT_TRUE((**subscriber).WaitForPublishers(kTimeoutS));
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE((*publisher)->PublishCloud(Cloud(100.0 + i, 20)).ok());
    ASSERT_TRUE((*publisher)->Flush(kTimeoutS));
  }
  EXPECT_TRUE(Eventually([&] { return (**subscriber).stats().clouds == 10; }));
  EXPECT_EQ((**subscriber).stats().clouds_dropped, 7);
  const auto clouds = (**subscriber).TakeClouds();
  ASSERT_EQ(clouds.size(), 3u);
  EXPECT_EQ(clouds[0].stamp_s, 107.0);
  EXPECT_EQ(clouds[2].stamp_s, 109.0);
  EXPECT_TRUE((**subscriber).TakeClouds().empty());  // each once
}

// Replay (what `cmap replay` runs) publishes the robot's detections among its other
// messages. Paced, so the detections (0.5 s into the recording) follow discovery.
TEST(RobotSubscriber, ReplayPublishesTheRecordedDetections) {
  cmap::testing::ScratchDir dir("ros2_subscriber_replay");
  Dataset dataset;
  RobotDataset& rov = dataset.robots.emplace_back();
  rov.name = "rov";
  rov.odom_frame = "rov/odom";
  rov.body_frame = "rov/base_link";
  rov.sensor.frame = "rov/lidar";
  rov.sensor.T_body_sensor = kBodySensor;
  for (int i = 0; i <= 20; ++i) {
    rov.odometry.push_back({10.0 + 0.05 * i, Odometry(0.05 * i).T_odom_body});
  }
  rov.scan_stamps = {10.2};
  rov.scan_paths = {(dir.path() / "rov/scans/000000.pcd").string()};
  std::filesystem::create_directories(dir.path() / "rov/scans");
  ASSERT_TRUE(WriteScan(rov.scan_paths[0], Cloud(0.0, 40).cloud_in_sensor).ok());
  for (const char* target : {"reu1", "reu2"}) {
    const DetectionSample d = Detection(10.5, target);
    rov.detections.push_back({d.stamp_s, d.observer, d.target, d.T_observer_target, d.covariance});
  }
  auto subscriber = RobotSubscriber::Create(SubscriberOptions(213));
  ASSERT_TRUE(subscriber.ok()) << subscriber.status().ToString();
  ReplayOptions options;
  options.robot = "rov";
  options.rate = 2.0;
  options.wait_for_subscribers_s = kTimeoutS;
  options.dds = Loopback(213);
  const StatusOr<ReplaySummary> summary = Replay(dataset, options, nullptr);
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_EQ(summary->detections, 2);
  EXPECT_EQ(summary->odometry, 21);
  EXPECT_TRUE(Eventually([&] { return (**subscriber).stats().detections == 2; }));
  const auto detections = (**subscriber).TakeDetections();
  ASSERT_EQ(detections.size(), 2u);
  EXPECT_EQ(detections[0].target, "reu1");
  EXPECT_EQ(detections[1].target, "reu2");
  EXPECT_EQ(detections[1].covariance, rov.detections[1].covariance);
  // Not every odometry sample: the replay waits for the writers' side of discovery only,
  // so the very first may go before this reader has matched.
}

TEST(RobotSubscriber, RefusesOptionsItCannotHonour) {
  RobotSubscriberOptions options = SubscriberOptions(214);
  options.robot = "rov/1";
  EXPECT_FALSE(RobotSubscriber::Create(options).ok());
  options = SubscriberOptions(214);
  options.max_odometry = 0;
  const auto refused = RobotSubscriber::Create(options);
  ASSERT_FALSE(refused.ok());
  EXPECT_THAT(refused.status().message(), ::testing::HasSubstr("max_odometry"));
  options = SubscriberOptions(233);
  EXPECT_FALSE(RobotSubscriber::Create(options).ok());
}

}  // namespace
}  // namespace cmap::peers::ros2
