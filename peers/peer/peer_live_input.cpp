#include "peers/peer/peer_live_input.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <deque>
#include <filesystem>
#include <iterator>
#include <limits>
#include <mutex>
#include <thread>

#include "common/clock.h"
#include "peers/ros2/robot_subscriber.h"

namespace cmap::peers {

// The intake thread and what it hands to Feed. Everything below `mutex`
// is shared; the chooser and the held clouds are the thread's alone.
struct PeerLiveInput::Intake {
  PeerLiveOptions options;
  std::string robot_name;
  std::string scan_dir;
  std::unique_ptr<ros2::RobotSubscriber> subscriber;
  mapping::VertexChooser chooser;
  std::deque<ros2::StampedCloud> held;  // the odometry does not reach them yet
  int next_scan_file = 0;
  int map_scan_stride = 0;  // > 0: also keep every so many scans between keyframes, for the map
  int since_chosen = 0;     // scans judged since the last chosen one
  std::thread thread;
  std::atomic<bool> stop{false};

  mutable std::mutex mutex;
  std::vector<StampedPose> odometry_out;
  std::vector<std::pair<std::string, double>> scans_out;  // chosen: file, stamp
  std::vector<std::pair<std::string, double>> map_scans_out;  // kept for the map only
  std::vector<RobotDetection> detections_out;
  Status error;              // a scan file that could not be written; the intake stops
  double last_data_s = -1.0;  // steady clock when something last arrived
  PeerLiveStats stats;

  Intake(const PeerLiveOptions& o, std::string name, std::string dir, std::unique_ptr<ros2::RobotSubscriber> sub,
         const mapping::VertexRule& rule)
      : options(o), robot_name(std::move(name)), scan_dir(std::move(dir)), subscriber(std::move(sub)), chooser(rule) {}

  void Run() {
    while (!stop && error.ok()) {
      if (!Pass()) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  bool Pass();
  void TakeOdometry(std::vector<StampedPose>* out);
  Status ChooseClouds(std::vector<std::pair<std::string, double>>* chosen,
                      std::vector<std::pair<std::string, double>>* for_map, std::int64_t* taken);
  Status Keep(const ros2::StampedCloud& c, std::vector<std::pair<std::string, double>>* into);
};

// One pass: whatever arrived, chosen and queued for Feed. False when
// nothing did.
bool PeerLiveInput::Intake::Pass() {
  std::vector<StampedPose> odometry;
  TakeOdometry(&odometry);
  std::vector<std::pair<std::string, double>> chosen, for_map;
  std::int64_t taken = 0;
  Status written = ChooseClouds(&chosen, &for_map, &taken);
  std::vector<RobotDetection> detections;
  for (const ros2::DetectionSample& d : subscriber->TakeDetections()) {
    detections.push_back({d.stamp_s, robot_name, d.target, d.T_observer_target, d.covariance});
  }
  const bool arrived = !odometry.empty() || taken > 0 || !detections.empty();
  std::lock_guard lock(mutex);
  odometry_out.insert(odometry_out.end(), odometry.begin(), odometry.end());
  scans_out.insert(scans_out.end(), chosen.begin(), chosen.end());
  map_scans_out.insert(map_scans_out.end(), for_map.begin(), for_map.end());
  detections_out.insert(detections_out.end(), detections.begin(), detections.end());
  stats.odometry += static_cast<std::int64_t>(odometry.size());
  stats.detections += static_cast<std::int64_t>(detections.size());
  if (!written.ok()) error = written;
  if (arrived) last_data_s = SteadySeconds();
  return arrived;
}

void PeerLiveInput::Intake::TakeOdometry(std::vector<StampedPose>* out) {
  for (const ros2::OdometrySample& o : subscriber->TakeOdometry()) {
    const StampedPose sample{o.stamp_s, o.T_odom_body};
    if (Status st = chooser.AppendOdometry(sample); !st.ok()) {
      std::lock_guard lock(mutex);
      ++stats.rejected_by_reason["odom/refused"];
      continue;
    }
    out->push_back(chooser.odometry().back());  // normalised, as the front end will hold it
  }
}

// `c` written as the next scan file, and listed in `*into`.
Status PeerLiveInput::Intake::Keep(const ros2::StampedCloud& c, std::vector<std::pair<std::string, double>>* into) {
  const std::string path = ScanPath(scan_dir, next_scan_file++);
  CMAP_RETURN_IF_ERROR(WriteScan(path, c.cloud_in_sensor));
  into->push_back({path, c.stamp_s});
  return Status::Ok();
}

// New clouds join the held ones; each one the odometry reaches is chosen
// (written, queued) or dropped now, in stamp order; beyond max_clouds the
// oldest still unreachable are dropped. `*taken`: the clouds that arrived.
Status PeerLiveInput::Intake::ChooseClouds(std::vector<std::pair<std::string, double>>* chosen,
                                           std::vector<std::pair<std::string, double>>* for_map,
                                           std::int64_t* taken_out) {
  std::int64_t taken = 0, between = 0, outside = 0, dropped = 0, gaps = 0;
  for (ros2::StampedCloud& c : subscriber->TakeClouds()) {
    ++taken;
    held.push_back(std::move(c));
  }
  Status written;
  while (!held.empty() && held.front().stamp_s <= chooser.newest_odometry_stamp_s() && written.ok()) {
    const ros2::StampedCloud& c = held.front();
    mapping::VertexChoice choice;
    const auto verdict = chooser.Judge(c.stamp_s, &choice);
    if (!verdict.ok()) {
      ++gaps;
    } else if (*verdict == mapping::VertexChooser::Verdict::kOutsideOdometry) {
      ++outside;
    } else if (*verdict == mapping::VertexChooser::Verdict::kNotDue) {
      ++between;
      // The map's chunks want every map_scan_stride-th scan from the keyframe on.
      if (map_scan_stride > 0 && ++since_chosen % map_scan_stride == 0) written = Keep(c, for_map);
    } else {
      written = Keep(c, chosen);
      if (written.ok()) chooser.Choose(choice);
      since_chosen = 0;
    }
    held.pop_front();
  }
  for (; static_cast<int>(held.size()) > options.max_clouds; ++dropped) held.pop_front();
  std::lock_guard lock(mutex);
  stats.clouds_received += taken;
  stats.clouds_between_keyframes += between;
  stats.clouds_outside_odometry += outside;
  stats.clouds_dropped += dropped;
  if (gaps > 0) stats.rejected_by_reason["points/odometry_gap"] += gaps;
  *taken_out = taken;
  return written;
}

bool PeerLiveOptions::IsValid(std::string* why) const {
  if (max_clouds >= 1 && end_after_s > 0.0 && wait_for_data_s > 0.0) return true;
  if (why) *why = "live: max_clouds must be >= 1, end_after_s and wait_for_data_s positive";
  return false;
}

StatusOr<std::unique_ptr<PeerLiveInput>> PeerLiveInput::Create(const PeerLiveOptions& options,
                                                               const RobotDataset& robot,
                                                               const mapping::VertexRule& rule, int map_scan_stride,
                                                               int domain_id, bool loopback_only, std::string scan_dir) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgument(why);
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(scan_dir) / "scans", ec);
  if (ec) return IoError(fmt::format("cannot create {}: {}", scan_dir, ec.message()));
  ros2::RobotSubscriberOptions o;
  o.robot = robot.name;
  o.input.cloud_frame = robot.sensor.frame;
  o.input.odom_frame = robot.odom_frame;
  o.input.body_frame = robot.body_frame;
  o.max_clouds = options.max_clouds;
  o.best_effort_sensors = options.best_effort;
  o.dds.domain_id = domain_id;
  o.dds.loopback_only = loopback_only;
  auto subscriber = ros2::RobotSubscriber::Create(o);
  if (!subscriber.ok()) return subscriber.status();
  auto intake = std::make_unique<Intake>(options, robot.name, std::move(scan_dir), std::move(*subscriber), rule);
  intake->map_scan_stride = std::max(0, map_scan_stride);
  Intake* i = intake.get();
  intake->thread = std::thread([i] { i->Run(); });
  return std::unique_ptr<PeerLiveInput>(new PeerLiveInput(std::move(intake)));
}

PeerLiveInput::PeerLiveInput(std::unique_ptr<Intake> intake) : intake_(std::move(intake)) {}

PeerLiveInput::~PeerLiveInput() {
  intake_->stop = true;
  if (intake_->thread.joinable()) intake_->thread.join();
}

Status PeerLiveInput::Feed(mapping::RobotFrontEnd* front_end, LiveHandover* handed) {
  std::vector<StampedPose> odometry;
  std::vector<std::pair<std::string, double>> scans, map_only;
  std::vector<RobotDetection> detections;
  double last_data_s = -1.0;
  {
    std::lock_guard lock(intake_->mutex);
    CMAP_RETURN_IF_ERROR(intake_->error);
    odometry.swap(intake_->odometry_out);
    scans.swap(intake_->scans_out);
    map_only.swap(intake_->map_scans_out);
    detections.swap(intake_->detections_out);
    last_data_s = intake_->last_data_s;
  }
  for (const StampedPose& o : odometry) (void)front_end->AppendOdometry(o);  // checked by the intake's chooser
  scans.insert(scans.begin(), waiting_scans_.begin(), waiting_scans_.end());
  waiting_scans_.clear();
  if (!extrinsic_checked_ && !scans.empty() && !ExtrinsicDue()) {
    waiting_scans_ = std::move(scans);  // tf_static may match a moment after the points
    scans.clear();
  }
  if (!extrinsic_checked_ && !scans.empty()) ApplyExtrinsic(front_end, handed);
  for (const auto& [path, stamp] : scans) {
    const StatusOr<bool> vertex = front_end->AppendScan(path, stamp);
    if (!vertex.ok()) spdlog::warn("live: {}", vertex.status().message());
    ++(vertex.ok() && *vertex ? appended_ : not_chosen_);
  }
  for (const RobotDetection& d : detections) (void)front_end->AppendDetection(d);  // observer: this robot
  // The wall clock (steady) of the last arrival: Feed may run long after it.
  if (front_end->live_open() && last_data_s >= 0.0 && SteadySeconds() - last_data_s > intake_->options.end_after_s &&
      scans.empty() && waiting_scans_.empty()) {
    EndData(front_end);
  }
  processed_until_s_ = std::max(processed_until_s_, front_end->processed_until_s());
  if (handed) {
    handed->odometry = std::move(odometry);
    handed->map_scans.reserve(map_only.size() + scans.size());  // both in stamp order
    std::merge(map_only.begin(), map_only.end(), scans.begin(), scans.end(), std::back_inserter(handed->map_scans),
               [](const auto& a, const auto& b) { return a.second < b.second; });
  }
  return Status::Ok();
}

// Now or never, before the first scan is read: T_body_sensor from
// tf_static when it came and is wanted, else calib.yaml's holds.
void PeerLiveInput::ApplyExtrinsic(mapping::RobotFrontEnd* front_end, LiveHandover* handed) {
  extrinsic_checked_ = true;
  if (!intake_->options.extrinsic_from_tf) return;
  const std::optional<Pose3> T = intake_->subscriber->SensorExtrinsic();
  if (!T) {
    spdlog::warn("live: no {} -> sensor transform on rt/tf_static before the first scan; calib.yaml's holds",
                 intake_->robot_name);
    return;
  }
  if (!front_end->SetSensorExtrinsic(*T).ok()) return;
  if (handed) handed->T_body_sensor = *T;
  std::lock_guard lock(intake_->mutex);
  intake_->stats.extrinsic_from_tf = true;
}

void PeerLiveInput::EndData(mapping::RobotFrontEnd* front_end) {
  const PeerLiveStats s = stats();
  spdlog::info("live: nothing new on {}'s topics for {:.0f} s: the data ended ({} scans used, {} between "
               "keyframes, {} dropped)",
               intake_->robot_name, intake_->options.end_after_s, s.clouds_used, s.clouds_between_keyframes,
               s.clouds_dropped);
  front_end->EndLive();
  ended_ = true;
}

// Whether the first scans may go to the front end: the extrinsic came, or
// is not wanted, or did not come within kExtrinsicWait_s of the first scan.
bool PeerLiveInput::ExtrinsicDue() {
  constexpr double kExtrinsicWait_s = 2.0;
  if (!intake_->options.extrinsic_from_tf || intake_->subscriber->SensorExtrinsic()) return true;
  if (first_scan_s_ < 0.0) first_scan_s_ = SteadySeconds();
  return SteadySeconds() - first_scan_s_ > kExtrinsicWait_s;
}

// Once per topic kind: which frame or field the driver got wrong (the
// counts in the status say how often). From stats(), which the status
// writes call every status interval: not on every loop pass.
void PeerLiveInput::LogFirstRejections(const ros2::RobotSubscriberStats& sub) const {
  for (const auto& [kind, message] : sub.first_rejection) {
    if (logged_rejections_.insert(kind).second) spdlog::warn("live: {} message refused: {}", kind, message);
  }
}

PeerLiveStats PeerLiveInput::stats() const {
  PeerLiveStats s;
  {
    std::lock_guard lock(intake_->mutex);
    s = intake_->stats;
  }
  s.clouds_used = appended_;
  if (not_chosen_ > 0) s.rejected_by_reason["live/not_chosen_by_the_front_end"] += not_chosen_;
  const ros2::RobotSubscriberStats sub = intake_->subscriber->stats();
  LogFirstRejections(sub);
  s.clouds_dropped += sub.clouds_dropped;
  for (const auto& [reason, n] : sub.rejected) s.rejected_by_reason[reason] += n;
  if (sub.odometry_dropped > 0) s.rejected_by_reason["odom/dropped"] += sub.odometry_dropped;
  if (sub.detections_dropped > 0) s.rejected_by_reason["detections/dropped"] += sub.detections_dropped;
  s.rejected = 0;
  for (const auto& [reason, n] : s.rejected_by_reason) s.rejected += n;
  s.newest_stamp_s = std::max({0.0, sub.newest_odometry_stamp_s, sub.newest_cloud_stamp_s});
  s.processed_until_s = processed_until_s_;
  s.behind_s = s.processed_until_s > 0.0 ? std::max(0.0, s.newest_stamp_s - s.processed_until_s) : 0.0;
  s.ended = ended_;
  return s;
}

}  // namespace cmap::peers
