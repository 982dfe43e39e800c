#include "common/dds/security.h"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <filesystem>
#include <stdexcept>
#include <system_error>
#include <utility>
#include <vector>

#ifndef AIRDROP_SOURCE_DIR
#error "AIRDROP_SOURCE_DIR must be defined by the build (common/dds/CMakeLists.txt)"
#endif

namespace airdrop::dds {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kMakeScript = "deploy/security/make_security.sh";

// Why `path` cannot be used as an input file, or "" if it can.
std::string FileProblem(const fs::path& path) {
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (error || !fs::exists(status)) return "missing";
  if (!fs::is_regular_file(status)) return "not a regular file";
  if (::access(path.c_str(), R_OK) != 0) return "not readable";
  return {};
}

std::string FileUri(const std::string& path) { return "file://" + path; }

}  // namespace

bool IsSecurityRole(std::string_view role) {
  return std::find(kSecurityRoles.begin(), kSecurityRoles.end(), role) != kSecurityRoles.end();
}

SecurityFiles ResolveSecurityFiles(const std::string& dir, const std::string& role) {
  if (!IsSecurityRole(role)) {
    std::string roles;
    for (std::string_view known : kSecurityRoles) {
      if (!roles.empty()) roles += '|';
      roles += known;
    }
    throw std::runtime_error("airdrop::dds: unknown security role '" + role + "' (expected " +
                             roles + ")");
  }
  if (dir.empty()) {
    throw std::runtime_error(
        "airdrop::dds: no security directory given (set AIRDROP_SECURITY_DIR or make one with " +
        std::string(kMakeScript) + ")");
  }
  std::error_code error;
  fs::path base = fs::absolute(fs::path(dir), error);
  if (error) base = fs::path(dir);
  base = base.lexically_normal();

  SecurityFiles files;
  const std::pair<std::string*, std::string> wanted[] = {
      {&files.ca, "ca.pem"},
      {&files.certificate, role + ".pem"},
      {&files.private_key, role + ".key"},
      {&files.governance, "governance.p7s"},
      {&files.permissions, "permissions-" + role + ".p7s"},
  };
  std::string problems;
  for (const auto& [field, name] : wanted) {
    const fs::path path = base / name;
    *field = path.string();
    if (const std::string problem = FileProblem(path); !problem.empty()) {
      if (!problems.empty()) problems += ", ";
      problems += '\'';
      problems += path.string();
      problems += "' (";
      problems += problem;
      problems += ')';
    }
  }
  if (!problems.empty()) {
    throw std::runtime_error("airdrop::dds: security directory '" + base.string() +
                             "' lacks what role '" + role + "' needs: " + problems +
                             ". Make the files with " + std::string(kMakeScript) + " --out '" +
                             base.string() + "'");
  }
  return files;
}

void AddSecurityProperties(const SecurityFiles& files,
                           eprosima::fastdds::dds::DomainParticipantQos& qos) {
  std::vector<eprosima::fastrtps::rtps::Property>& properties = qos.properties().properties();
  properties.erase(std::remove_if(properties.begin(), properties.end(),
                                  [](const eprosima::fastrtps::rtps::Property& property) {
                                    return property.name().rfind("dds.sec.", 0) == 0;
                                  }),
                   properties.end());
  const std::pair<const char*, std::string> added[] = {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", FileUri(files.ca)},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", FileUri(files.certificate)},
      {"dds.sec.auth.builtin.PKI-DH.private_key", FileUri(files.private_key)},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", FileUri(files.ca)},
      {"dds.sec.access.builtin.Access-Permissions.governance", FileUri(files.governance)},
      {"dds.sec.access.builtin.Access-Permissions.permissions", FileUri(files.permissions)},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
  for (const auto& [name, value] : added) {
    properties.emplace_back(name, value);
  }
}

std::string DefaultSecurityDir() {
  if (const char* env = std::getenv("AIRDROP_SECURITY_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  return (fs::path(AIRDROP_SOURCE_DIR) / "deploy" / "security" / "pki").lexically_normal().string();
}

}  // namespace airdrop::dds
