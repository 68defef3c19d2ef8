// The keystore as the openssl tool (an implementation CMAP did not write)
// judges it: certificates chain to the identity CA and not the permissions
// CA, documents verify against the permissions CA only, revocation and
// expiry are seen, private keys are private.
#include "security/keystore.h"

#include <gtest/gtest.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include <cstdio>
#include <fstream>
#include <memory>

#include "test_paths.h"

namespace cmap::security {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::system_clock;

KeystoreOptions TeamOf(std::vector<RobotId> robots) {
  KeystoreOptions o;
  o.robots = std::move(robots);
  o.topics = {"cmap/peer_status", "cmap/separators"};
  o.domain_id_min = 10;
  o.domain_id_max = 20;
  return o;
}

// Runs `command` in a shell; its exit status and merged output.
std::pair<int, std::string> Shell(const std::string& command) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen((command + " 2>&1").c_str(), "r"), ::pclose);
  std::string output;
  char buffer[512];
  while (pipe && std::fgets(buffer, sizeof buffer, pipe.get())) output += buffer;
  const int status = pipe ? ::pclose(pipe.release()) : -1;
  return {WEXITSTATUS(status), output};
}

std::string Q(const fs::path& p) { return "'" + p.string() + "'"; }

int VerifyCertificate(const fs::path& ca, const fs::path& cert, const fs::path& crl = {}) {
  std::string command = "openssl verify -CAfile " + Q(ca);
  if (!crl.empty()) command += " -crl_check -CRLfile " + Q(crl);
  return Shell(command + " " + Q(cert)).first;
}

int VerifySigned(const fs::path& ca, const fs::path& p7s) {
  return Shell("openssl smime -verify -text -in " + Q(p7s) + " -CAfile " + Q(ca) + " -out /dev/null").first;
}

std::string Subject(const fs::path& cert) {
  return Shell("openssl x509 -noout -subject -nameopt RFC2253 -in " + Q(cert)).second;
}

class Keystore : public ::testing::Test {
 protected:
  testing::ScratchDir scratch{"cmap_keystore"};
  fs::path dir = scratch.path() / "keys";
};

TEST_F(Keystore, CertificatesChainToTheIdentityCaOnly) {
  ASSERT_TRUE(CreateKeystore(dir, TeamOf({0, 3})).ok());
  for (RobotId robot : {0, 3}) {
    const EnclaveFiles f = EnclaveFilesOf(dir, robot);
    EXPECT_EQ(VerifyCertificate(f.identity_ca, f.certificate, f.crl), 0) << robot;
    EXPECT_NE(VerifyCertificate(f.permissions_ca, f.certificate), 0) << "the two CAs must differ";
    EXPECT_EQ(Subject(f.certificate), "subject=CN=cmap-peer/" + std::to_string(robot) + ",O=CMAP team\n");
    EXPECT_TRUE(CheckEnclave(dir, robot).ok()) << CheckEnclave(dir, robot).ToString();
  }
  EXPECT_FALSE(fs::exists(EnclaveFilesOf(dir, 1).certificate));
}

TEST_F(Keystore, DocumentsVerifyAgainstThePermissionsCaOnly) {
  ASSERT_TRUE(CreateKeystore(dir, TeamOf({2})).ok());
  const EnclaveFiles f = EnclaveFilesOf(dir, 2);
  EXPECT_EQ(VerifySigned(f.permissions_ca, f.governance), 0);
  EXPECT_EQ(VerifySigned(f.permissions_ca, f.permissions), 0);
  EXPECT_NE(VerifySigned(f.identity_ca, f.permissions), 0);
  std::ifstream xml(fs::path(f.permissions).replace_extension(".xml"));
  const std::string text((std::istreambuf_iterator<char>(xml)), {});
  EXPECT_NE(text.find("<subject_name>CN=cmap-peer/2,O=CMAP team</subject_name>"), std::string::npos);
  EXPECT_NE(text.find("<min>10</min><max>20</max>"), std::string::npos);
  EXPECT_NE(text.find("<topic>cmap/separators</topic>"), std::string::npos);
  EXPECT_NE(text.find("<default>DENY</default>"), std::string::npos);
}

TEST_F(Keystore, ATamperedPermissionsDocumentIsRefused) {
  ASSERT_TRUE(CreateKeystore(dir, TeamOf({1})).ok());
  const fs::path p7s = EnclaveFilesOf(dir, 1).permissions;
  std::ifstream in(p7s);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const auto at = text.find("cmap/separators");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 15, "cmap/*         ");
  std::ofstream(p7s) << text;
  const Status checked = CheckEnclave(dir, 1);
  EXPECT_FALSE(checked.ok());
  EXPECT_NE(checked.message().find("permissions.p7s"), std::string::npos) << checked.message();
}

TEST_F(Keystore, ARevokedCertificateFailsTheCrlCheck) {
  ASSERT_TRUE(CreateKeystore(dir, TeamOf({0, 1})).ok());
  ASSERT_TRUE(RevokeEnclave(dir, 1).ok());
  const EnclaveFiles revoked = EnclaveFilesOf(dir, 1);
  const EnclaveFiles kept = EnclaveFilesOf(dir, 0);
  EXPECT_NE(VerifyCertificate(revoked.identity_ca, revoked.certificate, revoked.crl), 0);
  EXPECT_EQ(VerifyCertificate(kept.identity_ca, kept.certificate, kept.crl), 0);
  const Status checked = CheckEnclave(dir, 1);
  EXPECT_FALSE(checked.ok());
  EXPECT_NE(checked.message().find("revoked"), std::string::npos) << checked.message();
  ASSERT_TRUE(RevokeEnclave(dir, 0).ok());  // the CRL keeps its earlier entries
  EXPECT_NE(VerifyCertificate(revoked.identity_ca, revoked.certificate, revoked.crl), 0);
}

TEST_F(Keystore, AnExpiredCertificateIsRefusedBeforeDdsSeesIt) {
  ASSERT_TRUE(CreateKeystore(dir, TeamOf({0})).ok());
  const auto now = Clock::now();
  ASSERT_TRUE(AddEnclave(dir, {4, {"cmap/peer_status"}, {}, now - std::chrono::hours(48),
                               now - std::chrono::hours(24)}).ok());
  const EnclaveFiles f = EnclaveFilesOf(dir, 4);
  EXPECT_NE(VerifyCertificate(f.identity_ca, f.certificate), 0);
  const Status checked = CheckEnclave(dir, 4);
  EXPECT_FALSE(checked.ok());
  EXPECT_NE(checked.message().find("expired"), std::string::npos) << checked.message();
}

TEST_F(Keystore, PrivateKeysAreReadableByTheirOwnerOnly) {
  ASSERT_TRUE(CreateKeystore(dir, TeamOf({0})).ok());
  for (const fs::path& key : {dir / "private" / "identity_ca.key.pem", dir / "private" / "permissions_ca.key.pem",
                              EnclaveFilesOf(dir, 0).private_key}) {
    const fs::perms p = fs::status(key).permissions();
    EXPECT_EQ(p & (fs::perms::group_all | fs::perms::others_all), fs::perms::none) << key;
    EXPECT_EQ(Shell("openssl pkey -noout -in " + Q(key)).first, 0) << key;
  }
}

TEST_F(Keystore, AnExistingKeystoreIsNeverOverwritten) {
  ASSERT_TRUE(CreateKeystore(dir, TeamOf({0})).ok());
  const Status again = CreateKeystore(dir, TeamOf({0}));
  EXPECT_EQ(again.code(), StatusCode::kFailedPrecondition);
  KeystoreOptions bad = TeamOf({0});
  bad.robots = {kMaxRobots};
  EXPECT_EQ(CreateKeystore(scratch.path() / "other", bad).code(), StatusCode::kInvalidArgument);
}

// The digest a peer predicts for another robot equals that of the other
// robot's real certificate subject (what DDS Security hashes into its GUID).
TEST_F(Keystore, SubjectDigestOfAnotherRobotMatchesItsCertificate) {
  ASSERT_TRUE(CreateKeystore(dir, TeamOf({1, 12})).ok());
  auto predicted = RobotSubjectDigest(dir, 1, 12);
  ASSERT_TRUE(predicted.ok()) << predicted.status().ToString();
  FILE* file = std::fopen(EnclaveFilesOf(dir, 12).certificate.c_str(), "r");
  ASSERT_NE(file, nullptr);
  X509* cert = PEM_read_X509(file, nullptr, nullptr, nullptr);
  std::fclose(file);
  ASSERT_NE(cert, nullptr);
  std::array<std::uint8_t, 32> actual{};
  unsigned int length = 0;
  ASSERT_EQ(X509_NAME_digest(X509_get_subject_name(cert), EVP_sha256(), actual.data(), &length), 1);
  X509_free(cert);
  EXPECT_EQ(*predicted, actual);
  auto other = RobotSubjectDigest(dir, 1, 2);
  ASSERT_TRUE(other.ok());
  EXPECT_NE(*other, actual);
}

// `cmap keys` end to end: a team from a shipped scenario, then a revocation.
TEST_F(Keystore, TheKeysCommandMakesATeamsKeystoreAndRevokes) {
  const std::string cmap = fs::absolute(testing::CmapBinary()).string();
  const auto made = Shell("cd " + Q(testing::SourceDir()) + " && " + cmap + " keys --out " + Q(dir) +
                          " --team configs/scenarios/lunar_team.yaml");
  ASSERT_EQ(made.first, 0) << made.second;
  for (RobotId robot : {1, 2, 3}) EXPECT_TRUE(CheckEnclave(dir, robot).ok()) << robot;
  EXPECT_NE(Shell(cmap + " keys --out " + Q(dir) + " --robots 1").first, 0) << "overwrote a keystore";
  ASSERT_EQ(Shell(cmap + " keys --out " + Q(dir) + " --revoke 2").first, 0);
  EXPECT_FALSE(CheckEnclave(dir, 2).ok());
  EXPECT_TRUE(CheckEnclave(dir, 3).ok());
  EXPECT_EQ(Shell(cmap + " keys --out " + Q(scratch.path() / "x")).first, 2) << "no team given";
}

}  // namespace
}  // namespace cmap::security
