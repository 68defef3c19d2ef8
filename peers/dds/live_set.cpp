#include "peers/dds/live_set.h"

#include "peers/dds/qos.h"

namespace cmap::peers {

void LiveSet::ParticipantDiscovered(const GuidPrefix& participant, const std::string& name) {
  const RobotId robot = RobotFromParticipantName(name);
  if (robot < 0) return;  // another application on the domain
  const bool impostor = certified_ && !certified_(participant, robot);
  std::lock_guard lock(mutex_);
  if (impostor) {
    impostors_.insert(participant);
  } else {
    participants_[participant] = robot;
  }
}

void LiveSet::ParticipantRemoved(const GuidPrefix& participant) {
  std::lock_guard lock(mutex_);
  participants_.erase(participant);
  impostors_.erase(participant);
  for (auto it = writers_alive_.begin(); it != writers_alive_.end();) {
    it = it->first.guidPrefix == participant ? writers_alive_.erase(it) : std::next(it);
  }
}

void LiveSet::WriterMatched(const Guid& writer, bool matched) {
  std::lock_guard lock(mutex_);
  if (matched) {
    writers_alive_[writer] = true;
  } else {
    writers_alive_.erase(writer);
  }
}

void LiveSet::WriterLiveliness(const Guid& writer, bool alive) {
  std::lock_guard lock(mutex_);
  const auto it = writers_alive_.find(writer);
  if (it != writers_alive_.end()) it->second = alive;
}

void LiveSet::Clear() {
  std::lock_guard lock(mutex_);
  participants_.clear();
  impostors_.clear();
  writers_alive_.clear();
}

RobotId LiveSet::RobotOf(const GuidPrefix& participant) const {
  std::lock_guard lock(mutex_);
  const auto it = participants_.find(participant);
  return it == participants_.end() ? -1 : it->second;
}

bool LiveSet::IsImpostor(const GuidPrefix& participant) const {
  std::lock_guard lock(mutex_);
  return impostors_.count(participant) > 0;
}

std::set<RobotId> LiveSet::Robots() const {
  std::lock_guard lock(mutex_);
  std::set<RobotId> robots{self_};
  for (const auto& [writer, alive] : writers_alive_) {
    if (!alive) continue;
    const auto it = participants_.find(writer.guidPrefix);
    if (it != participants_.end()) robots.insert(it->second);
  }
  return robots;
}

}  // namespace cmap::peers
