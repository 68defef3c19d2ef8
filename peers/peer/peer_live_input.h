// PeerLiveInput: what `cmap-peer --live` takes in: the robot's own ROS 2 topics
// (peers/ros2/robot_subscriber.h: rt/<robot>/points, rt/<robot>/odom,
// rt/<robot>/detections, rt/tf_static), handed to its front end in live mode
// (mapping/robot_front_end.h, CreateLive) as they arrive.
//
// An intake thread takes what the subscriber received every few
// milliseconds and decides at once, with a VertexChooser of its own
// (mapping/vertex_chooser.h, the front end's step 1 on the same odometry),
// which clouds become vertices: each of those is written as a PCD file under
// `scan_dir` (the front end reads its scans from files, and the live run
// leaves the scans it used on disk); the others (between keyframes) are
// counted and dropped, but for every map_scan_stride-th, written for the
// team map's chunks. A cloud the odometry does not reach yet is held, at
// most max_clouds of them. Feed() (the peer's loop) hands the odometry, the
// chosen scans and the detections to the front end, in that order.
//
// Back-pressure: however far the front end falls behind (it processes one
// vertex per loop pass), only scans between keyframes are dropped, since the
// choice is made on arrival; the chosen ones wait as files, and the status
// says how far the graph is behind the newest data (behind_s). Clouds are
// dropped unchosen only when the intake itself falls behind the subscriber
// (more than max_clouds between two of its passes), counted as dropped.
//
// The end of the data: nothing new for end_after_s after something arrived
// ends the front end's live stream (EndLive), so team matching can follow.
//
// The peer's loop owns it; its methods are for that thread.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"
#include "geometry/pose3.h"
#include "io/dataset.h"
#include "io/trajectory_io.h"
#include "mapping/robot_front_end.h"
#include "mapping/vertex_chooser.h"

namespace cmap::peers {

namespace ros2 {
class RobotSubscriber;
struct RobotSubscriberStats;
}

struct PeerLiveOptions {
  bool enabled = false;      // cmap-peer --live
  int max_clouds = 4;        // clouds held (back-pressure bound)
  double end_after_s = 10.0;  // no new data this long after the last: the data ended
  // Before the first round, wait this long for the first vertex (a scan
  // with odometry around it); longer is an error naming the topics.
  double wait_for_data_s = 60.0;
  // Take T_body_sensor from rt/tf_static, waiting up to 2 s after the first
  // chosen scan for it (tf_static may match after the points); else the
  // dataset's calib.yaml holds.
  bool extrinsic_from_tf = true;
  // Read points and odometry best effort, to match drivers that publish with ROS 2's
  // SensorDataQoS (a reliable reader does not); reliable by default.
  bool best_effort = false;

  bool IsValid(std::string* why) const;
};

// For status.json's "live" object and the swarm table. A snapshot.
struct PeerLiveStats {
  std::int64_t clouds_received = 0;          // accepted by the subscriber
  std::int64_t clouds_used = 0;              // became vertices
  std::int64_t clouds_between_keyframes = 0; // not wanted by the front end
  std::int64_t clouds_dropped = 0;           // over max_clouds before the intake chose
  std::int64_t clouds_outside_odometry = 0;  // before the first odometry sample
  std::int64_t odometry = 0;
  std::int64_t detections = 0;
  std::int64_t rejected = 0;                 // refused messages, all reasons
  std::map<std::string, std::int64_t> rejected_by_reason;  // "points/...", "odom/...", "detections/..."
  double newest_stamp_s = 0.0;     // the newest data stamp received
  double processed_until_s = 0.0;  // the newest vertex in the graph
  double behind_s = 0.0;           // newest_stamp_s - processed_until_s (0 before any)
  bool extrinsic_from_tf = false;  // T_body_sensor came from rt/tf_static
  bool ended = false;
};

// What one Feed handed to the front end, for the team map's own chunks and
// the ROS 2 outputs' map -> odom.
struct LiveHandover {
  std::vector<StampedPose> odometry;
  // The scans for the map, in stamp order (file, stamp): the chosen ones and every
  // map_scan_stride-th between them.
  std::vector<std::pair<std::string, double>> map_scans;
  std::optional<Pose3> T_body_sensor;  // once, when taken from tf_static
};

class PeerLiveInput {
 public:
  // Subscribes to `robot`'s topics on the peer's DDS domain (`domain_id`,
  // loopback only when `loopback_only`) and starts the intake, which chooses
  // by `rule` (mapping::VertexRuleFor the front end's options); with
  // map_scan_stride > 0 it also keeps every so many scans between keyframes,
  // counted from the last chosen one, for the team map's chunks. Fails on
  // invalid options, a robot name that is no ROS namespace, an unwritable
  // scan_dir, or DDS errors.
  static StatusOr<std::unique_ptr<PeerLiveInput>> Create(const PeerLiveOptions& options, const RobotDataset& robot,
                                                         const mapping::VertexRule& rule, int map_scan_stride,
                                                         int domain_id, bool loopback_only, std::string scan_dir);
  ~PeerLiveInput();
  PeerLiveInput(const PeerLiveInput&) = delete;
  PeerLiveInput& operator=(const PeerLiveInput&) = delete;

  // Hands what the intake chose to `front_end` (see above), and ends its
  // live stream once the data stopped. Returns the intake's error writing a
  // scan file (it stops then); bad messages are counted, never errors.
  Status Feed(mapping::RobotFrontEnd* front_end, LiveHandover* handed = nullptr);
  PeerLiveStats stats() const;

 private:
  struct Intake;
  explicit PeerLiveInput(std::unique_ptr<Intake> intake);
  void ApplyExtrinsic(mapping::RobotFrontEnd* front_end, LiveHandover* handed);
  void EndData(mapping::RobotFrontEnd* front_end);
  void LogFirstRejections(const ros2::RobotSubscriberStats& sub) const;
  bool ExtrinsicDue();

  std::unique_ptr<Intake> intake_;  // its thread and what it hands over
  bool extrinsic_checked_ = false;
  double first_scan_s_ = -1.0;  // steady clock when the first chosen scan was held back
  std::vector<std::pair<std::string, double>> waiting_scans_;  // chosen, held for the extrinsic
  mutable std::set<std::string> logged_rejections_;  // topic kinds whose first refusal was logged
  std::int64_t appended_ = 0;  // scans handed to the front end
  std::int64_t not_chosen_ = 0;  // handed but not made a vertex by the front end (the choosers disagree)
  double processed_until_s_ = 0.0;
  bool ended_ = false;
};

}  // namespace cmap::peers
