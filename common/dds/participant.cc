#include "common/dds/participant.h"

#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/qos/TopicQos.hpp>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <system_error>
#include <utility>
#include <vector>

#include "common/base/status.h"
#include "common/dds/network.h"
#include "common/dds/security.h"
#include "common/dds/topics.h"
#include "common/runtime/incarnation.h"

#ifndef AIRDROP_SOURCE_QOS_FILE
#error "AIRDROP_SOURCE_QOS_FILE must be defined by the build (common/dds/CMakeLists.txt)"
#endif

namespace airdrop::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

bool IsRegularFile(const std::filesystem::path& path) {
  std::error_code error;
  return std::filesystem::is_regular_file(path, error);
}

std::filesystem::path ExecutableDir() {
  std::error_code error;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  return error ? std::filesystem::path() : exe.parent_path();
}

// Fast DDS keeps loaded profiles in a process-wide registry. A file is loaded
// once per process; loading it again would be harmless but noisy.
void LoadProfilesOnce(const std::string& path) {
  static Mutex mutex;
  static std::set<std::string> loaded GUARDED_BY(mutex);
  MutexLock lock(mutex);
  if (loaded.count(path) != 0) {
    return;
  }
  if (fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) !=
      ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("airdrop::dds: cannot load QoS profiles from XML file '" + path +
                             "' (missing, unreadable or not a valid Fast DDS profiles file)");
  }
  loaded.insert(path);
}

// Whether nothing on this host uses UDP port `port` (a bind succeeds).
bool UdpPortFree(int port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return true;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_ANY);
  const bool free = ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0;
  ::close(fd);
  return free;
}

// The participant id this process should take on `domain`: the lowest whose
// two unicast ports (RTPS default mapping: 7400 + 250 d + 10 + 2 p and + 11)
// are free and have no shared-memory port file in /dev/shm. Fast DDS's own
// choice looks at the UDP ports only: a process restarted after kill -9 then
// takes the dead one's id, and with it the dead one's shared-memory port,
// which the peers still hold mapped; their data never reaches the new
// process. -1 (let Fast DDS choose) if every id is taken.
int ChooseParticipantId(int domain) {
  constexpr int kMaxParticipantId = 119;  // 11 + 2 * 119 < 250: stays in the domain's port range
  for (int id = 0; id <= kMaxParticipantId; ++id) {
    const int metatraffic = 7400 + 250 * domain + 10 + 2 * id;
    bool free = true;
    for (int port : {metatraffic, metatraffic + 1}) {
      free = free && !std::filesystem::exists("/dev/shm/fastrtps_port" + std::to_string(port)) &&
             UdpPortFree(port);
    }
    if (free) return id;
  }
  return -1;
}

// Serialises the choice of participant id and the participant's creation
// among airdrop processes of one domain on this host (two processes starting
// together would otherwise pick the same free id).
class ParticipantIdLock {
 public:
  explicit ParticipantIdLock(int domain) {
    const std::string path = "/tmp/airdrop-dds-participant-ids-" + std::to_string(domain) + ".lock";
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd_ >= 0 && ::flock(fd_, LOCK_EX) != 0) {
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~ParticipantIdLock() {
    if (fd_ >= 0) ::close(fd_);  // releases the flock
  }
  ParticipantIdLock(const ParticipantIdLock&) = delete;
  ParticipantIdLock& operator=(const ParticipantIdLock&) = delete;

 private:
  int fd_ = -1;
};

constexpr const char* kRunIdProperty = "airdrop.run_id";
constexpr const char* kRoleProperty = "airdrop.role";
constexpr const char* kProcessProperty = "airdrop.process";
constexpr const char* kIncarnationProperty = "airdrop.incarnation";

ParticipantKey KeyOf(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) {
  ParticipantKey key;
  std::copy(std::begin(prefix.value), std::end(prefix.value), key.begin());
  return key;
}

}  // namespace

ParticipantOptions MemberOptions(const std::string& qos_file, const std::string& run_id,
                                 const std::string& role, const std::string& process,
                                 uint64_t incarnation, bool secure, const std::string& security_dir,
                                 const NetworkOptions& network) {
  ParticipantOptions o;
  o.qos_file = qos_file;
  o.run_id = run_id;
  o.role = role;
  o.process = process;
  o.incarnation = incarnation;
  if (secure) o.security_dir = security_dir.empty() ? DefaultSecurityDir() : security_dir;
  o.network = network;
  return o;
}

ParticipantOptions MemberOptions(const ProcessOptions& process, const std::string& role,
                                 const std::string& name, uint64_t incarnation) {
  return MemberOptions(process.qos_file, process.run_id, role, name, incarnation, process.secure,
                       process.security_dir, process.network);
}

std::string RunPartition(const std::string& run_id) { return "airdrop." + run_id; }

std::string RunIdError(const std::string& run_id) {
  return run_id.empty() ? "" : RunIdProblem(run_id);
}

// Feeds the roster from discovery. Fast DDS calls it from its own threads.
class Participant::Listener : public fdds::DomainParticipantListener {
 public:
  explicit Listener(RunRoster& roster) : roster_(roster) {}

  void on_participant_discovery(
      fdds::DomainParticipant*,
      eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    const ParticipantKey key = KeyOf(info.info.m_guid.guidPrefix);
    std::string line;
    switch (info.status) {
      case Info::DISCOVERED_PARTICIPANT:
      case Info::CHANGED_QOS_PARTICIPANT: {
        RunClaims claims;
        claims.name = info.info.m_participantName.to_string();
        for (const auto& property : info.info.m_properties) {
          const std::string name = property.first();
          if (name == kRunIdProperty) {
            claims.run_id = property.second();
          } else if (name == kRoleProperty) {
            claims.role = property.second();
          } else if (name == kProcessProperty) {
            claims.process = property.second();
          } else if (name == kIncarnationProperty) {
            claims.incarnation = std::strtoull(property.second().c_str(), nullptr, 16);
          }
        }
        line = roster_.Add(key, claims);
        if (!line.empty()) spdlog::warn("dds: {}", line);
        break;
      }
      case Info::REMOVED_PARTICIPANT:
      case Info::DROPPED_PARTICIPANT:
        line = roster_.Remove(key);
        if (!line.empty()) spdlog::info("dds: {}", line);
        break;
      default:
        break;
    }
  }

 private:
  RunRoster& roster_;
};

std::string ResolveQosFile(std::string_view explicit_path) {
  if (!explicit_path.empty()) {
    if (!IsRegularFile(explicit_path)) {
      throw std::runtime_error("airdrop::dds: QoS file '" + std::string(explicit_path) +
                               "' (given explicitly) does not exist");
    }
    return std::string(explicit_path);
  }
  if (const char* env = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE"); env && *env) {
    if (!IsRegularFile(env)) {
      throw std::runtime_error(std::string("airdrop::dds: QoS file '") + env +
                               "' (from FASTRTPS_DEFAULT_PROFILES_FILE) does not exist");
    }
    return env;
  }
  std::vector<std::filesystem::path> candidates;
  if (const std::filesystem::path dir = ExecutableDir(); !dir.empty()) {
    candidates.push_back(dir / ".." / "share" / "airdrop" / "qos" / "airdrop_qos.xml");
  }
  candidates.emplace_back(AIRDROP_SOURCE_QOS_FILE);
  std::string tried;
  for (const std::filesystem::path& candidate : candidates) {
    if (IsRegularFile(candidate)) {
      return candidate.lexically_normal().string();
    }
    tried += (tried.empty() ? "'" : ", '") + candidate.string() + "'";
  }
  throw std::runtime_error(
      "airdrop::dds: no QoS file given (argument or FASTRTPS_DEFAULT_PROFILES_FILE) and none of " +
      tried + " exists");
}

Participant::Participant(int domain_id, std::string_view name, std::string_view qos_file)
    : Participant(domain_id, name, [&] {
        ParticipantOptions o;
        o.qos_file = std::string(qos_file);
        return o;
      }()) {}

Participant::Participant(int domain_id, std::string_view name, const ParticipantOptions& options)
    : domain_id_(domain_id), name_(name), options_(options) {
  if (options_.process.empty()) options_.process = name_;
  if (const std::string error = RunIdError(options_.run_id); !error.empty()) {
    throw std::runtime_error("airdrop::dds: " + error);
  }
  partitions_ = options_.partitions;
  if (partitions_.empty() && !options_.run_id.empty()) {
    partitions_.push_back(RunPartition(options_.run_id));
  }
  roster_ = std::make_unique<RunRoster>(options_.run_id);
  listener_ = std::make_unique<Listener>(*roster_);
  const std::string& qos_file = options_.qos_file;
  if (domain_id < 0 || domain_id > kMaxDomainId) {
    throw std::runtime_error("airdrop::dds: domain id " + std::to_string(domain_id) +
                             " is outside 0.." + std::to_string(kMaxDomainId));
  }
  qos_file_ = ResolveQosFile(qos_file);
  LoadProfilesOnce(qos_file_);

  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(std::string(kParticipantProfile), qos) !=
      ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("airdrop::dds: QoS file '" + qos_file_ +
                             "' has no participant profile '" + std::string(kParticipantProfile) +
                             "'");
  }
  qos.name(name_);
  ApplyNetwork(options_.network, qos);
  if (!options_.run_id.empty()) {
    auto& properties = qos.properties().properties();
    properties.emplace_back(kRunIdProperty, options_.run_id, true);
    properties.emplace_back(kRoleProperty, options_.role, true);
    properties.emplace_back(kProcessProperty, options_.process, true);
    properties.emplace_back(kIncarnationProperty, IncarnationHex(options_.incarnation), true);
  }
  if (!options_.security_dir.empty()) {
    AddSecurityProperties(ResolveSecurityFiles(options_.security_dir, options_.role), qos);
  }
  {
    ParticipantIdLock lock(domain_id);
    if (qos.wire_protocol().participant_id < 0) {
      qos.wire_protocol().participant_id = ChooseParticipantId(domain_id);
    }
    // No status callbacks (StatusMask::none()): the listener only hears
    // discovery, which Fast DDS reports whatever the mask.
    participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(domain_id), qos,
                                               listener_.get(), fdds::StatusMask::none());
  }
  if (participant_ == nullptr) {
    throw std::runtime_error(
        "airdrop::dds: cannot create DomainParticipant '" + name_ + "' on domain " +
        std::to_string(domain_id) + " with profile '" + std::string(kParticipantProfile) +
        "' from '" + qos_file_ + "'" +
        (options_.security_dir.empty()
             ? std::string()
             : " with DDS Security from '" + options_.security_dir +
                   "': a certificate, governance or permissions file is invalid, "
                   "expired or from another CA (Fast DDS does not say which; "
                   "re-run deploy/security/make_security.sh --out " +
                   options_.security_dir + " and give every host files of the same CA)"));
  }
}

double Participant::lease_duration_s() const {
  const auto& lease =
      participant_->get_qos().wire_protocol().builtin.discovery_config.leaseDuration;
  return static_cast<double>(lease.seconds) + 1e-9 * static_cast<double>(lease.nanosec);
}

Participant::~Participant() {
  {
    MutexLock lock(mutex_);
    // Every Writer/Reader must be gone: they hold raw pointers into the participant.
    AIRDROP_CHECK(topics_.empty());
  }
  if (participant_->delete_contained_entities() != ReturnCode_t::RETCODE_OK ||
      fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_) !=
          ReturnCode_t::RETCODE_OK) {
    std::fprintf(stderr, "airdrop::dds: failed to delete DomainParticipant '%s'\n", name_.c_str());
  }
}

fdds::Topic* Participant::AcquireTopic(std::string_view topic_name, const fdds::TypeSupport& type) {
  MutexLock lock(mutex_);
  const std::string& type_name = type.get_type_name();
  if (auto it = topics_.find(topic_name); it != topics_.end()) {
    if (it->second.topic->get_type_name() != type_name) {
      throw std::runtime_error("airdrop::dds: topic '" + std::string(topic_name) +
                               "' already exists with type '" + it->second.topic->get_type_name() +
                               "', not '" + type_name + "'");
    }
    ++it->second.users;
    return it->second.topic;
  }
  if (participant_->find_type(type_name).empty() &&
      participant_->register_type(type) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("airdrop::dds: cannot register type '" + type_name +
                             "' with participant '" + name_ + "'");
  }
  fdds::Topic* topic =
      participant_->create_topic(std::string(topic_name), type_name, fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) {
    throw std::runtime_error("airdrop::dds: cannot create topic '" + std::string(topic_name) +
                             "' of type '" + type_name + "'");
  }
  topics_.emplace(std::string(topic_name), TopicEntry{topic, 1});
  return topic;
}

void Participant::ReleaseTopic(fdds::Topic* topic) {
  MutexLock lock(mutex_);
  auto it = topics_.find(topic->get_name());
  AIRDROP_CHECK(it != topics_.end() && it->second.topic == topic);
  if (--it->second.users == 0) {
    if (participant_->delete_topic(topic) != ReturnCode_t::RETCODE_OK) {
      std::fprintf(stderr, "airdrop::dds: failed to delete topic '%s'\n", it->first.c_str());
    }
    topics_.erase(it);
  }
}

}  // namespace airdrop::dds
