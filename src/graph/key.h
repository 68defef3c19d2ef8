// Vertex keys: the GTSAM Symbol encoding used by the multi-robot datasets.
//
// key = (uint64(c) << 56) | index, where c is 'a'..'z' for robots 0..25 and
// 'A'..'Z' for robots 26..51. A key whose top byte is 0 is a plain id from a
// single-robot file. kEnuBaseKey names the fixed ENU base node that absolute
// constraints attach to; it is never a pose vertex.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace cmap {

using Key = std::uint64_t;
using RobotId = int;

inline constexpr int kMaxRobots = 52;
inline constexpr Key kIndexMask = (Key{1} << 56) - 1;
inline constexpr Key kEnuBaseKey = ~Key{0};

// The Symbol character of robot `robot`, or nullopt outside [0, kMaxRobots).
std::optional<char> RobotChar(RobotId robot);
// Inverse of RobotChar; nullopt for characters that name no robot.
std::optional<RobotId> RobotFromChar(char c);

// Requires 0 <= robot < kMaxRobots and index <= kIndexMask (checked).
Key MakeKey(RobotId robot, std::uint64_t index);

// The robot encoded in the top byte, or nullopt for plain ids, the base key,
// and characters that name no robot.
std::optional<RobotId> KeyRobot(Key key);
inline std::uint64_t KeyIndex(Key key) { return key & kIndexMask; }

// "b17" for a robot key, "42" for a plain id, "enu" for the base node.
std::string KeyToString(Key key);

}  // namespace cmap
