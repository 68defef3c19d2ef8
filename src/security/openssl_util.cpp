#include "security/openssl_util.h"

#include <fmt/format.h>
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509v3.h>

#include <fstream>
#include <sstream>

namespace cmap::security::internal {
namespace {

struct BioFree {
  void operator()(BIO* p) const { BIO_free_all(p); }
};
using Bio = std::unique_ptr<BIO, BioFree>;

Status OpenSslFailure(const std::string& what) {
  return Internal(fmt::format("{}: {}", what, OpenSslErrors()));
}

std::string BioText(BIO* bio) {
  char* data = nullptr;
  const long size = BIO_get_mem_data(bio, &data);
  return size > 0 ? std::string(data, static_cast<size_t>(size)) : std::string();
}

Bio MemoryOf(const std::string& text) {
  return Bio(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
}

StatusOr<std::string> ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound(fmt::format("{}: cannot read", path.string()));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::time_t ToTimeT(TimePoint t) { return std::chrono::system_clock::to_time_t(t); }

// Adds extension `nid` with OpenSSL config text `value` (e.g. "critical,CA:TRUE").
bool AddExtension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer ? issuer : cert, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (!ext) return false;
  const bool added = X509_add_ext(cert, ext, -1) == 1;
  X509_EXTENSION_free(ext);
  return added;
}

bool SetRandomSerial(X509* cert) {
  BIGNUM* serial = BN_new();
  const bool ok = serial && BN_rand(serial, 63, BN_RAND_TOP_ANY, BN_RAND_BOTTOM_ANY) == 1 &&
                  BN_to_ASN1_INTEGER(serial, X509_get_serialNumber(cert)) != nullptr;
  BN_free(serial);
  return ok;
}

bool SetSubject(X509* cert, const CertificateRequest& request) {
  X509_NAME* name = X509_get_subject_name(cert);
  auto add = [name](const char* field, const std::string& value) {
    return X509_NAME_add_entry_by_txt(name, field, MBSTRING_UTF8,
                                      reinterpret_cast<const unsigned char*>(value.c_str()), -1, -1,
                                      0) == 1;
  };
  // O before CN: RobotSubjectDigest swaps the last entry, the CN.
  return add("O", request.organisation) && add("CN", request.common_name);
}

bool AddExtensions(X509* cert, X509* issuer, bool is_ca) {
  const bool basics =
      is_ca ? AddExtension(cert, issuer, NID_basic_constraints, "critical,CA:TRUE") &&
                  AddExtension(cert, issuer, NID_key_usage, "critical,digitalSignature,keyCertSign,cRLSign")
            : AddExtension(cert, issuer, NID_basic_constraints, "critical,CA:FALSE") &&
                  AddExtension(cert, issuer, NID_key_usage, "critical,digitalSignature,keyAgreement");
  return basics && AddExtension(cert, issuer, NID_subject_key_identifier, "hash") &&
         AddExtension(cert, issuer, NID_authority_key_identifier, "keyid:always");
}

}  // namespace

std::string OpenSslErrors() {
  std::string text;
  while (const unsigned long code = ERR_get_error()) {
    char buffer[256];
    ERR_error_string_n(code, buffer, sizeof buffer);
    if (!text.empty()) text += "; ";
    text += buffer;
  }
  return text.empty() ? "no OpenSSL error recorded" : text;
}

StatusOr<Key> NewP256Key() {
  Key key(EVP_EC_gen("P-256"));
  if (!key) return OpenSslFailure("cannot make an EC P-256 key");
  return key;
}

StatusOr<Certificate> IssueCertificate(const CertificateRequest& request, EVP_PKEY* subject_key,
                                       X509* issuer, EVP_PKEY* issuer_key) {
  Certificate cert(X509_new());
  const bool ok =
      cert && X509_set_version(cert.get(), 2) == 1 && SetRandomSerial(cert.get()) &&
      ASN1_TIME_set(X509_getm_notBefore(cert.get()), ToTimeT(request.not_before)) &&
      ASN1_TIME_set(X509_getm_notAfter(cert.get()), ToTimeT(request.not_after)) &&
      SetSubject(cert.get(), request) &&
      X509_set_issuer_name(cert.get(), X509_get_subject_name(issuer ? issuer : cert.get())) == 1 &&
      X509_set_pubkey(cert.get(), subject_key) == 1 &&
      AddExtensions(cert.get(), issuer, request.is_ca) &&
      X509_sign(cert.get(), issuer_key, EVP_sha256()) > 0;
  if (!ok) return OpenSslFailure(fmt::format("cannot issue the certificate of {}", request.common_name));
  return cert;
}

StatusOr<Crl> IssueCrl(X509* ca, EVP_PKEY* ca_key, X509_CRL* previous, X509* revoke,
                       TimePoint next_update) {
  Crl crl(X509_CRL_new());
  ASN1_TIME* now = ASN1_TIME_set(nullptr, std::time(nullptr));
  ASN1_TIME* next = ASN1_TIME_set(nullptr, ToTimeT(next_update));
  bool ok = crl && now && next && X509_CRL_set_version(crl.get(), 1) == 1 &&
            X509_CRL_set_issuer_name(crl.get(), X509_get_subject_name(ca)) == 1 &&
            X509_CRL_set1_lastUpdate(crl.get(), now) == 1 &&
            X509_CRL_set1_nextUpdate(crl.get(), next) == 1;
  STACK_OF(X509_REVOKED)* listed = previous ? X509_CRL_get_REVOKED(previous) : nullptr;
  for (int i = 0; ok && listed && i < sk_X509_REVOKED_num(listed); ++i) {
    ok = X509_CRL_add0_revoked(crl.get(), X509_REVOKED_dup(sk_X509_REVOKED_value(listed, i))) == 1;
  }
  if (ok && revoke) {
    X509_REVOKED* entry = X509_REVOKED_new();
    ok = entry && X509_REVOKED_set_serialNumber(entry, X509_get_serialNumber(revoke)) == 1 &&
         X509_REVOKED_set_revocationDate(entry, now) == 1 &&
         X509_CRL_add0_revoked(crl.get(), entry) == 1;
    if (!ok) X509_REVOKED_free(entry);
  }
  ok = ok && X509_CRL_sort(crl.get()) == 1 && X509_CRL_sign(crl.get(), ca_key, EVP_sha256()) > 0;
  ASN1_TIME_free(now);
  ASN1_TIME_free(next);
  if (!ok) return OpenSslFailure("cannot issue the CRL");
  return crl;
}

StatusOr<std::string> SignSmime(const std::string& text, X509* signer, EVP_PKEY* key) {
  constexpr int kFlags = PKCS7_DETACHED | PKCS7_TEXT;
  Bio content = MemoryOf(text);
  PKCS7* p7 = PKCS7_sign(signer, key, nullptr, content.get(), kFlags);
  if (!p7) return OpenSslFailure("cannot sign");
  Bio out(BIO_new(BIO_s_mem()));
  Bio again = MemoryOf(text);  // the detached part is written from a fresh copy
  const bool ok = SMIME_write_PKCS7(out.get(), p7, again.get(), kFlags) == 1;
  PKCS7_free(p7);
  if (!ok) return OpenSslFailure("cannot write S/MIME");
  return BioText(out.get());
}

Status VerifySmime(const std::string& smime, X509* ca) {
  Bio in = MemoryOf(smime);
  BIO* content = nullptr;
  PKCS7* p7 = SMIME_read_PKCS7(in.get(), &content);
  Bio content_owner(content);
  if (!p7) return OpenSslFailure("not an S/MIME document");
  X509_STORE* store = X509_STORE_new();
  const bool ok = store && X509_STORE_add_cert(store, ca) == 1 &&
                  PKCS7_verify(p7, nullptr, store, content, nullptr, PKCS7_TEXT) == 1;
  X509_STORE_free(store);
  PKCS7_free(p7);
  if (!ok) return OpenSslFailure("signature does not verify against the permissions CA");
  return Status::Ok();
}

Status VerifyCertificate(X509* cert, X509* ca, X509_CRL* crl) {
  X509_STORE* store = X509_STORE_new();
  X509_STORE_CTX* ctx = X509_STORE_CTX_new();
  bool ok = store && ctx && X509_STORE_add_cert(store, ca) == 1 &&
            (!crl || X509_STORE_add_crl(store, crl) == 1) &&
            X509_STORE_CTX_init(ctx, store, cert, nullptr) == 1;
  if (ok && crl) X509_STORE_CTX_set_flags(ctx, X509_V_FLAG_CRL_CHECK);
  std::string why;
  if (ok && X509_verify_cert(ctx) != 1) {
    ok = false;
    why = X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx));
  }
  X509_STORE_CTX_free(ctx);
  X509_STORE_free(store);
  if (!ok) return InvalidArgument(why.empty() ? OpenSslErrors() : why);
  return Status::Ok();
}

std::string Rfc2253Subject(X509* cert) {
  Bio out(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(out.get(), X509_get_subject_name(cert), 0, XN_FLAG_RFC2253 & ~ASN1_STRFLGS_ESC_MSB);
  return BioText(out.get());
}

std::string CertificatePem(X509* cert) {
  Bio out(BIO_new(BIO_s_mem()));
  PEM_write_bio_X509(out.get(), cert);
  return BioText(out.get());
}

std::string PrivateKeyPem(EVP_PKEY* key) {
  Bio out(BIO_new(BIO_s_mem()));
  PEM_write_bio_PrivateKey(out.get(), key, nullptr, nullptr, 0, nullptr, nullptr);
  return BioText(out.get());
}

std::string CrlPem(X509_CRL* crl) {
  Bio out(BIO_new(BIO_s_mem()));
  PEM_write_bio_X509_CRL(out.get(), crl);
  return BioText(out.get());
}

StatusOr<Certificate> ReadCertificate(const std::filesystem::path& path) {
  auto text = ReadText(path);
  if (!text.ok()) return text.status();
  Bio in = MemoryOf(*text);
  Certificate cert(PEM_read_bio_X509(in.get(), nullptr, nullptr, nullptr));
  if (!cert) return OpenSslFailure(fmt::format("{}: not a PEM certificate", path.string()));
  return cert;
}

StatusOr<Key> ReadPrivateKey(const std::filesystem::path& path) {
  auto text = ReadText(path);
  if (!text.ok()) return text.status();
  Bio in = MemoryOf(*text);
  Key key(PEM_read_bio_PrivateKey(in.get(), nullptr, nullptr, nullptr));
  if (!key) return OpenSslFailure(fmt::format("{}: not a PEM private key", path.string()));
  return key;
}

StatusOr<Crl> ReadCrl(const std::filesystem::path& path) {
  auto text = ReadText(path);
  if (!text.ok()) return text.status();
  Bio in = MemoryOf(*text);
  Crl crl(PEM_read_bio_X509_CRL(in.get(), nullptr, nullptr, nullptr));
  if (!crl) return OpenSslFailure(fmt::format("{}: not a PEM CRL", path.string()));
  return crl;
}

}  // namespace cmap::security::internal
