// DDS Security for airdrop's --secure mode: which files of a security folder
// (made by deploy/security/make_security.sh) one role uses, and the Fast DDS
// participant properties that turn the builtin plugins on with them:
// authentication PKI-DH, access control Access-Permissions, cryptography
// AES-GCM-GMAC (all compiled into Debian's libfastrtps 2.9).
//
// What the governance made by the script asks for (deploy/security/README.md):
// only participants with a certificate from the folder's CA join a domain;
// endpoint discovery and liveliness are encrypted; every topic's data is
// encrypted (payload only; RTPS headers and submessage metadata are not);
// each role may publish and subscribe only its own topics, in partitions
// "airdrop.*" (monitor: reads every airdrop/* topic, any partition, writes
// nothing). A Publisher/Subscriber must therefore name its partition: an
// endpoint of a process role outside "airdrop.*" (no partition included) is
// refused, i.e. create_datawriter/create_datareader returns nullptr.
//
// Thread-safety: plain functions over their arguments; safe to call from any
// thread (DefaultSecurityDir reads the environment).
#pragma once

#include <array>
#include <string>
#include <string_view>

namespace eprosima::fastdds::dds {
class DomainParticipantQos;
}  // namespace eprosima::fastdds::dds

namespace airdrop::dds {

// The roles make_security.sh makes an identity and permissions for.
inline constexpr std::array<std::string_view, 4> kSecurityRoles{"replay", "learner", "actor",
                                                                "monitor"};

// Whether `role` is one of kSecurityRoles.
bool IsSecurityRole(std::string_view role);

// The files of one role's identity in a security folder made by
// make_security.sh: absolute paths (as given, made absolute against the
// current directory).
struct SecurityFiles {
  std::string ca;           // ca.pem: identity CA and permissions CA
  std::string certificate;  // <role>.pem
  std::string private_key;  // <role>.key
  std::string governance;   // governance.p7s (signed by the CA)
  std::string permissions;  // permissions-<role>.p7s (signed by the CA)
};

// Checks that `dir` holds every file `role` (one of kSecurityRoles) needs and
// that each is a readable regular file. Throws std::runtime_error naming the
// unknown role, or the missing or unreadable file(s) and how to make them
// (deploy/security/make_security.sh --out <dir>). Does not check
// signatures or expiry: Fast DDS does, when the participant is created (and
// refuses to create it).
SecurityFiles ResolveSecurityFiles(const std::string& dir, const std::string& role);

// Adds to `qos` the dds.sec.* properties that enable PKI-DH authentication,
// Access-Permissions access control and AES-GCM-GMAC cryptography with
// `files` (replacing any dds.sec.* property `qos` already had). Creating the
// participant then fails (create_participant returns nullptr, with Fast DDS
// logging why) if a file is invalid: bad signature, expired, or signed by
// another CA.
void AddSecurityProperties(const SecurityFiles& files,
                           eprosima::fastdds::dds::DomainParticipantQos& qos);

// The default security folder: $AIRDROP_SECURITY_DIR if set and not empty,
// else <source tree>/deploy/security/pki (baked in at build time), the
// default output of make_security.sh.
std::string DefaultSecurityDir();

}  // namespace airdrop::dds
