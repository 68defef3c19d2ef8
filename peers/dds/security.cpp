#include "peers/dds/security.h"

#include <algorithm>
#include <filesystem>

#include "security/keystore.h"

namespace cmap::peers {
namespace {

std::string FileUri(const std::filesystem::path& path) {
  return "file://" + std::filesystem::absolute(path).lexically_normal().string();
}

// DDS Security 1.1, 9.3.3 (as Fast DDS's PKIDH adjust_participant_key):
// bit 0 set, then the first 47 bits of SHA-256(subject name).
std::array<unsigned char, 6> PrefixOfDigest(const std::array<std::uint8_t, 32>& md) {
  std::array<unsigned char, 6> p{};
  p[0] = static_cast<unsigned char>(0x80 | (md[0] >> 1));
  for (int i = 1; i < 6; ++i) p[i] = static_cast<unsigned char>((md[i - 1] << 7) | (md[i] >> 1));
  return p;
}

}  // namespace

void AddSecurityProperties(const std::string& keystore, RobotId robot,
                           eprosima::fastdds::dds::DomainParticipantQos* qos) {
  const security::EnclaveFiles f = security::EnclaveFilesOf(keystore, robot);
  auto& p = qos->properties().properties();
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.";
  const std::string access = "dds.sec.access.builtin.Access-Permissions.";
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back(auth + "identity_ca", FileUri(f.identity_ca));
  p.emplace_back(auth + "identity_certificate", FileUri(f.certificate));
  p.emplace_back(auth + "identity_crl", FileUri(f.crl));
  p.emplace_back(auth + "private_key", FileUri(f.private_key));
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back(access + "permissions_ca", FileUri(f.permissions_ca));
  p.emplace_back(access + "governance", FileUri(f.governance));
  p.emplace_back(access + "permissions", FileUri(f.permissions));
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

StatusOr<CertifiedPrefixes> CertifiedPrefixes::Load(const std::string& keystore, RobotId self) {
  CMAP_RETURN_IF_ERROR(security::CheckEnclave(keystore, self));
  CertifiedPrefixes out;
  for (RobotId robot = 0; robot < kMaxRobots; ++robot) {
    auto digest = security::RobotSubjectDigest(keystore, self, robot);
    if (!digest.ok()) return digest.status();
    out.expected_[robot] = PrefixOfDigest(*digest);
  }
  return out;
}

bool CertifiedPrefixes::Matches(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix, RobotId robot) const {
  const auto it = expected_.find(robot);
  if (it == expected_.end()) return false;
  return std::equal(it->second.begin(), it->second.end(), prefix.value);
}

}  // namespace cmap::peers
