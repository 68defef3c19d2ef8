// Internal to src/security: the DDS Security governance and permissions
// documents (XML of the OMG DDS Security 1.1 schemas, in the element order
// Fast DDS 2.9's parsers require), before they are signed.
#pragma once

#include <chrono>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"

namespace cmap::security {

// Authentication required; discovery and liveliness encrypted, RTPS
// messages signed, every topic's data and metadata encrypted, reads and
// writes access-controlled, on domains min..max.
std::string GovernanceXml(int domain_id_min, int domain_id_max);
// The domain range of a governance document GovernanceXml wrote.
StatusOr<std::pair<int, int>> GovernanceDomains(const std::filesystem::path& governance_xml);

struct PermissionsGrant {
  std::string name;
  std::string subject_name;  // RFC 2253, as the certificate's
  int domain_id_min = 0;
  int domain_id_max = 232;
  std::vector<std::string> publish;
  std::vector<std::string> subscribe;
  std::chrono::system_clock::time_point not_before;
  std::chrono::system_clock::time_point not_after;
};

// One grant: allow `publish` and `subscribe`, deny anything else.
std::string PermissionsXml(const PermissionsGrant& grant);

}  // namespace cmap::security
