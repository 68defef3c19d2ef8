#include "security/permission_documents.h"

#include <fmt/format.h>

#include <ctime>
#include <regex>

#include "io/trajectory_io.h"

namespace cmap::security {
namespace {

std::string Escaped(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string DomainsXml(int min, int max, const char* indent) {
  return fmt::format("{0}<domains>\n{0}  <id_range><min>{1}</min><max>{2}</max></id_range>\n{0}</domains>\n",
                     indent, min, max);
}

// Fast DDS reads these with std::get_time("%Y-%m-%dT%T") and mktime: local
// time. Peers and `cmap keys` run in UTC on the rovers CMAP targets.
std::string XmlTime(std::chrono::system_clock::time_point t) {
  const std::time_t seconds = std::chrono::system_clock::to_time_t(t);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &utc);
  return text;
}

std::string TopicsXml(const char* element, const std::vector<std::string>& topics) {
  if (topics.empty()) return "";
  std::string out = fmt::format("        <{}>\n          <topics>\n", element);
  for (const std::string& topic : topics) out += fmt::format("            <topic>{}</topic>\n", Escaped(topic));
  return out + fmt::format("          </topics>\n        </{}>\n", element);
}

constexpr const char* kHeader =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
    "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/{}.xsd\">\n";

}  // namespace

std::string GovernanceXml(int domain_id_min, int domain_id_max) {
  return fmt::format(kHeader, "omg_shared_ca_governance") +
         "  <domain_access_rules>\n    <domain_rule>\n" +
         DomainsXml(domain_id_min, domain_id_max, "      ") +
         "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
         "      <enable_join_access_control>true</enable_join_access_control>\n"
         "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
         "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
         "      <rtps_protection_kind>SIGN</rtps_protection_kind>\n"
         "      <topic_access_rules>\n        <topic_rule>\n"
         "          <topic_expression>*</topic_expression>\n"
         "          <enable_discovery_protection>true</enable_discovery_protection>\n"
         "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
         "          <enable_read_access_control>true</enable_read_access_control>\n"
         "          <enable_write_access_control>true</enable_write_access_control>\n"
         "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
         "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
         "        </topic_rule>\n      </topic_access_rules>\n"
         "    </domain_rule>\n  </domain_access_rules>\n</dds>\n";
}

StatusOr<std::pair<int, int>> GovernanceDomains(const std::filesystem::path& governance_xml) {
  auto text = ReadFileToString(governance_xml.string());
  if (!text.ok()) return text.status();
  static const std::regex range(R"(<id_range><min>(\d+)</min><max>(\d+)</max></id_range>)");
  std::smatch match;
  if (!std::regex_search(*text, match, range)) {
    return InvalidArgument(governance_xml.string() + ": no domain id_range (not written by cmap keys?)");
  }
  return std::make_pair(std::stoi(match[1]), std::stoi(match[2]));
}

std::string PermissionsXml(const PermissionsGrant& grant) {
  return fmt::format(kHeader, "omg_shared_ca_permissions") +
         fmt::format("  <permissions>\n    <grant name=\"{}\">\n", Escaped(grant.name)) +
         fmt::format("      <subject_name>{}</subject_name>\n", Escaped(grant.subject_name)) +
         fmt::format("      <validity>\n        <not_before>{}</not_before>\n        <not_after>{}</not_after>\n"
                     "      </validity>\n",
                     XmlTime(grant.not_before), XmlTime(grant.not_after)) +
         "      <allow_rule>\n" + DomainsXml(grant.domain_id_min, grant.domain_id_max, "        ") +
         TopicsXml("publish", grant.publish) + TopicsXml("subscribe", grant.subscribe) +
         "      </allow_rule>\n      <default>DENY</default>\n    </grant>\n  </permissions>\n</dds>\n";
}

}  // namespace cmap::security
