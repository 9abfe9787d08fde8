#include "service/dds/security.hpp"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <ctime>
#include <memory>
#include <string_view>
#include <system_error>
#include <vector>

#ifndef WBE_DDS_SECURITY_PLUGIN_DIR
#define WBE_DDS_SECURITY_PLUGIN_DIR ""
#endif

namespace wbe::service::dds {

namespace {

namespace fs = std::filesystem;

struct BioFree {
  void operator()(BIO* b) const { BIO_free(b); }
};
struct X509Free {
  void operator()(X509* x) const { X509_free(x); }
};
struct KeyFree {
  void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};
struct Pkcs7Free {
  void operator()(PKCS7* p) const { PKCS7_free(p); }
};
struct StoreFree {
  void operator()(X509_STORE* s) const { X509_STORE_free(s); }
};
struct StoreCtxFree {
  void operator()(X509_STORE_CTX* s) const { X509_STORE_CTX_free(s); }
};
using BioPtr = std::unique_ptr<BIO, BioFree>;
using X509Ptr = std::unique_ptr<X509, X509Free>;
using KeyPtr = std::unique_ptr<EVP_PKEY, KeyFree>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Pkcs7Free>;

/// The first OpenSSL error on this thread's queue, cleared ("" when there is none).
std::string OpenSslReason() {
  const unsigned long code = ERR_get_error();
  ERR_clear_error();
  if (code == 0) {
    return "";
  }
  char text[256];
  ERR_error_string_n(code, text, sizeof text);
  return std::string(": ") + text;
}

[[noreturn]] void Fail(const fs::path& file, const std::string& why) {
  throw SecurityError("DDS security: " + file.string() + ": " + why);
}

/// Opens `file` for reading, failing with its name when it is missing or unreadable.
BioPtr Open(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) {
    Fail(file, "missing (a security directory holds identity_ca.pem, identity.pem, "
               "identity_key.pem, permissions_ca.pem, governance.p7s, permissions.p7s; "
               "scripts/make_pki.sh writes a demo set)");
  }
  if (!fs::is_regular_file(file, ec)) {
    Fail(file, "not a regular file");
  }
  BioPtr bio(BIO_new_file(file.c_str(), "r"));
  if (!bio) {
    Fail(file, "cannot be read" + OpenSslReason());
  }
  return bio;
}

std::string TimeText(const ASN1_TIME* t) {
  BioPtr mem(BIO_new(BIO_s_mem()));
  ASN1_TIME_print(mem.get(), t);
  char* data = nullptr;
  const long n = BIO_get_mem_data(mem.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

std::string Subject(const X509* cert) {
  BioPtr mem(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(mem.get(), X509_get_subject_name(cert), 0, XN_FLAG_RFC2253);
  char* data = nullptr;
  const long n = BIO_get_mem_data(mem.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

/// Reads a PEM certificate and checks that it is valid now.
X509Ptr ReadCertificate(const fs::path& file) {
  BioPtr bio = Open(file);
  X509Ptr cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!cert) {
    Fail(file, "not a PEM certificate" + OpenSslReason());
  }
  if (X509_cmp_current_time(X509_get0_notBefore(cert.get())) >= 0) {
    Fail(file, "certificate '" + Subject(cert.get()) + "' is not valid before " +
                   TimeText(X509_get0_notBefore(cert.get())));
  }
  if (X509_cmp_current_time(X509_get0_notAfter(cert.get())) <= 0) {
    Fail(file, "certificate '" + Subject(cert.get()) + "' expired on " +
                   TimeText(X509_get0_notAfter(cert.get())));
  }
  return cert;
}

/// A password callback that refuses: an encrypted key is an error, never a prompt.
int NoPassword(char* /*buf*/, int /*size*/, int /*rwflag*/, void* /*u*/) { return -1; }

KeyPtr ReadKey(const fs::path& file) {
  BioPtr bio = Open(file);
  KeyPtr key(PEM_read_bio_PrivateKey(bio.get(), nullptr, NoPassword, nullptr));
  if (!key) {
    Fail(file, "not an unencrypted PEM private key" + OpenSslReason());
  }
  return key;
}

/// Checks that `cert` is signed by `ca` (a one-level chain, as the builtin plugin wants).
void CheckIssuedBy(const X509Ptr& cert, const fs::path& cert_file, const X509Ptr& ca,
                   const fs::path& ca_file) {
  std::unique_ptr<X509_STORE, StoreFree> store(X509_STORE_new());
  std::unique_ptr<X509_STORE_CTX, StoreCtxFree> ctx(X509_STORE_CTX_new());
  if (!store || !ctx || X509_STORE_add_cert(store.get(), ca.get()) != 1 ||
      X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr) != 1) {
    Fail(cert_file, "cannot set up the certificate check" + OpenSslReason());
  }
  if (X509_verify_cert(ctx.get()) != 1) {
    const int err = X509_STORE_CTX_get_error(ctx.get());
    ERR_clear_error();
    Fail(cert_file, "certificate '" + Subject(cert.get()) + "' is not issued by " +
                        ca_file.string() + " ('" + Subject(ca.get()) +
                        "'): " + X509_verify_cert_error_string(err));
  }
}

/// Checks that an S/MIME document is signed by the permissions CA; returns its text.
std::string ReadSigned(const fs::path& file, const X509Ptr& ca, const fs::path& ca_file) {
  BioPtr bio = Open(file);
  BIO* content = nullptr;
  Pkcs7Ptr p7(SMIME_read_PKCS7(bio.get(), &content));
  const BioPtr content_owner(content);
  if (!p7) {
    Fail(file, "not an S/MIME signed document (sign it with openssl smime -sign)" +
                   OpenSslReason());
  }
  std::unique_ptr<X509_STORE, StoreFree> store(X509_STORE_new());
  if (!store || X509_STORE_add_cert(store.get(), ca.get()) != 1) {
    Fail(file, "cannot set up the signature check" + OpenSslReason());
  }
  BioPtr out(BIO_new(BIO_s_mem()));
  // As Cyclone 0.10.2's access-control plugin does: the signer's chain must end at the
  // permissions CA and suit S/MIME signing (a CA without digitalSignature does not).
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1) {
    Fail(file, "not signed by " + ca_file.string() + " ('" + Subject(ca.get()) + "')" +
                   OpenSslReason());
  }
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

/// The text between <tag ...> (attributes allowed) and </tag> at or after `from`; a null view
/// when there is none. `*end`: just after the closing tag.
std::string_view Element(std::string_view text, std::string_view tag, std::size_t from,
                         std::size_t* end) {
  const std::string open = "<" + std::string(tag);
  const std::string close = "</" + std::string(tag) + ">";
  std::size_t a = text.find(open, from);
  while (a != std::string_view::npos && a + open.size() < text.size() &&
         text[a + open.size()] != '>' && text[a + open.size()] != ' ' &&
         text[a + open.size()] != '\t' && text[a + open.size()] != '\n') {
    a = text.find(open, a + 1);  // a longer tag name ("<grants")
  }
  if (a == std::string_view::npos) {
    return {};
  }
  const std::size_t body = text.find('>', a);
  const std::size_t b = body == std::string_view::npos ? body : text.find(close, body + 1);
  if (b == std::string_view::npos) {
    return {};
  }
  *end = b + close.size();
  return text.substr(body + 1, b - body - 1);
}

/// Seconds since the epoch of an xs:dateTime "YYYY-MM-DDThh:mm:ss" (UTC); -1 when malformed.
long long ParseDateTime(std::string_view s) {
  std::tm tm{};
  const std::string text(s.substr(0, 19));
  if (text.size() != 19 || strptime(text.c_str(), "%Y-%m-%dT%H:%M:%S", &tm) == nullptr) {
    return -1;
  }
  return static_cast<long long>(timegm(&tm));
}

/// Checks that permissions.p7s grants something to `subject` and that the grant is valid now.
void CheckGrant(const std::string& permissions, const fs::path& file, const std::string& subject,
                const fs::path& identity_file) {
  std::size_t at = 0;
  std::size_t end = 0;
  for (;;) {
    const std::string_view grant = Element(permissions, "grant", at, &end);
    if (grant.data() == nullptr) {
      Fail(file, "no grant for subject '" + subject + "' of " + identity_file.string() +
                     " (the permissions are for another identity)");
    }
    at = end;
    std::size_t e = 0;
    const std::string_view name = Element(grant, "subject_name", 0, &e);
    if (name != subject) {
      continue;
    }
    const std::string_view not_after = Element(grant, "not_after", 0, &e);
    const long long t = ParseDateTime(not_after);
    if (t >= 0 && t <= static_cast<long long>(std::time(nullptr))) {
      Fail(file, "the grant for '" + subject + "' expired on " + std::string(not_after));
    }
    const std::string_view not_before = Element(grant, "not_before", 0, &e);
    const long long t0 = ParseDateTime(not_before);
    if (t0 > static_cast<long long>(std::time(nullptr))) {
      Fail(file, "the grant for '" + subject + "' is not valid before " +
                     std::string(not_before));
    }
    return;
  }
}

std::string FileUri(const fs::path& p) {
  return "file:" + fs::absolute(p).lexically_normal().string();
}

}  // namespace

SecurityFiles CheckSecurityDir(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw SecurityError("DDS security: " + dir.string() +
                        ": not a directory (--security DIR / dds.security.dir names a "
                        "directory; scripts/make_pki.sh OUT writes demo ones)");
  }
  SecurityFiles f;
  f.identity_ca = dir / "identity_ca.pem";
  f.identity = dir / "identity.pem";
  f.identity_key = dir / "identity_key.pem";
  f.permissions_ca = dir / "permissions_ca.pem";
  f.governance = dir / "governance.p7s";
  f.permissions = dir / "permissions.p7s";

  const X509Ptr identity_ca = ReadCertificate(f.identity_ca);
  const X509Ptr identity = ReadCertificate(f.identity);
  CheckIssuedBy(identity, f.identity, identity_ca, f.identity_ca);
  const KeyPtr key = ReadKey(f.identity_key);
  if (X509_check_private_key(identity.get(), key.get()) != 1) {
    ERR_clear_error();
    Fail(f.identity_key, "is not the private key of " + f.identity.string() + " ('" +
                             Subject(identity.get()) + "')");
  }
  f.subject = Subject(identity.get());
  const X509Ptr permissions_ca = ReadCertificate(f.permissions_ca);
  const std::string governance = ReadSigned(f.governance, permissions_ca, f.permissions_ca);
  if (governance.find("<domain_access_rules>") == std::string::npos) {
    Fail(f.governance, "has no <domain_access_rules> (is it a governance document?)");
  }
  const std::string permissions = ReadSigned(f.permissions, permissions_ca, f.permissions_ca);
  CheckGrant(permissions, f.permissions, f.subject, f.identity);
  return f;
}

fs::path SecurityPluginDir() {
  std::vector<fs::path> candidates;
  const std::string built_in = WBE_DDS_SECURITY_PLUGIN_DIR;
  if (!built_in.empty()) {
    candidates.emplace_back(built_in);
  }
  // Debian 12 puts them in a private directory beside libddsc; upstream builds beside libddsc.
  for (const char* d :
       {"/usr/lib/x86_64-linux-gnu/libddsc0debian", "/usr/lib/aarch64-linux-gnu/libddsc0debian",
        "/usr/lib/x86_64-linux-gnu", "/usr/local/lib", "/usr/lib"}) {
    candidates.emplace_back(d);
  }
  std::string searched;
  for (const fs::path& d : candidates) {
    std::error_code ec;
    if (fs::exists(d / "libdds_security_auth.so", ec) &&
        fs::exists(d / "libdds_security_ac.so", ec) &&
        fs::exists(d / "libdds_security_crypto.so", ec)) {
      return d;
    }
    searched += (searched.empty() ? "" : ", ") + d.string();
  }
  throw SecurityError(
      "DDS security: Cyclone's builtin plugins (libdds_security_auth.so, libdds_security_ac.so, "
      "libdds_security_crypto.so) are not in any of: " + searched +
      " (Debian: apt-get install libddsc0debian)");
}

void SetSecurityQos(dds_qos_t* qos, const SecurityFiles& f) {
  const fs::path plugins = SecurityPluginDir();
  struct Plugin {
    const char* key;
    const char* library;
    const char* init;
    const char* finalize;
  };
  for (const Plugin& p : {Plugin{"auth", "libdds_security_auth.so", "init_authentication",
                                 "finalize_authentication"},
                          Plugin{"crypto", "libdds_security_crypto.so", "init_crypto",
                                 "finalize_crypto"},
                          Plugin{"access", "libdds_security_ac.so", "init_access_control",
                                 "finalize_access_control"}}) {
    const std::string prefix = std::string("dds.sec.") + p.key + ".library.";
    dds_qset_prop(qos, (prefix + "path").c_str(), (plugins / p.library).c_str());
    dds_qset_prop(qos, (prefix + "init").c_str(), p.init);
    dds_qset_prop(qos, (prefix + "finalize").c_str(), p.finalize);
  }
  dds_qset_prop(qos, "dds.sec.auth.identity_ca", FileUri(f.identity_ca).c_str());
  dds_qset_prop(qos, "dds.sec.auth.identity_certificate", FileUri(f.identity).c_str());
  dds_qset_prop(qos, "dds.sec.auth.private_key", FileUri(f.identity_key).c_str());
  dds_qset_prop(qos, "dds.sec.access.permissions_ca", FileUri(f.permissions_ca).c_str());
  dds_qset_prop(qos, "dds.sec.access.governance", FileUri(f.governance).c_str());
  dds_qset_prop(qos, "dds.sec.access.permissions", FileUri(f.permissions).c_str());
}

}  // namespace wbe::service::dds
