#include "security/keystore.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <openssl/x509.h>
#include <unistd.h>

#include <algorithm>

#include "io/trajectory_io.h"
#include "security/openssl_util.h"
#include "security/permission_documents.h"

namespace cmap::security {
namespace {

namespace fs = std::filesystem;
using internal::Certificate;
using internal::Key;

constexpr int kAuthorityYearsBeyondGrants = 1;

std::string RobotCommonName(RobotId robot) { return fmt::format("cmap-peer/{}", robot); }

fs::path EnclaveDir(const fs::path& keystore, RobotId robot) {
  return keystore / "enclaves" / fmt::format("robot_{}", robot);
}

struct Authority {
  Certificate certificate;
  Key key;
};

// Private keys are created 0600 before a byte is written.
Status WritePrivate(const fs::path& path, const std::string& pem) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  if (fd < 0) return IoError(fmt::format("{}: cannot create", path.string()));
  const bool ok = ::write(fd, pem.data(), pem.size()) == static_cast<ssize_t>(pem.size()) &&
                  ::fsync(fd) == 0;
  ::close(fd);
  return ok ? Status::Ok() : IoError(fmt::format("{}: cannot write", path.string()));
}

Status WritePublic(const fs::path& path, const std::string& text) {
  return WriteFileAtomically(path.string(), text);
}

StatusOr<Authority> MakeAuthority(const std::string& name, const std::string& organisation,
                                  TimePoint not_after) {
  auto key = internal::NewP256Key();
  if (!key.ok()) return key.status();
  internal::CertificateRequest request{name, organisation, std::chrono::system_clock::now() -
                                                               std::chrono::hours(24),
                                       not_after, true};
  auto cert = internal::IssueCertificate(request, key->get(), nullptr, key->get());
  if (!cert.ok()) return cert.status();
  return Authority{std::move(cert).value(), std::move(key).value()};
}

StatusOr<Authority> ReadAuthority(const fs::path& keystore, const std::string& stem) {
  auto cert = internal::ReadCertificate(keystore / "public" / (stem + ".cert.pem"));
  if (!cert.ok()) return cert.status();
  auto key = internal::ReadPrivateKey(keystore / "private" / (stem + ".key.pem"));
  if (!key.ok()) return key.status();
  return Authority{std::move(cert).value(), std::move(key).value()};
}

Status WriteAuthority(const fs::path& keystore, const std::string& stem, const Authority& a) {
  CMAP_RETURN_IF_ERROR(WritePublic(keystore / "public" / (stem + ".cert.pem"),
                                   internal::CertificatePem(a.certificate.get())));
  return WritePrivate(keystore / "private" / (stem + ".key.pem"), internal::PrivateKeyPem(a.key.get()));
}

std::string OrganisationOf(X509* cert) {
  X509_NAME* name = X509_get_subject_name(cert);
  const int index = X509_NAME_get_index_by_NID(name, NID_organizationName, -1);
  if (index < 0) return "";
  const ASN1_STRING* value = X509_NAME_ENTRY_get_data(X509_NAME_get_entry(name, index));
  return std::string(reinterpret_cast<const char*>(ASN1_STRING_get0_data(value)),
                     static_cast<size_t>(ASN1_STRING_length(value)));
}

// Signs `xml` with the permissions CA, writing `stem`.xml and `stem`.p7s.
Status WriteSigned(const fs::path& stem, const std::string& xml, const Authority& permissions_ca) {
  auto signed_xml =
      internal::SignSmime(xml, permissions_ca.certificate.get(), permissions_ca.key.get());
  if (!signed_xml.ok()) return signed_xml.status();
  CMAP_RETURN_IF_ERROR(WritePublic(fs::path(stem).replace_extension(".xml"), xml));
  return WritePublic(fs::path(stem).replace_extension(".p7s"), *signed_xml);
}

Status CheckSigned(const fs::path& path, X509* permissions_ca) {
  auto text = ReadFileToString(path.string());
  if (!text.ok()) return text.status();
  const Status verified = internal::VerifySmime(*text, permissions_ca);
  if (!verified.ok()) return InvalidArgument(fmt::format("{}: {}", path.string(), verified.message()));
  return Status::Ok();
}

}  // namespace

bool KeystoreOptions::IsValid(std::string* why) const {
  auto fail = [why](std::string m) {
    if (why) *why = std::move(m);
    return false;
  };
  if (robots.empty()) return fail("a keystore needs at least one robot");
  for (RobotId r : robots) {
    if (r < 0 || r >= kMaxRobots) return fail(fmt::format("robot {} is outside 0..{}", r, kMaxRobots - 1));
  }
  if (topics.empty()) return fail("no topics to grant");
  if (!(0 <= domain_id_min && domain_id_min <= domain_id_max && domain_id_max <= 232)) {
    return fail("domains must satisfy 0 <= domain_id_min <= domain_id_max <= 232");
  }
  if (!(valid_days > 0.0)) return fail("valid_days must be positive");
  if (organisation.empty() || organisation.find_first_of(",+=<>#;\\\"") != std::string::npos) {
    return fail("organisation must be non-empty plain text (no , + = < > # ; \\ \")");
  }
  return true;
}

EnclaveFiles EnclaveFilesOf(const fs::path& keystore, RobotId robot) {
  const fs::path enclave = EnclaveDir(keystore, robot);
  return {keystore / "public" / "identity_ca.cert.pem", keystore / "public" / "permissions_ca.cert.pem",
          keystore / "public" / "identity_ca.crl.pem",  keystore / "enclaves" / "governance.p7s",
          enclave / "cert.pem",                         enclave / "key.pem",
          enclave / "permissions.p7s"};
}

Status CreateKeystore(const fs::path& dir, const KeystoreOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgument("keystore: " + why);
  std::error_code error;
  if (fs::exists(dir) && !fs::is_empty(dir, error)) {
    return FailedPrecondition(fmt::format("{}: exists and is not empty; a keystore is never overwritten",
                                          dir.string()));
  }
  for (const char* sub : {"public", "private", "enclaves"}) fs::create_directories(dir / sub, error);
  if (error) return IoError(fmt::format("{}: {}", dir.string(), error.message()));
  fs::permissions(dir / "private", fs::perms::owner_all, error);

  const auto now = std::chrono::system_clock::now();
  const auto grants_end = now + std::chrono::duration_cast<std::chrono::seconds>(
                                    std::chrono::duration<double>(options.valid_days * 86400.0));
  const auto ca_end = grants_end + std::chrono::hours(24 * 365 * kAuthorityYearsBeyondGrants);
  auto identity = MakeAuthority("CMAP identity CA", options.organisation, ca_end);
  if (!identity.ok()) return identity.status();
  auto permissions = MakeAuthority("CMAP permissions CA", options.organisation, ca_end);
  if (!permissions.ok()) return permissions.status();
  CMAP_RETURN_IF_ERROR(WriteAuthority(dir, "identity_ca", *identity));
  CMAP_RETURN_IF_ERROR(WriteAuthority(dir, "permissions_ca", *permissions));
  auto crl = internal::IssueCrl(identity->certificate.get(), identity->key.get(), nullptr, nullptr, ca_end);
  if (!crl.ok()) return crl.status();
  CMAP_RETURN_IF_ERROR(WritePublic(dir / "public" / "identity_ca.crl.pem", internal::CrlPem(crl->get())));
  CMAP_RETURN_IF_ERROR(WriteSigned(dir / "enclaves" / "governance",
                                   GovernanceXml(options.domain_id_min, options.domain_id_max),
                                   *permissions));
  // The domain range travels in each permissions document; AddEnclave reads it back.
  for (RobotId robot : options.robots) {
    CMAP_RETURN_IF_ERROR(AddEnclave(dir, {robot, options.topics, options.topics,
                                          now - std::chrono::hours(24), grants_end}));
  }
  return Status::Ok();
}

Status AddEnclave(const fs::path& keystore, const EnclaveGrant& grant) {
  if (grant.robot < 0 || grant.robot >= kMaxRobots) {
    return InvalidArgument(fmt::format("robot {} is outside 0..{}", grant.robot, kMaxRobots - 1));
  }
  auto identity = ReadAuthority(keystore, "identity_ca");
  if (!identity.ok()) return identity.status();
  auto permissions = ReadAuthority(keystore, "permissions_ca");
  if (!permissions.ok()) return permissions.status();
  auto domains = GovernanceDomains(keystore / "enclaves" / "governance.xml");
  if (!domains.ok()) return domains.status();

  const fs::path enclave = EnclaveDir(keystore, grant.robot);
  std::error_code error;
  fs::create_directories(enclave, error);
  if (error) return IoError(fmt::format("{}: {}", enclave.string(), error.message()));
  auto key = internal::NewP256Key();
  if (!key.ok()) return key.status();
  const internal::CertificateRequest request{RobotCommonName(grant.robot),
                                             OrganisationOf(identity->certificate.get()),
                                             grant.not_before, grant.not_after, false};
  auto cert = internal::IssueCertificate(request, key->get(), identity->certificate.get(),
                                         identity->key.get());
  if (!cert.ok()) return cert.status();
  CMAP_RETURN_IF_ERROR(WritePrivate(enclave / "key.pem", internal::PrivateKeyPem(key->get())));
  CMAP_RETURN_IF_ERROR(WritePublic(enclave / "cert.pem", internal::CertificatePem(cert->get())));
  const PermissionsGrant document{RobotCommonName(grant.robot), internal::Rfc2253Subject(cert->get()),
                                  domains->first, domains->second, grant.publish, grant.subscribe,
                                  grant.not_before, grant.not_after};
  return WriteSigned(enclave / "permissions", PermissionsXml(document), *permissions);
}

Status RevokeEnclave(const fs::path& keystore, RobotId robot) {
  auto identity = ReadAuthority(keystore, "identity_ca");
  if (!identity.ok()) return identity.status();
  const EnclaveFiles files = EnclaveFilesOf(keystore, robot);
  auto cert = internal::ReadCertificate(files.certificate);
  if (!cert.ok()) return cert.status();
  auto previous = internal::ReadCrl(files.crl);
  if (!previous.ok()) return previous.status();
  const ASN1_TIME* next = X509_CRL_get0_nextUpdate(previous->get());
  std::tm next_tm{};
  if (!next || ASN1_TIME_to_tm(next, &next_tm) != 1) return InvalidArgument(files.crl.string() + ": no next update");
  auto crl = internal::IssueCrl(identity->certificate.get(), identity->key.get(), previous->get(),
                                cert->get(), std::chrono::system_clock::from_time_t(timegm(&next_tm)));
  if (!crl.ok()) return crl.status();
  return WritePublic(files.crl, internal::CrlPem(crl->get()));
}

Status CheckEnclave(const fs::path& keystore, RobotId robot) {
  const EnclaveFiles files = EnclaveFilesOf(keystore, robot);
  for (const fs::path& path : {files.identity_ca, files.permissions_ca, files.crl, files.governance,
                               files.certificate, files.private_key, files.permissions}) {
    if (!fs::is_regular_file(path)) return NotFound(fmt::format("{}: missing from the keystore", path.string()));
  }
  auto identity_ca = internal::ReadCertificate(files.identity_ca);
  if (!identity_ca.ok()) return identity_ca.status();
  auto permissions_ca = internal::ReadCertificate(files.permissions_ca);
  if (!permissions_ca.ok()) return permissions_ca.status();
  auto crl = internal::ReadCrl(files.crl);
  if (!crl.ok()) return crl.status();
  auto cert = internal::ReadCertificate(files.certificate);
  if (!cert.ok()) return cert.status();
  const Status chain = internal::VerifyCertificate(cert->get(), identity_ca->get(), crl->get());
  if (!chain.ok()) {
    return InvalidArgument(fmt::format("{}: certificate of robot {} refused: {}", files.certificate.string(),
                                       robot, chain.message()));
  }
  CMAP_RETURN_IF_ERROR(CheckSigned(files.governance, permissions_ca->get()));
  return CheckSigned(files.permissions, permissions_ca->get());
}

StatusOr<std::array<std::uint8_t, 32>> RobotSubjectDigest(const fs::path& keystore, RobotId own,
                                                          RobotId robot) {
  auto cert = internal::ReadCertificate(EnclaveFilesOf(keystore, own).certificate);
  if (!cert.ok()) return cert.status();
  X509_NAME* subject = X509_NAME_dup(X509_get_subject_name(cert->get()));
  const int cn = X509_NAME_get_index_by_NID(subject, NID_commonName, -1);
  const std::string common_name = RobotCommonName(robot);
  std::array<std::uint8_t, 32> digest{};
  unsigned int length = 0;
  // The CN is the last entry (SetSubject): removing it and appending the
  // other robot's keeps the DER order of the rest.
  bool ok = subject && cn >= 0 && cn == X509_NAME_entry_count(subject) - 1;
  if (ok) X509_NAME_ENTRY_free(X509_NAME_delete_entry(subject, cn));
  ok = ok && X509_NAME_add_entry_by_NID(subject, NID_commonName, MBSTRING_UTF8,
                                        reinterpret_cast<const unsigned char*>(common_name.c_str()), -1,
                                        -1, 0) == 1 &&
       X509_NAME_digest(subject, EVP_sha256(), digest.data(), &length) == 1 && length == digest.size();
  X509_NAME_free(subject);
  if (!ok) {
    return InvalidArgument(fmt::format("robot {}'s certificate has no trailing CN to derive others from", own));
  }
  return digest;
}

}  // namespace cmap::security
