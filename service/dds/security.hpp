#pragma once
/// DDS Security for every wbe participant (docs/security.md): the six files of the builtin
/// plugins in one directory (`--security DIR`, dds.security.dir), checked before Cyclone sees
/// them so that a missing, expired or mismatched file is an error naming it, then passed to
/// Cyclone as participant QoS properties (dds.sec.*).
///
/// Everything here is setup code: it allocates and throws SecurityError.

#include <dds/dds.h>

#include <filesystem>
#include <string>

#include "service/dds/dds.hpp"

namespace wbe::service::dds {

/// A security directory that cannot be used; the message names the file and the reason.
class SecurityError : public DdsError {
 public:
  using DdsError::DdsError;
};

/// The files of one identity, as the builtin authentication and access-control plugins want.
struct SecurityFiles {
  std::filesystem::path identity_ca;     ///< identity_ca.pem: the CA of every identity
  std::filesystem::path identity;        ///< identity.pem: this participant's certificate
  std::filesystem::path identity_key;    ///< identity_key.pem: its private key (unencrypted)
  std::filesystem::path permissions_ca;  ///< permissions_ca.pem: signer of the two documents
  std::filesystem::path governance;      ///< governance.p7s: the domain's protection rules
  std::filesystem::path permissions;     ///< permissions.p7s: what this identity may do
  std::string subject;                   ///< identity.pem's subject, RFC 2253 ("CN=...,O=...")
};

/// Setup: checks `dir` and returns its files. Throws SecurityError naming the file when one is
/// missing or unreadable, a certificate is expired or not yet valid, identity.pem is not
/// signed by identity_ca.pem, identity_key.pem is not identity.pem's key, a document is not
/// signed by permissions_ca.pem, or permissions.p7s has no grant for identity.pem's subject
/// (or that grant's validity has ended).
SecurityFiles CheckSecurityDir(const std::filesystem::path& dir);

/// Setup: where Cyclone's builtin plugins are (libdds_security_{auth,ac,crypto}.so); throws
/// SecurityError naming the places searched when they are not installed.
std::filesystem::path SecurityPluginDir();

/// Setup: sets the dds.sec.* properties of the builtin plugins on a participant QoS.
void SetSecurityQos(dds_qos_t* qos, const SecurityFiles& files);

}  // namespace wbe::service::dds
