#include "graph/key.h"

#include <cassert>

namespace cmap {

std::optional<char> RobotChar(RobotId robot) {
  if (robot < 0 || robot >= kMaxRobots) return std::nullopt;
  return robot < 26 ? static_cast<char>('a' + robot) : static_cast<char>('A' + robot - 26);
}

std::optional<RobotId> RobotFromChar(char c) {
  if (c >= 'a' && c <= 'z') return c - 'a';
  if (c >= 'A' && c <= 'Z') return 26 + (c - 'A');
  return std::nullopt;
}

Key MakeKey(RobotId robot, std::uint64_t index) {
  const auto c = RobotChar(robot);
  assert(c.has_value() && index <= kIndexMask);
  return (static_cast<Key>(static_cast<unsigned char>(*c)) << 56) | index;
}

std::optional<RobotId> KeyRobot(Key key) {
  if (key == kEnuBaseKey) return std::nullopt;
  const char c = static_cast<char>(key >> 56);
  if (c == 0) return std::nullopt;
  return RobotFromChar(c);
}

std::string KeyToString(Key key) {
  if (key == kEnuBaseKey) return "enu";
  const auto robot = KeyRobot(key);
  if (!robot) return std::to_string(key);
  return std::string(1, *RobotChar(*robot)) + std::to_string(KeyIndex(key));
}

}  // namespace cmap
