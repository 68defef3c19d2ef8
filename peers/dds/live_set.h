// Which robots are alive, from DDS discovery and liveliness. Internal to
// peers/dds. Fed from Fast DDS listener threads, read from the agent's
// thread: every member is guarded by `mutex_`.
//
// A robot is alive while at least one of its peer-status writers is matched
// and its liveliness lease holds. Writers are mapped to robots through
// their participant, whose name is ParticipantName(robot); a restarted peer
// has a new participant, so its old writers die independently of the new.
// With DDS Security a name counts only when the participant's certificate
// is that robot's (the `certified` check, security.h); a participant that
// fails it is an impostor, of no robot.
#pragma once

#include <fastdds/rtps/common/Guid.h>

#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>

#include "graph/key.h"

namespace cmap::peers {

class LiveSet {
 public:
  using Guid = eprosima::fastrtps::rtps::GUID_t;
  using GuidPrefix = eprosima::fastrtps::rtps::GuidPrefix_t;

  // True when `participant` holds robot `robot`'s certificate.
  using CertifiedCheck = std::function<bool(const GuidPrefix& participant, RobotId robot)>;

  // `certified` empty: names are taken as given (no DDS Security).
  explicit LiveSet(RobotId self, CertifiedCheck certified = {})
      : self_(self), certified_(std::move(certified)) {}

  void ParticipantDiscovered(const GuidPrefix& participant, const std::string& name);
  void ParticipantRemoved(const GuidPrefix& participant);
  // From the peer-status reader's subscription-matched and liveliness
  // callbacks. A newly matched writer counts as alive.
  void WriterMatched(const Guid& writer, bool matched);
  void WriterLiveliness(const Guid& writer, bool alive);

  // Forgets every participant and writer (this peer rejoins the domain).
  void Clear();

  // The robot whose participant `participant` is, or -1 if unknown.
  RobotId RobotOf(const GuidPrefix& participant) const;
  // True for a participant named after a robot whose certificate it lacks.
  bool IsImpostor(const GuidPrefix& participant) const;
  // Alive robots, always including this one.
  std::set<RobotId> Robots() const;

 private:
  const RobotId self_;
  const CertifiedCheck certified_;
  mutable std::mutex mutex_;
  std::map<GuidPrefix, RobotId> participants_;  // guarded by mutex_
  std::set<GuidPrefix> impostors_;              // guarded by mutex_
  std::map<Guid, bool> writers_alive_;          // guarded by mutex_
};

}  // namespace cmap::peers
