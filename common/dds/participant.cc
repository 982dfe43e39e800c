#include "common/dds/participant.h"

#include <fcntl.h>
#include <netinet/in.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/qos/TopicQos.hpp>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <system_error>
#include <utility>
#include <vector>

#include "common/dds/topics.h"
#include "common/status.h"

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
  static std::mutex mutex;
  static std::set<std::string> loaded;  // GUARDED_BY(mutex)
  std::lock_guard<std::mutex> lock(mutex);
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

}  // namespace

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
    : domain_id_(domain_id), name_(name) {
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
  {
    ParticipantIdLock lock(domain_id);
    if (qos.wire_protocol().participant_id < 0) {
      qos.wire_protocol().participant_id = ChooseParticipantId(domain_id);
    }
    participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(domain_id), qos);
  }
  if (participant_ == nullptr) {
    throw std::runtime_error("airdrop::dds: cannot create DomainParticipant '" + name_ +
                             "' on domain " + std::to_string(domain_id) + " with profile '" +
                             std::string(kParticipantProfile) + "' from '" + qos_file_ + "'");
  }
}

double Participant::lease_duration_s() const {
  const auto& lease = participant_->get_qos().wire_protocol().builtin.discovery_config.leaseDuration;
  return static_cast<double>(lease.seconds) + 1e-9 * static_cast<double>(lease.nanosec);
}

Participant::~Participant() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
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
  std::lock_guard<std::mutex> lock(mutex_);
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
  std::lock_guard<std::mutex> lock(mutex_);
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
