// ImportRosbag: one pass over the bag's messages of the chosen topics in recording order,
// scans written as they come so a long bag never sits in memory, then the robot's metadata
// appended to the dataset. rosbag reports damage by throwing; every exception stops here.
#include "io/rosbag_import.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "io/dataset.h"
#include "io/rosbag_convert.h"

namespace fs = std::filesystem;

namespace cmap {
namespace {

using rosbag_import::StaticTransforms;

constexpr const char* kPointCloud2 = "sensor_msgs/PointCloud2";
constexpr const char* kOdometry = "nav_msgs/Odometry";
constexpr const char* kPoseStamped = "geometry_msgs/PoseStamped";
constexpr const char* kPoseWithCovariance = "geometry_msgs/PoseWithCovarianceStamped";
constexpr const char* kTfMessage = "tf2_msgs/TFMessage";

// ---- the dataset the robot joins --------------------------------------------------------

struct Target {
  Dataset dataset;
  bool created_dataset = false;
  bool created_dir = false;  // dataset_dir itself did not exist
  std::string robot_dir;
  int robot_id = 1;
};

Status CheckRobotIsNew(const Dataset& dataset, const RosbagImportOptions& options, const std::string& dir) {
  for (const RobotDataset& r : dataset.robots) {
    if (r.name == options.robot_name || (options.robot_id && r.id == *options.robot_id)) {
      return FailedPrecondition(fmt::format("dataset '{}' already has robot '{}' (id {}); choose another "
                                            "--robot name and --id", dir, r.name, r.id));
    }
  }
  return Status::Ok();
}

StatusOr<Target> PrepareTarget(const std::string& dir, const std::string& bag_path,
                               const RosbagImportOptions& options) {
  Target target;
  std::error_code ec;
  if (fs::exists(fs::path(dir) / "dataset.yaml", ec)) {
    auto dataset = ReadDataset(dir);
    if (!dataset.ok()) return dataset.status();
    target.dataset = std::move(*dataset);
  } else if (fs::exists(dir, ec) && !fs::is_empty(dir, ec)) {
    return FailedPrecondition(fmt::format("'{}' is neither empty nor a dataset (no dataset.yaml)", dir));
  } else {
    target.created_dataset = true;
    target.created_dir = !fs::exists(dir, ec);
    target.dataset.name = fs::path(dir).lexically_normal().filename().string();
    if (target.dataset.name.empty()) target.dataset.name = fs::path(dir).parent_path().filename().string();
    target.dataset.scenario = "ROS 1 bag " + bag_path;
  }
  CMAP_RETURN_IF_ERROR(CheckRobotIsNew(target.dataset, options, dir));
  int max_id = 0;
  for (const RobotDataset& r : target.dataset.robots) max_id = std::max(max_id, r.id);
  target.robot_id = options.robot_id.value_or(max_id + 1);
  target.robot_dir = (fs::path(dir) / options.robot_name).string();
  if (fs::exists(target.robot_dir, ec)) {
    return FailedPrecondition(fmt::format("'{}' is already there but not a robot of the dataset; "
                                          "remove it or choose another --robot", target.robot_dir));
  }
  return target;
}

// Undoes what a failed import made: the robot's folder, and the dataset's when it made that.
void RemovePartialImport(const std::string& dataset_dir, const Target& target) {
  std::error_code ec;
  fs::remove_all(target.robot_dir, ec);
  if (target.created_dir) fs::remove_all(dataset_dir, ec);
}

// ---- topics -------------------------------------------------------------------------------

using TopicTypes = std::map<std::string, std::string>;

TopicTypes ReadTopicTypes(const rosbag::Bag& bag) {
  rosbag::View all(bag);
  TopicTypes types;
  for (const rosbag::ConnectionInfo* c : all.getConnections()) types[c->topic] = c->datatype;
  return types;
}

std::string ListTopics(const TopicTypes& types) {
  std::string out;
  for (const auto& [topic, type] : types) out += fmt::format("\n  {} ({})", topic, type);
  return out.empty() ? " none" : out;
}

Status CheckTopic(const TopicTypes& types, const std::string& topic, const std::string& role,
                  const std::vector<std::string>& allowed) {
  const auto it = types.find(topic);
  if (it == types.end()) {
    return InvalidArgument(fmt::format("the bag has no {} topic '{}'; its topics are:{}", role, topic,
                                       ListTopics(types)));
  }
  if (std::find(allowed.begin(), allowed.end(), it->second) == allowed.end()) {
    return InvalidArgument(fmt::format("{} topic '{}' carries {}, not {}", role, topic, it->second,
                                       fmt::join(allowed, " or ")));
  }
  return Status::Ok();
}

Status CheckTopics(const TopicTypes& types, const RosbagImportOptions& o) {
  CMAP_RETURN_IF_ERROR(CheckTopic(types, o.points_topic, "points", {kPointCloud2}));
  CMAP_RETURN_IF_ERROR(CheckTopic(types, o.odometry_topic, "odometry", {kOdometry, kPoseStamped}));
  if (!o.groundtruth_topic.empty()) {
    CMAP_RETURN_IF_ERROR(CheckTopic(types, o.groundtruth_topic, "ground-truth", {kOdometry, kPoseStamped}));
  }
  if (!o.detections_topic.empty()) {
    CMAP_RETURN_IF_ERROR(CheckTopic(types, o.detections_topic, "detections", {kPoseWithCovariance}));
  }
  return Status::Ok();
}

// ---- reading the messages -----------------------------------------------------------------

// What the pass has gathered so far.
struct Reader {
  const RosbagImportOptions& options;
  RobotDataset robot;
  StaticTransforms static_transforms;
  std::string world_frame;
  std::optional<rosbag_import::CloudLayout> first_layout;  // tells whether scans have colour
  std::map<std::string, std::pair<int, double>> last_stamp;  // topic -> (last message's index from 0, its stamp)
  RosbagImportSummary summary;
};

// Stamps of one topic must increase (`strictly`), or at least not decrease.
Status CheckStamp(Reader& reader, const std::string& topic, double stamp_s, bool strictly) {
  auto [it, first] = reader.last_stamp.try_emplace(topic, 0, stamp_s);
  if (first) return Status::Ok();
  auto& [index, previous_s] = it->second;
  if (strictly ? !(stamp_s > previous_s) : stamp_s < previous_s) {
    return InvalidArgument(fmt::format(
        "topic '{}': message {} has stamp {:.9f} s, {} message {}'s {:.9f} s (stamps must {})", topic,
        index + 2, stamp_s, strictly ? "not after" : "before", index + 1, previous_s,
        strictly ? "increase" : "not decrease"));
  }
  ++index;
  previous_s = stamp_s;
  return Status::Ok();
}

template <typename Msg>
StatusOr<boost::shared_ptr<Msg>> Instantiate(const rosbag::MessageInstance& m) {
  boost::shared_ptr<Msg> msg = m.instantiate<Msg>();
  if (!msg) {
    return InvalidArgument(fmt::format("topic '{}': a message of type {} does not read as {}", m.getTopic(),
                                       m.getDataType(), ros::message_traits::datatype<Msg>()));
  }
  return msg;
}

Status OnCloud(Reader& reader, const rosbag::MessageInstance& m) {
  auto cloud = Instantiate<sensor_msgs::PointCloud2>(m);
  if (!cloud.ok()) return cloud.status();
  const sensor_msgs::PointCloud2& msg = **cloud;
  const double stamp_s = msg.header.stamp.toSec();
  CMAP_RETURN_IF_ERROR(CheckStamp(reader, m.getTopic(), stamp_s, true));
  auto layout = rosbag_import::FindCloudLayout(msg, m.getTopic());
  if (!layout.ok()) return layout.status();
  RobotDataset& robot = reader.robot;
  if (!reader.first_layout) {
    reader.first_layout = *layout;
    robot.sensor.frame = rosbag_import::FrameName(msg.header.frame_id);
  } else if ((layout->rgb_offset >= 0) != (reader.first_layout->rgb_offset >= 0)) {
    return InvalidArgument(fmt::format("topic '{}': cloud {} {} colour but the first {}", m.getTopic(),
                                       robot.scan_paths.size(), layout->rgb_offset >= 0 ? "has" : "has no",
                                       layout->rgb_offset >= 0 ? "had none" : "had"));
  }
  const ScanCloud scan = rosbag_import::DecodeCloud(msg, *layout, &reader.summary.nonfinite_points_dropped);
  const std::string path = ScanPath(robot.directory, static_cast<int>(robot.scan_paths.size()));
  CMAP_RETURN_IF_ERROR(WriteScan(path, scan));
  robot.scan_paths.push_back(path);
  robot.scan_stamps.push_back(stamp_s);
  reader.summary.points_written += scan.xyz.cols();
  return Status::Ok();
}

// An Odometry or PoseStamped message appended to `trajectory`; `frame` and `child_frame`
// receive its frame ids the first time (child: Odometry only).
Status OnPose(Reader& reader, const rosbag::MessageInstance& m, Trajectory* trajectory,
              std::string* frame, std::string* child_frame) {
  std_msgs::Header header;
  geometry_msgs::Pose pose;
  std::string child;
  if (m.getDataType() == kOdometry) {
    auto msg = Instantiate<nav_msgs::Odometry>(m);
    if (!msg.ok()) return msg.status();
    header = (*msg)->header, pose = (*msg)->pose.pose, child = (*msg)->child_frame_id;
  } else {
    auto msg = Instantiate<geometry_msgs::PoseStamped>(m);
    if (!msg.ok()) return msg.status();
    header = (*msg)->header, pose = (*msg)->pose;
  }
  const double stamp_s = header.stamp.toSec();
  CMAP_RETURN_IF_ERROR(CheckStamp(reader, m.getTopic(), stamp_s, true));
  auto T = rosbag_import::ToPose3(pose, fmt::format("topic '{}' at {:.9f} s", m.getTopic(), stamp_s));
  if (!T.ok()) return T.status();
  if (trajectory->empty()) {
    *frame = rosbag_import::FrameName(header.frame_id);
    if (child_frame != nullptr) *child_frame = rosbag_import::FrameName(child);
  }
  trajectory->push_back({stamp_s, *T});
  return Status::Ok();
}

Status OnDetection(Reader& reader, const rosbag::MessageInstance& m) {
  auto msg = Instantiate<geometry_msgs::PoseWithCovarianceStamped>(m);
  if (!msg.ok()) return msg.status();
  const double stamp_s = (*msg)->header.stamp.toSec();
  CMAP_RETURN_IF_ERROR(CheckStamp(reader, m.getTopic(), stamp_s, false));
  auto d = rosbag_import::ToDetection(**msg, reader.robot.name,
                                      fmt::format("topic '{}' at {:.9f} s", m.getTopic(), stamp_s));
  if (!d.ok()) return d.status();
  reader.robot.detections.push_back(std::move(*d));
  return Status::Ok();
}

Status OnMessage(Reader& reader, const rosbag::MessageInstance& m) {
  const std::string& topic = m.getTopic();
  const RosbagImportOptions& o = reader.options;
  if (topic == o.points_topic) return OnCloud(reader, m);
  if (topic == o.odometry_topic) {
    return OnPose(reader, m, &reader.robot.odometry, &reader.robot.odom_frame, &reader.robot.body_frame);
  }
  if (topic == o.groundtruth_topic) {
    return OnPose(reader, m, &reader.robot.groundtruth, &reader.world_frame, nullptr);
  }
  if (topic == o.detections_topic) return OnDetection(reader, m);
  if (m.getDataType() != kTfMessage) return Status::Ok();  // a /tf_static of another type
  auto msg = Instantiate<tf2_msgs::TFMessage>(m);
  if (!msg.ok()) return msg.status();
  return rosbag_import::AddStaticTransforms(**msg, topic, &reader.static_transforms);
}

Status ReadMessages(const rosbag::Bag& bag, Reader& reader, const RosbagProgressCallback& progress) {
  const RosbagImportOptions& o = reader.options;
  std::vector<std::string> topics = {o.points_topic, o.odometry_topic, o.tf_static_topic};
  if (!o.groundtruth_topic.empty()) topics.push_back(o.groundtruth_topic);
  if (!o.detections_topic.empty()) topics.push_back(o.detections_topic);
  rosbag::View view(bag, rosbag::TopicQuery(topics));
  RosbagImportProgress p{0, view.size()};
  const uint64_t step = std::max<uint64_t>(1, uint64_t(double(p.messages_total) * o.progress_step_fraction));
  for (const rosbag::MessageInstance& m : view) {
    CMAP_RETURN_IF_ERROR(OnMessage(reader, m));
    if (++p.messages_read % step == 0 && progress) progress(p);
  }
  if (progress && p.messages_read % step != 0) progress(p);
  return Status::Ok();
}

// ---- completing the robot -----------------------------------------------------------------

Status ResolveExtrinsic(Reader& reader) {
  RobotDataset& robot = reader.robot;
  std::string body = robot.body_frame;
  if (auto T = rosbag_import::ChainToBody(reader.static_transforms, robot.sensor.frame, &body)) {
    robot.body_frame = body;
    robot.sensor.T_body_sensor = *T;
    reader.summary.T_body_sensor_source = reader.options.tf_static_topic;
    return Status::Ok();
  }
  if (!reader.options.T_body_sensor) {
    return InvalidArgument(fmt::format(
        "no T_body_sensor: '{}' has no static transforms from the cloud's frame '{}' up to the body "
        "frame '{}'; give it with --T-body-sensor \"x y z qx qy qz qw\"", reader.options.tf_static_topic,
        robot.sensor.frame, robot.body_frame.empty() ? "(unknown: odometry is PoseStamped)" : robot.body_frame));
  }
  robot.sensor.T_body_sensor = *reader.options.T_body_sensor;
  reader.summary.T_body_sensor_source = "options";
  return Status::Ok();
}

// T_world_odom when /tf_static links the odometry frame to the ground truth's world frame;
// without it evaluation takes the odometry's start from the first ground-truth pose.
void ResolveStart(Reader& reader) {
  RobotDataset& robot = reader.robot;
  if (robot.groundtruth.empty() || reader.world_frame.empty() || robot.odom_frame.empty()) return;
  std::string world = reader.world_frame;
  if (auto T = rosbag_import::ChainToBody(reader.static_transforms, robot.odom_frame, &world)) {
    robot.T_world_odom = *T;
    reader.summary.T_world_odom_source = reader.options.tf_static_topic;
  }
}

Status CompleteRobot(Reader& reader) {
  RobotDataset& robot = reader.robot;
  const RosbagImportOptions& o = reader.options;
  if (robot.scan_paths.empty()) return InvalidArgument(fmt::format("topic '{}' has no clouds", o.points_topic));
  if (robot.odometry.empty()) return InvalidArgument(fmt::format("topic '{}' has no poses", o.odometry_topic));
  CMAP_RETURN_IF_ERROR(ResolveExtrinsic(reader));
  ResolveStart(reader);
  const bool rgb = reader.first_layout->rgb_offset >= 0;
  robot.sensor.kind = rgb ? SensorKind::kStereo : SensorKind::kLidar;
  if (robot.sensor.frame.empty()) robot.sensor.frame = robot.name + (rgb ? "/camera" : "/lidar");
  if (robot.body_frame.empty()) robot.body_frame = robot.name + "/base_link";
  if (robot.odom_frame.empty()) robot.odom_frame = robot.name + "/odom";
  const std::vector<double>& t = robot.scan_stamps;
  robot.sensor.rate_hz = t.size() > 1 ? double(t.size() - 1) / (t.back() - t.front()) : 10.0;
  RosbagImportSummary& s = reader.summary;
  s.num_scans = static_cast<int>(robot.scan_paths.size());
  s.scans_have_rgb = rgb;
  s.num_odometry = static_cast<int>(robot.odometry.size());
  s.num_groundtruth = static_cast<int>(robot.groundtruth.size());
  s.num_detections = static_cast<int>(robot.detections.size());
  return Status::Ok();
}

Status CheckOptions(const RosbagImportOptions& o) {
  if (o.robot_name.empty() || o.robot_name.find('/') != std::string::npos || o.robot_name == "." ||
      o.robot_name == "..") {
    return InvalidArgument(fmt::format("robot name '{}' must be a non-empty folder name", o.robot_name));
  }
  if (o.points_topic.empty() || o.odometry_topic.empty()) {
    return InvalidArgument("the points and odometry topics are required");
  }
  const std::vector<std::string> topics = {o.points_topic, o.odometry_topic, o.groundtruth_topic,
                                           o.detections_topic, o.tf_static_topic};
  for (std::size_t i = 0; i < topics.size(); ++i)
    for (std::size_t j = i + 1; j < topics.size(); ++j)
      if (!topics[i].empty() && topics[i] == topics[j])
        return InvalidArgument(fmt::format("topic '{}' is given for two roles", topics[i]));
  if (!(o.progress_step_fraction > 0.0)) return InvalidArgument("progress_step_fraction must be > 0");
  if (o.T_body_sensor && !o.T_body_sensor->IsValid(1e-3)) {
    return InvalidArgument("T_body_sensor must be finite with a unit quaternion");
  }
  return Status::Ok();
}

// Reads the bag into `target`'s new robot (scans written on the way) and appends it.
Status Import(const std::string& bag_path, const std::string& dataset_dir, const RosbagImportOptions& options,
              const RosbagProgressCallback& progress, Target& target, RosbagImportSummary* summary) {
  rosbag::Bag bag(bag_path, rosbag::bagmode::Read);
  CMAP_RETURN_IF_ERROR(CheckTopics(ReadTopicTypes(bag), options));
  Reader reader{options, {}, {}, {}, {}, {}, {}};
  RobotDataset& robot = reader.robot;
  robot.name = options.robot_name;
  robot.id = target.robot_id;
  robot.platform = options.platform;
  robot.directory = target.robot_dir;
  std::error_code ec;
  fs::create_directories(fs::path(robot.directory) / "scans", ec);
  if (ec) return IoError(fmt::format("cannot create '{}/scans': {}", robot.directory, ec.message()));
  CMAP_RETURN_IF_ERROR(ReadMessages(bag, reader, progress));
  CMAP_RETURN_IF_ERROR(CompleteRobot(reader));
  if (target.created_dataset && !reader.world_frame.empty()) target.dataset.world_frame = reader.world_frame;
  target.dataset.robots.push_back(robot);
  CMAP_RETURN_IF_ERROR(WriteDatasetMetadata(dataset_dir, target.dataset));
  *summary = reader.summary;
  return Status::Ok();
}

}  // namespace

StatusOr<RosbagImportSummary> ImportRosbag(const std::string& bag_path, const std::string& dataset_dir,
                                           const RosbagImportOptions& options,
                                           const RosbagProgressCallback& progress) {
  CMAP_RETURN_IF_ERROR(CheckOptions(options));
  auto target = PrepareTarget(dataset_dir, bag_path, options);
  if (!target.ok()) return target.status();
  RosbagImportSummary summary;
  Status status;
  try {
    status = Import(bag_path, dataset_dir, options, progress, *target, &summary);
  } catch (const std::exception& e) {  // rosbag::BagException, ros::Exception, std::bad_alloc
    status = IoError(fmt::format("bag '{}' cannot be read (truncated or corrupt?): {}", bag_path, e.what()));
  } catch (...) {
    status = IoError(fmt::format("bag '{}' cannot be read (truncated or corrupt?)", bag_path));
  }
  if (!status.ok()) {
    RemovePartialImport(dataset_dir, *target);
    return status;
  }
  summary.robot_dir = target->robot_dir;
  summary.robot_id = target->robot_id;
  summary.created_dataset = target->created_dataset;
  return summary;
}

}  // namespace cmap
