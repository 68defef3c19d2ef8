// StampOrder: refuses a message whose stamp is not after the last one accepted on its
// topic, as a live input must (a driver restarted with an old clock, a bag looped, two
// publishers on one topic). Plain: knows stamps and topic names, no DDS. Not thread-safe:
// one per thread that takes samples.
#pragma once

#include <map>
#include <string>

#include "common/status.h"

namespace cmap::peers::ros2 {

class StampOrder {
 public:
  // Ok, and remembers `stamp_s`, when it is later than the last stamp accepted on
  // `topic` (any stamp is first on a topic); else stamp_backwards (the reason first,
  // as conversions.h's) with both stamps, and the last accepted one stays.
  Status Accept(const std::string& topic, double stamp_s);

 private:
  std::map<std::string, double> last_stamp_s_;  // by topic
};

}  // namespace cmap::peers::ros2
