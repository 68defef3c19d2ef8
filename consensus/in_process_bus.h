// InProcessBus: the consensus Transport in memory, for deterministic tests
// and benchmarks. All endpoints live in one process; time is whatever the
// caller sets with SetTime, so runs replay exactly.
//
// Not thread-safe, except while sends are held (HoldSends): then each
// endpoint touches only its own inbox and outbox, so the endpoints of
// different robots may be driven from different threads at once, and what a
// robot receives cannot depend on how those threads interleave.
//
// Faults under a seeded schedule: each message is delayed by a uniform
// random time in [min_delay_s, max_delay_s] (so messages reorder), duplicated
// with probability duplicate_probability, and dropped with probability
// drop_probability. Kill() makes a robot vanish: nothing reaches or leaves
// it and it leaves every endpoint's LiveRobots().
#pragma once

#include <map>
#include <memory>
#include <random>
#include <vector>

#include "consensus/transport.h"

namespace cmap::consensus {

struct BusFaults {
  double min_delay_s = 0.0;
  double max_delay_s = 0.0;
  double duplicate_probability = 0.0;
  double drop_probability = 0.0;
  std::uint64_t seed = 1;
};

class InProcessBus {
 public:
  InProcessBus(const std::vector<RobotId>& robots, BusFaults faults = {});
  ~InProcessBus();

  // The endpoint of `robot` (owned by the bus; valid while it lives), or
  // null for a robot the bus was not built with.
  Transport* Endpoint(RobotId robot);

  void SetTime(double now_s) { now_s_ = now_s; }
  double time() const { return now_s_; }
  void Kill(RobotId robot);
  bool IsAlive(RobotId robot) const;

  // From HoldSends() to ReleaseHeld(), sent messages wait in their sender's
  // outbox instead of entering the network; ReleaseHeld() then posts them in
  // robot order and, per robot, in send order, drawing delays, duplicates
  // and losses as if they had been sent in that order. So a message sent
  // while holding is received at the earliest after ReleaseHeld(). In
  // between, only the endpoints may be used (one thread per endpoint);
  // SetTime, Kill and the rest wait until ReleaseHeld().
  void HoldSends();
  void ReleaseHeld();

  std::uint64_t bytes_sent(RobotId robot) const;
  std::uint64_t messages_sent() const { return messages_sent_; }
  // True when no message is in flight.
  bool Idle() const;

 private:
  class Endpoint_;
  friend class Endpoint_;
  struct InFlight {
    double deliver_at_s;
    std::uint64_t order;  // ties broken by send order, so runs are deterministic
    Message message;
  };
  void Post(RobotId from, RobotId to, const Message& message);
  void PostToAll(RobotId from, const Message& message);

  BusFaults faults_;
  std::mt19937_64 rng_;
  double now_s_ = 0.0;
  std::uint64_t next_order_ = 0;
  std::uint64_t messages_sent_ = 0;
  bool holding_ = false;
  std::map<RobotId, std::unique_ptr<Endpoint_>> endpoints_;  // each holds its robot's inbox
  std::map<RobotId, bool> alive_;
  std::map<RobotId, std::uint64_t> bytes_sent_;
};

}  // namespace cmap::consensus
