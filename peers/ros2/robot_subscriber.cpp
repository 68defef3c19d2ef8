#include "peers/ros2/robot_subscriber.h"

#include <fmt/format.h>

#include <deque>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <functional>
#include <mutex>
#include <utility>

#include "geometry_msgsPubSubTypes.h"
#include "nav_msgsPubSubTypes.h"
#include "peers/ros2/conversions.h"
#include "peers/ros2/ros2_participant.h"
#include "peers/ros2/stamp_order.h"
#include "sensor_msgsPubSubTypes.h"
#include "tf2_msgsPubSubTypes.h"

namespace cmap::peers::ros2 {
namespace {

namespace dds = eprosima::fastdds::dds;

// Reader depths. The listener takes each sample as it arrives, so these only cover a
// listener busy with a large cloud; the bounds of the options decide what is kept.
// tf_static as tf2's static listener: every robot's extrinsic shares the topic.
constexpr Ros2TopicQos kPointsReaderQos{false, 20};
constexpr Ros2TopicQos kOdomReaderQos{false, 100};
constexpr Ros2TopicQos kDetectionsReaderQos{false, 100};
constexpr Ros2TopicQos kTfStaticReaderQos{true, 100};

// Hands every valid sample of its reader to `handle`, on Fast DDS's thread.
template <typename Msg>
class TakeEach : public dds::DataReaderListener {
 public:
  explicit TakeEach(std::function<void(const Msg&)> handle) : handle_(std::move(handle)) {}
  void on_data_available(dds::DataReader* reader) override {
    Msg msg;
    dds::SampleInfo info;
    while (reader->take_next_sample(&msg, &info) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) handle_(msg);
    }
  }

 private:
  std::function<void(const Msg&)> handle_;
};

// Appends `value`, dropping the oldest beyond `bound`; the number dropped (0 or 1).
template <typename T>
std::int64_t PushBounded(T value, int bound, std::deque<T>* queue) {
  queue->push_back(std::move(value));
  if (static_cast<int>(queue->size()) <= bound) return 0;
  queue->pop_front();
  return 1;
}

template <typename T>
std::vector<T> TakeAll(std::deque<T>* queue) {
  std::vector<T> out(std::make_move_iterator(queue->begin()),
                     std::make_move_iterator(queue->end()));
  queue->clear();
  return out;
}

// What the listeners hand over to Take*.
struct Inbox {
  std::deque<StampedCloud> clouds;
  std::deque<OdometrySample> odometry;
  std::deque<DetectionSample> detections;
  std::optional<Pose3> T_body_sensor;
  StampOrder order;  // by kind; detections by "detections/<target>"
  RobotSubscriberStats stats;
};

}  // namespace

Status RobotSubscriberOptions::Validate() const {
  CMAP_RETURN_IF_ERROR(CheckRobotNamespace(robot));
  for (const auto& [name, bound] : {std::pair<const char*, int>{"max_clouds", max_clouds},
                                    {"max_odometry", max_odometry},
                                    {"max_detections", max_detections}}) {
    if (bound < 1) return InvalidArgument(fmt::format("{} is {}, must be >= 1", name, bound));
  }
  return Status::Ok();
}

struct RobotSubscriber::Impl {
  explicit Impl(const RobotSubscriberOptions& o) : options(o) {}

  // Each on Fast DDS's thread: converts and checks without the lock, then files the
  // result under it.
  void OnCloud(const sensor_msgs::msg::PointCloud2& msg);
  void OnOdometry(const nav_msgs::msg::Odometry& msg);
  void OnDetection(const geometry_msgs::msg::PoseWithCovarianceStamped& msg);
  void OnTfStatic(const tf2_msgs::msg::TFMessage& msg);
  // Counts a refused message; inbox_mutex held.
  void Reject(const char* kind, const Status& why) {
    ++inbox.stats.rejected[std::string(kind) + "/" + RefusalReason(why.message())];
    inbox.stats.first_rejection.try_emplace(kind, why.message());
  }
  Status Open();

  const RobotSubscriberOptions options;
  mutable std::mutex inbox_mutex;  // guards inbox
  Inbox inbox;
  TakeEach<sensor_msgs::msg::PointCloud2> points_listener{[this](const auto& m) { OnCloud(m); }};
  TakeEach<nav_msgs::msg::Odometry> odom_listener{[this](const auto& m) { OnOdometry(m); }};
  TakeEach<geometry_msgs::msg::PoseWithCovarianceStamped> detections_listener{
      [this](const auto& m) { OnDetection(m); }};
  TakeEach<tf2_msgs::msg::TFMessage> tf_static_listener{[this](const auto& m) { OnTfStatic(m); }};
  // Last: destroyed first, which stops the listeners before what they use goes.
  std::unique_ptr<Ros2Participant> participant;
  dds::DataReader* points = nullptr;
  dds::DataReader* odom = nullptr;
  dds::DataReader* detections = nullptr;
};

void RobotSubscriber::Impl::OnCloud(const sensor_msgs::msg::PointCloud2& msg) {
  StatusOr<StampedCloud> cloud = FromRos2(msg, options.input);
  std::lock_guard<std::mutex> lock(inbox_mutex);
  if (!cloud.ok()) return Reject("points", cloud.status());
  if (Status order = inbox.order.Accept("points", cloud->stamp_s); !order.ok()) {
    return Reject("points", order);
  }
  RobotSubscriberStats& stats = inbox.stats;
  ++stats.clouds;
  stats.non_finite_points += cloud->non_finite_dropped;
  stats.newest_cloud_stamp_s = cloud->stamp_s;
  stats.clouds_dropped += PushBounded(std::move(*cloud), options.max_clouds, &inbox.clouds);
}

void RobotSubscriber::Impl::OnOdometry(const nav_msgs::msg::Odometry& msg) {
  StatusOr<OdometrySample> sample = FromRos2(msg, options.input);
  std::lock_guard<std::mutex> lock(inbox_mutex);
  if (!sample.ok()) return Reject("odom", sample.status());
  if (Status order = inbox.order.Accept("odom", sample->stamp_s); !order.ok()) {
    return Reject("odom", order);
  }
  RobotSubscriberStats& stats = inbox.stats;
  ++stats.odometry;
  stats.newest_odometry_stamp_s = sample->stamp_s;
  stats.odometry_dropped += PushBounded(std::move(*sample), options.max_odometry, &inbox.odometry);
}

void RobotSubscriber::Impl::OnDetection(const geometry_msgs::msg::PoseWithCovarianceStamped& msg) {
  StatusOr<DetectionSample> sample = FromRos2(msg, options.robot, options.input);
  std::lock_guard<std::mutex> lock(inbox_mutex);
  if (!sample.ok()) return Reject("detections", sample.status());
  if (Status order = inbox.order.Accept("detections/" + sample->target, sample->stamp_s);
      !order.ok()) {
    return Reject("detections", order);
  }
  ++inbox.stats.detections;
  inbox.stats.detections_dropped +=
      PushBounded(std::move(*sample), options.max_detections, &inbox.detections);
}

void RobotSubscriber::Impl::OnTfStatic(const tf2_msgs::msg::TFMessage& msg) {
  const Ros2InputOptions& input = options.input;
  if (input.body_frame.empty() || input.cloud_frame.empty()) return;
  for (const geometry_msgs::msg::TransformStamped& t : msg.transforms()) {
    if (t.header().frame_id() != input.body_frame || t.child_frame_id() != input.cloud_frame) {
      continue;
    }
    const StatusOr<FrameTransform> transform = FromRos2(t, input);
    std::lock_guard<std::mutex> lock(inbox_mutex);
    if (!transform.ok()) {
      Reject("tf_static", transform.status());
      continue;
    }
    inbox.T_body_sensor = transform->T_parent_child;
  }
}

Status RobotSubscriber::Impl::Open() {
  auto created = Ros2Participant::Create("cmap-live/" + options.robot, options.dds);
  if (!created.ok()) return created.status();
  participant = std::move(*created);
  const std::string& robot = options.robot;
  Ros2TopicQos points_qos = kPointsReaderQos, odom_qos = kOdomReaderQos;
  points_qos.best_effort = odom_qos.best_effort = options.best_effort_sensors;
  auto p = participant->CreateReader<sensor_msgs::msg::PointCloud2PubSubType>(PointsTopic(robot), points_qos,
                                                                             &points_listener);
  auto o = participant->CreateReader<nav_msgs::msg::OdometryPubSubType>(OdomTopic(robot), odom_qos, &odom_listener);
  auto d = participant->CreateReader<geometry_msgs::msg::PoseWithCovarianceStampedPubSubType>(
      DetectionsTopic(robot), kDetectionsReaderQos, &detections_listener);
  auto t = participant->CreateReader<tf2_msgs::msg::TFMessagePubSubType>(
      kTfStaticTopic, kTfStaticReaderQos, &tf_static_listener);
  for (const auto* r : {&p, &o, &d, &t}) {
    if (!r->ok()) return r->status();
  }
  points = *p;
  odom = *o;
  detections = *d;
  return Status::Ok();
}

RobotSubscriber::RobotSubscriber(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RobotSubscriber::~RobotSubscriber() = default;

StatusOr<std::unique_ptr<RobotSubscriber>> RobotSubscriber::Create(
    const RobotSubscriberOptions& options) {
  CMAP_RETURN_IF_ERROR(options.Validate());
  auto impl = std::make_unique<Impl>(options);
  CMAP_RETURN_IF_ERROR(impl->Open());
  return std::unique_ptr<RobotSubscriber>(new RobotSubscriber(std::move(impl)));
}

std::vector<StampedCloud> RobotSubscriber::TakeClouds() {
  std::lock_guard<std::mutex> lock(impl_->inbox_mutex);
  return TakeAll(&impl_->inbox.clouds);
}

std::vector<OdometrySample> RobotSubscriber::TakeOdometry() {
  std::lock_guard<std::mutex> lock(impl_->inbox_mutex);
  return TakeAll(&impl_->inbox.odometry);
}

std::vector<DetectionSample> RobotSubscriber::TakeDetections() {
  std::lock_guard<std::mutex> lock(impl_->inbox_mutex);
  return TakeAll(&impl_->inbox.detections);
}

std::optional<Pose3> RobotSubscriber::SensorExtrinsic() const {
  std::lock_guard<std::mutex> lock(impl_->inbox_mutex);
  return impl_->inbox.T_body_sensor;
}

RobotSubscriberStats RobotSubscriber::stats() const {
  std::lock_guard<std::mutex> lock(impl_->inbox_mutex);
  return impl_->inbox.stats;
}

bool RobotSubscriber::WaitForPublishers(double timeout_s) {
  return WaitForWriters({impl_->points, impl_->odom}, timeout_s);
}

bool RobotSubscriber::WaitForDetectionsPublisher(double timeout_s) {
  return WaitForWriters({impl_->detections}, timeout_s);
}

}  // namespace cmap::peers::ros2
