// What one peer accepts from each neighbour, so that a robot that floods a
// topic with valid samples costs bounded memory and time. Internal to
// peers/dds; DdsTransport asks Admit() for every valid sample.
//
// Two budgets per neighbour robot:
// - distinct instances per topic (keyframes of landmark summaries and map
//   chunks, separators, sightings, ...): a sample of a new instance beyond
//   NeighbourCapOptions::max_instances is dropped (samples of instances
//   already admitted still pass: they replace the held value);
// - bytes per second over all topics, a token bucket of
//   max_bytes_per_s with a burst of max_bytes_per_s * burst_s.
// The first hit of each cap on a (topic, robot) is logged; every hit is
// counted. Not thread-safe: the thread that takes samples owns it.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <utility>

#include "graph/key.h"

namespace cmap::peers {

struct NeighbourCapOptions {
  // Distinct instances a neighbour may have admitted on one topic. A robot
  // publishes one landmark summary and one map chunk per keyframe and one
  // separator per pair of poses: this bounds a run's keyframes.
  int max_instances = 20000;
  // Sustained bytes per second (serialised samples) from one neighbour,
  // all topics; far above a team's traffic (docs/BENCHMARKS.md), so only a
  // flood meets it.
  double max_bytes_per_s = 64e6;
  double burst_s = 4.0;

  bool IsValid(std::string* why) const;
};

class NeighbourCaps {
 public:
  using InstanceId = std::array<std::uint8_t, 16>;

  explicit NeighbourCaps(NeighbourCapOptions options) : options_(options) {}

  // True when a sample of `bytes` from `robot` on `topic`, of instance
  // `instance`, at `now_s` (a monotonic clock, seconds) fits both budgets;
  // it is then charged to them. False names the cap in `*reason`
  // ("cap_instances" or "cap_bytes_per_s").
  bool Admit(const std::string& topic, RobotId robot, const InstanceId& instance, std::uint64_t bytes,
             double now_s, std::string* reason);

  // Samples dropped by a cap, by "<topic>/robot<n>".
  const std::map<std::string, std::uint64_t>& hits() const { return hits_; }

 private:
  struct Bucket {
    double tokens = 0.0;
    double at_s = 0.0;
    bool started = false;
  };
  bool Refused(const std::string& topic, RobotId robot, const char* cap, std::string* reason);

  NeighbourCapOptions options_;
  std::map<std::pair<std::string, RobotId>, std::set<InstanceId>> instances_;
  std::map<RobotId, Bucket> buckets_;
  std::map<std::string, std::uint64_t> hits_;
};

}  // namespace cmap::peers
