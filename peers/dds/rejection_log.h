// Counts received samples that failed validation, per topic and per reason
// (the leading snake_case word of the error message, "non_finite_point: ...",
// else "invalid"), and logs the first rejection on each topic with what was wrong (a misbehaving peer
// would otherwise flood the log at its publishing rate). Not thread-safe:
// used from the thread that takes samples.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "common/status.h"

namespace cmap::peers {

class RejectionLog {
 public:
  // Counts one rejected sample on `topic`; `origin` names where it came
  // from (e.g. "robot 2") for the log line.
  void Reject(const std::string& topic, const std::string& origin, const Status& why);

  std::uint64_t count(const std::string& topic) const;
  std::uint64_t total() const { return total_; }
  const std::map<std::string, std::uint64_t>& by_topic() const { return counts_; }
  // "<topic>/<reason>" -> count, e.g. "cmap/map_chunks/non_finite_point".
  const std::map<std::string, std::uint64_t>& by_reason() const { return reasons_; }

 private:
  std::map<std::string, std::uint64_t> counts_;
  std::map<std::string, std::uint64_t> reasons_;
  std::uint64_t total_ = 0;
};

}  // namespace cmap::peers
