#include "peers/ros2/stamp_order.h"

#include <fmt/format.h>

namespace cmap::peers::ros2 {

Status StampOrder::Accept(const std::string& topic, double stamp_s) {
  const auto [it, first] = last_stamp_s_.try_emplace(topic, stamp_s);
  if (first) return Status::Ok();
  if (!(stamp_s > it->second)) {
    return InvalidArgument(
        fmt::format("stamp_backwards: {} stamped {:.9f} after {:.9f}", topic, stamp_s, it->second));
  }
  it->second = stamp_s;
  return Status::Ok();
}

}  // namespace cmap::peers::ros2
