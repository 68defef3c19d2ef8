// DDS Security for a peer's participant. Internal to peers/dds.
//
// With DdsOptions::keystore set, a participant authenticates with its
// robot's certificate (PKI-DH), is access-controlled by the signed
// governance and permissions (Access-Permissions) and encrypts discovery,
// liveliness and data (AES-GCM-GMAC); src/security/keystore.h makes the
// files. Fast DDS then matches only authenticated, permitted participants.
//
// Authentication proves a certificate, not a robot: a participant's name is
// its own claim, so a robot holding a valid certificate could name itself
// after another. PKI-DH derives a participant's GUID prefix from its
// certificate's subject name and checks that in the handshake;
// CertifiedPrefixes compares that prefix with the one robot <n>'s
// certificate yields, which ties every writer to exactly one robot.
#pragma once

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/rtps/common/GuidPrefix_t.hpp>

#include <array>
#include <map>
#include <string>

#include "common/status.h"
#include "graph/key.h"

namespace cmap::peers {

// Sets the properties that enable the three builtin plugins with robot
// `robot`'s enclave of `keystore` (absolute file:// URIs).
void AddSecurityProperties(const std::string& keystore, RobotId robot,
                           eprosima::fastdds::dds::DomainParticipantQos* qos);

class CertifiedPrefixes {
 public:
  // The prefixes of every robot id, predicted from robot `self`'s
  // certificate (keystore.h RobotSubjectDigest). Fails when the keystore's
  // enclave of `self` is unusable (CheckEnclave's reasons).
  static StatusOr<CertifiedPrefixes> Load(const std::string& keystore, RobotId self);

  // True when `prefix` is that of a participant authenticated with robot
  // `robot`'s certificate (the 47 bits PKI-DH derives from its subject).
  bool Matches(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix, RobotId robot) const;

 private:
  std::map<RobotId, std::array<unsigned char, 6>> expected_;
};

}  // namespace cmap::peers
