// The message samples of tests/ros2/wire_test.cpp: one per type of idl/ros2, every field
// holding a value no other field of it holds (so two swapped or misplaced fields never read
// back equal), as CMAP's generated code serialises it and as JSON with ROS 2's field names.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace cmap::ros2_test {

struct WireCase {
  std::string stem;              // "<pkg>.<Type>", e.g. "nav_msgs.Odometry"
  std::string dds_type_name;     // the PubSubType's name
  nlohmann::json expected;       // every field, named as in the .msg
  std::vector<char> cmap_bytes;  // serialised with its encapsulation header
  // CMAP's generated code decoding `bytes` (with encapsulation), as JSON; nullopt when it
  // cannot deserialise them.
  std::function<std::optional<nlohmann::json>(const std::vector<char>& bytes)> decode;
};

// One case per struct of idl/ros2, the same every call.
const std::vector<WireCase>& AllWireCases();

}  // namespace cmap::ros2_test
