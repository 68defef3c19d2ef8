// The few calls the consensus algorithm needs from a network. peers/
// implements them on Fast DDS; InProcessBus implements them in memory for
// deterministic tests and benchmarks. The algorithm never learns which.
//
// Delivery may be delayed, reordered, duplicated or (rarely) lost; agents
// resend their latest state, so an implementation need not be reliable.
// Not required to be thread-safe: one agent calls its transport from one
// thread.
#pragma once

#include <optional>
#include <vector>

#include "consensus/messages.h"

namespace cmap::consensus {

class Transport {
 public:
  virtual ~Transport() = default;

  // Queues `message` for robot `to`; never blocks. Unknown or dead robots
  // are ignored.
  virtual void Send(RobotId to, const Message& message) = 0;
  // Queues `message` for every other live robot.
  virtual void Broadcast(const Message& message) = 0;
  // The next delivered message, or nullopt when none is waiting. Never blocks.
  virtual std::optional<Message> Receive() = 0;
  // The robots currently alive as far as this endpoint knows (DDS
  // liveliness, or the bus's own record), including the caller.
  virtual std::vector<RobotId> LiveRobots() const = 0;
};

}  // namespace cmap::consensus
