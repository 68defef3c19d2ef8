// A DDS Security keystore for one CMAP team: what `cmap keys` writes and
// what a peer with `security: {keystore: DIR}` reads. No DDS types here:
// certificates, signed XML documents and file paths, made with OpenSSL.
//
// Layout (that of ROS 2's sros2 keystore, so its users find their way):
//   public/identity_ca.cert.pem       signs robot certificates
//   public/permissions_ca.cert.pem    signs governance and permissions
//   public/identity_ca.crl.pem        revoked robot certificates
//   private/identity_ca.key.pem       (mode 0600; never leaves the
//   private/permissions_ca.key.pem     operator's machine)
//   enclaves/governance.xml, enclaves/governance.p7s
//   enclaves/robot_<n>/cert.pem, key.pem, permissions.xml, permissions.p7s
// A robot needs public/, enclaves/governance.p7s and its own enclave.
//
// Two CAs on purpose: with one CA for identities and permissions, Fast DDS
// 2.9 lets a participant sign its own permissions (CVE-2023-24010).
// Keys are EC P-256 (ECDSA-SHA256); documents are S/MIME (detached PKCS#7,
// text), as the DDS Security builtin plugins verify them. A robot's
// certificate subject is "CN=cmap-peer/<n>,O=<organisation>": the name of
// its DDS participant, so a peer can tell which robot a participant's
// certificate was issued to (RobotSubjectDigest).
//
// Failures are Status values naming the file and what is wrong.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common/status.h"
#include "graph/key.h"

namespace cmap::security {

using TimePoint = std::chrono::system_clock::time_point;

// What CreateKeystore makes.
struct KeystoreOptions {
  std::vector<RobotId> robots;
  // Topics every robot may publish and subscribe to (the peers' topics,
  // peers/dds/qos.h AllTopicNames()); anything else is denied.
  std::vector<std::string> topics;
  // Domains the governance and permissions cover.
  int domain_id_min = 0;
  int domain_id_max = 232;
  // Validity of CAs, certificates, CRL and permissions, from now.
  double valid_days = 365.0;
  std::string organisation = "CMAP team";

  bool IsValid(std::string* why) const;
};

// One robot's certificate and permissions.
struct EnclaveGrant {
  RobotId robot = 0;
  std::vector<std::string> publish;    // topic names or fnmatch patterns
  std::vector<std::string> subscribe;
  TimePoint not_before;                // certificate and permissions
  TimePoint not_after;
};

// The files a peer of robot `robot` hands to the DDS Security plugins.
struct EnclaveFiles {
  std::filesystem::path identity_ca;
  std::filesystem::path permissions_ca;
  std::filesystem::path crl;
  std::filesystem::path governance;
  std::filesystem::path certificate;
  std::filesystem::path private_key;
  std::filesystem::path permissions;
};

// Makes a keystore in `dir` (created; refused if it exists and is not
// empty, so a keystore is never overwritten): both CAs, an empty CRL, the
// signed governance (authentication required, discovery, liveliness and
// data encrypted, read and write access control on every topic) and one
// enclave per robot allowed options.topics.
Status CreateKeystore(const std::filesystem::path& dir, const KeystoreOptions& options);

// Adds (or replaces) the enclave of grant.robot in an existing keystore,
// signed by its CAs: a new robot, or tests' intruders with odd grants.
Status AddEnclave(const std::filesystem::path& keystore, const EnclaveGrant& grant);

// Adds robot `robot`'s certificate to the CRL. Peers read the CRL when
// they join; ship the new one to every robot.
Status RevokeEnclave(const std::filesystem::path& keystore, RobotId robot);

EnclaveFiles EnclaveFilesOf(const std::filesystem::path& keystore, RobotId robot);

// What the plugins would refuse, as a readable error before DDS is
// touched: a missing file, a certificate not signed by the identity CA,
// revoked, or outside its validity; a document not signed by the
// permissions CA.
Status CheckEnclave(const std::filesystem::path& keystore, RobotId robot);

// SHA-256 of the DER subject name robot `robot`'s certificate has in this
// keystore (robot `own`'s subject with its CN replaced). DDS Security
// derives a participant's GUID prefix from this digest and checks it in
// the handshake.
StatusOr<std::array<std::uint8_t, 32>> RobotSubjectDigest(const std::filesystem::path& keystore,
                                                          RobotId own, RobotId robot);

}  // namespace cmap::security
