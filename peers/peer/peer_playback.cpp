// Peer's playback: the online mode's recording clock and the live mode's
// topics feeding the front end, and the agent's graph growing with what the
// front end adds (peer.h says when each runs). Split from peer.cpp, which
// holds start-up, separators, membership and outputs.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <limits>
#include <thread>

#include "io/dataset.h"
#include "peers/peer/peer.h"

namespace cmap::peers {

// The robot's topics, with its frames and sensor as its front end has them
// from the dataset. A peer restarted from its state has no front end: no live
// data for it.
Status Peer::CreateLiveInput() {
  if (!front_end_) return Status::Ok();
  const RobotDataset& robot = front_end_->description();
  const int map_scan_stride = config_.map.enabled ? config_.map.scan_stride : 0;
  auto live = PeerLiveInput::Create(config_.live, robot, mapping::VertexRuleFor(config_.front_end, robot.sensor),
                                    map_scan_stride, config_.dds.domain_id, config_.dds.loopback_only,
                                    (std::filesystem::path(config_.output_dir) / "live").string());
  if (!live.ok()) return live.status();
  live_input_ = std::move(*live);
  spdlog::info("live: reading rt/{0}/points, rt/{0}/odom, rt/{0}/detections and rt/tf_static on domain {1}",
               config_.robot_name, config_.dds.domain_id);
  return Status::Ok();
}

// Live: the first vertex (a scan inside the odometry) before anything
// else, since the agent needs a graph; up to live.wait_for_data_s.
Status Peer::WaitForLiveData(const std::atomic<bool>& stop) {
  const double deadline = Now() + config_.live.wait_for_data_s;
  while (!stop && front_end_->subgraph().inner.num_poses() == 0) {
    if (Now() > deadline) {
      return FailedPrecondition(fmt::format("live: no scan with odometry around it on rt/{0}/points and rt/{0}/odom "
                                          "within {1:.0f} s", config_.robot_name, config_.live.wait_for_data_s));
    }
    FeedLiveInput();
    CMAP_RETURN_IF_ERROR(front_end_->ProcessUntil(std::numeric_limits<double>::infinity(), {}));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  state_.problem = front_end_->subgraph();
  vertex_stamps_ = front_end_->VertexStamps();
  next_epoch_s_ = front_end_->processed_until_s() + config_.loop.online_epoch_s;
  spdlog::info("live: first vertex at {:.3f} s after {:.1f} s", front_end_->processed_until_s(), Now());
  return Persist();
}

void Peer::FeedLiveInput() {
  if (!live_input_ || !front_end_->live_open()) return;
  LiveHandover handed;
  if (Status st = live_input_->Feed(front_end_.get(), &handed); !st.ok()) {
    spdlog::error("live: {}; no more scans are taken", st.message());
    front_end_->EndLive();
  }
  if (ros2_) ros2_->AddOdometry(handed.odometry);
  if (map_ && (!handed.odometry.empty() || !handed.map_scans.empty() || handed.T_body_sensor)) {
    map_->AddOwnRecording(std::move(handed.odometry), std::move(handed.map_scans), handed.T_body_sensor);
  }
}

// Whether the front end holds vertices the agent's graph lacks.
bool Peer::FrontEndAhead() const {
  return agent_ && front_end_->subgraph().inner.num_poses() > agent_->problem().inner.num_poses();
}

bool Peer::Playing() const {
  if (!front_end_) return false;
  if (live_input_) return !front_end_->done() || FrontEndAhead();  // until the last vertex is in the graph
  return config_.loop.playback_rate > 0.0 && !front_end_->done();
}

// Online mode: once the recording clock (wall time since the agent started,
// times playback_rate) passes the next epoch, the front end plays up to it
// from the agent's estimate, the agent's graph grows by what it added, and
// the new detections are published. A slow front end lags behind the clock
// rather than skipping data.
void Peer::StepPlayback() {
  if (live_input_) return StepLive();
  if (!Playing() || (Now() - playback_start_s_) * config_.loop.playback_rate < next_epoch_s_) return;
  if (!ProcessFrontEnd(next_epoch_s_)) return;
  state_.played_until_s = next_epoch_s_;
  ExtendAgent(fmt::format("played the recording to {:.0f} s", next_epoch_s_));
  next_epoch_s_ += config_.loop.online_epoch_s;
}

// Live: one vertex per loop pass, so the intake (FeedLiveInput) runs
// between vertices and the front end picks its keyframes from every scan
// even while it processes older ones; the agent's graph grows every
// online_epoch_s of data, and by the rest once the data ended. A restarted
// live peer cannot replay its topics: played_until_s stays unset.
void Peer::StepLive() {
  if (!front_end_) return;
  if (const std::optional<double> next = front_end_->NextVertexStamp()) {
    if (!ProcessFrontEnd(*next)) return;
  }
  if (!FrontEndAhead()) return;
  if (!front_end_->done() && front_end_->processed_until_s() < next_epoch_s_) return;
  ExtendAgent(fmt::format("live data to {:.3f} s", front_end_->processed_until_s()));
  next_epoch_s_ = front_end_->processed_until_s() + config_.loop.online_epoch_s;
}

// The front end up to `until_s` from the last finished round's estimate (a
// round under way holds a half-solved one: during its rotation stage, say,
// the translations are stale, and windows and gates placed from it miss
// loop closures); false (and no more playing) when it fails.
bool Peer::ProcessFrontEnd(double until_s) {
  if (Status st = front_end_->ProcessUntil(until_s, settled_estimate_); !st.ok()) {
    spdlog::error("front end at {:.3f} s of the recording: {}; playback stops", until_s, st.message());
    config_.loop.playback_rate = 0.0;
    if (live_input_) front_end_->EndLive();
    return false;
  }
  if (live_input_) vertex_stamps_ = front_end_->VertexStamps();
  return true;
}

// What the front end added since the last call (poses the agent lacks, the
// constraints and priors after those already handed over) into the agent,
// and the new sightings out.
void Peer::ExtendAgent(const std::string& what) {
  const RobotSubgraph& sub = front_end_->subgraph();
  std::map<Key, Pose3> poses;
  for (const auto& [key, pose] : sub.inner.poses()) {
    if (!agent_->problem().inner.HasPose(key)) poses[key] = pose;
  }
  // Loop closures met since the last epoch pass PCM over all the robot's
  // loop closures so far, as the first epoch's did (Peer::Run).
  const std::vector<PoseConstraint> edges = outliers_->FilterNewLoopClosures(
      sub.inner, agent_->problem().inner,
      {sub.inner.constraints().begin() + static_cast<long>(handed_constraints_), sub.inner.constraints().end()});
  const std::vector<AttitudePrior> priors(sub.inner.attitude_priors().begin() + static_cast<long>(handed_priors_),
                                          sub.inner.attitude_priors().end());
  handed_constraints_ = sub.inner.constraints().size();
  handed_priors_ = sub.inner.attitude_priors().size();
  if (Status st = agent_->Extend(poses, edges, priors); !st.ok()) {
    spdlog::error("{}: the graph not added: {}", what, st.message());
  } else {
    PublishChain();
    if (map_) map_->AddOwnKeyframes(OwnStamps(poses));
  }
  const std::size_t old_sightings = published_sightings_;
  PublishSightings();
  spdlog::info("{}: {} vertices, {} constraints and {} sightings more{}", what, poses.size(), edges.size(),
               published_sightings_ - old_sightings, front_end_->done() ? " (the end of the recording)" : "");
  dirty_ = true;
  last_persist_s_ = -1e9;
}

}  // namespace cmap::peers
