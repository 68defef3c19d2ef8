#include "consensus/in_process_bus.h"

#include <algorithm>
#include <optional>
#include <tuple>

namespace cmap::consensus {

class InProcessBus::Endpoint_ : public Transport {
 public:
  Endpoint_(InProcessBus* bus, RobotId robot) : bus_(bus), robot_(robot) {}
  void Send(RobotId to, const Message& message) override {
    if (bus_->holding_) {
      outbox_.push_back({to, message});
    } else {
      bus_->Post(robot_, to, message);
    }
  }
  void Broadcast(const Message& message) override {
    if (bus_->holding_) {
      outbox_.push_back({std::nullopt, message});
    } else {
      bus_->PostToAll(robot_, message);
    }
  }
  std::optional<Message> Receive() override;
  std::vector<RobotId> LiveRobots() const override {
    std::vector<RobotId> live;
    for (const auto& [r, alive] : bus_->alive_)
      if (alive) live.push_back(r);
    return live;
  }

  struct Held {
    std::optional<RobotId> to;  // nullopt: broadcast
    Message message;
  };
  std::vector<InFlight> inbox_;
  std::vector<Held> outbox_;

 private:
  InProcessBus* bus_;
  RobotId robot_;
};

std::optional<Message> InProcessBus::Endpoint_::Receive() {
  auto best = inbox_.end();
  for (auto it = inbox_.begin(); it != inbox_.end(); ++it) {
    if (it->deliver_at_s > bus_->now_s_) continue;
    if (best == inbox_.end() ||
        std::tie(it->deliver_at_s, it->order) < std::tie(best->deliver_at_s, best->order)) {
      best = it;
    }
  }
  if (best == inbox_.end()) return std::nullopt;
    // GCC 12 reports a moved std::variant's inactive members as "maybe
    // uninitialized" here (a known false positive); every member has a default.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
  std::optional<Message> m(std::move(best->message));
#pragma GCC diagnostic pop
  inbox_.erase(best);
  return m;
}

InProcessBus::InProcessBus(const std::vector<RobotId>& robots, BusFaults faults)
    : faults_(faults), rng_(faults.seed) {
  for (RobotId r : robots) {
    endpoints_[r] = std::make_unique<Endpoint_>(this, r);
    alive_[r] = true;
  }
}

InProcessBus::~InProcessBus() = default;

Transport* InProcessBus::Endpoint(RobotId robot) {
  const auto it = endpoints_.find(robot);
  return it == endpoints_.end() ? nullptr : it->second.get();
}

void InProcessBus::Kill(RobotId robot) {
  if (!alive_.count(robot)) return;
  alive_[robot] = false;
  endpoints_.at(robot)->inbox_.clear();
}

bool InProcessBus::IsAlive(RobotId robot) const {
  const auto it = alive_.find(robot);
  return it != alive_.end() && it->second;
}

std::uint64_t InProcessBus::bytes_sent(RobotId robot) const {
  const auto it = bytes_sent_.find(robot);
  return it == bytes_sent_.end() ? 0 : it->second;
}

bool InProcessBus::Idle() const {
  for (const auto& [r, e] : endpoints_)
    if (!e->inbox_.empty() || !e->outbox_.empty()) return false;
  return true;
}

void InProcessBus::Post(RobotId from, RobotId to, const Message& message) {
  if (!IsAlive(from) || !IsAlive(to) || from == to) return;
  bytes_sent_[from] += WireBytes(message);
  ++messages_sent_;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  if (unit(rng_) < faults_.drop_probability) return;
  const int copies = unit(rng_) < faults_.duplicate_probability ? 2 : 1;
  for (int i = 0; i < copies; ++i) {
    std::uniform_real_distribution<double> delay(
        faults_.min_delay_s, std::max(faults_.min_delay_s, faults_.max_delay_s));
    endpoints_.at(to)->inbox_.push_back({now_s_ + delay(rng_), next_order_++, message});
  }
}

void InProcessBus::PostToAll(RobotId from, const Message& message) {
  for (const auto& [other, alive] : alive_)
    if (other != from) Post(from, other, message);
}

void InProcessBus::HoldSends() { holding_ = true; }

void InProcessBus::ReleaseHeld() {
  holding_ = false;
  for (auto& [robot, endpoint] : endpoints_) {
    for (const auto& held : endpoint->outbox_) {
      if (held.to) {
        Post(robot, *held.to, held.message);
      } else {
        PostToAll(robot, held.message);
      }
    }
    endpoint->outbox_.clear();
  }
}

}  // namespace cmap::consensus
