// Internal to src/security: the few OpenSSL operations a keystore needs
// (EC P-256 keys, X.509 certificates and CRLs, S/MIME signatures), owning
// OpenSSL objects through unique_ptr. Every failure is a Status carrying
// OpenSSL's own error text.
#pragma once

#include <openssl/evp.h>
#include <openssl/x509.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>

#include "common/status.h"

namespace cmap::security::internal {

struct OpenSslFree {
  void operator()(EVP_PKEY* p) const { EVP_PKEY_free(p); }
  void operator()(X509* p) const { X509_free(p); }
  void operator()(X509_CRL* p) const { X509_CRL_free(p); }
};
using Key = std::unique_ptr<EVP_PKEY, OpenSslFree>;
using Certificate = std::unique_ptr<X509, OpenSslFree>;
using Crl = std::unique_ptr<X509_CRL, OpenSslFree>;
using TimePoint = std::chrono::system_clock::time_point;

StatusOr<Key> NewP256Key();

struct CertificateRequest {
  std::string common_name;
  std::string organisation;
  TimePoint not_before;
  TimePoint not_after;
  bool is_ca = false;
};

// Issues a certificate for `subject_key`, signed (ECDSA-SHA256) by
// `issuer_key`; `issuer` null makes it self-signed. A random 63-bit serial.
StatusOr<Certificate> IssueCertificate(const CertificateRequest& request, EVP_PKEY* subject_key,
                                       X509* issuer, EVP_PKEY* issuer_key);

// A CRL of `ca` listing `previous`'s entries plus `revoke` (may be null),
// valid until `next_update`.
StatusOr<Crl> IssueCrl(X509* ca, EVP_PKEY* ca_key, X509_CRL* previous, X509* revoke,
                       TimePoint next_update);

// `text` signed by `signer` as S/MIME (detached, text): `openssl smime
// -sign -text` output.
StatusOr<std::string> SignSmime(const std::string& text, X509* signer, EVP_PKEY* key);
// Fails unless `smime` is signed by a certificate `ca` issued (or is).
Status VerifySmime(const std::string& smime, X509* ca);

// Fails unless `cert` chains to `ca`, is valid now and is not in `crl`
// (may be null).
Status VerifyCertificate(X509* cert, X509* ca, X509_CRL* crl);

std::string Rfc2253Subject(X509* cert);

std::string CertificatePem(X509* cert);
std::string PrivateKeyPem(EVP_PKEY* key);
std::string CrlPem(X509_CRL* crl);
StatusOr<Certificate> ReadCertificate(const std::filesystem::path& path);
StatusOr<Key> ReadPrivateKey(const std::filesystem::path& path);
StatusOr<Crl> ReadCrl(const std::filesystem::path& path);

// OpenSSL's queued errors as one line (and clears the queue).
std::string OpenSslErrors();

}  // namespace cmap::security::internal
