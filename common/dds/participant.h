// Participant: one Fast DDS DomainParticipant configured from the project's
// XML QoS file (deploy/qos/airdrop_qos.xml), with the transports, discovery
// and statistics of ParticipantOptions::network (default: shared memory with
// a 32 MiB segment for same-host peers plus UDPv4, multicast discovery).
//
// Lifetime: every Writer and Reader holds a reference to its Participant,
// which must outlive them (destroying a Participant that still has endpoints
// is a bug and aborts).
//
// Thread-safety: construction and destruction are not concurrent with use;
// everything else (creating endpoints from several threads) is thread-safe.
#pragma once

#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/mutex.h"
#include "common/runtime/network_options.h"
#include "common/runtime/process_options.h"
#include "common/runtime/run_roster.h"

namespace eprosima::fastdds::dds {
class DomainParticipant;
class DomainParticipantListener;
class Topic;
}  // namespace eprosima::fastdds::dds

namespace airdrop::dds {

// The DDS partition of run `run_id`: every publisher and subscriber of the
// run's processes is in it. Tools join with this name or "*".
std::string RunPartition(const std::string& run_id);
// Checks a run id (common/runtime/process_options.h RunIdProblem); empty = fine.
std::string RunIdError(const std::string& run_id);

// How a process joins a run (all optional: the defaults make a participant
// of no run, in the default partition, as plain DDS tools are).
struct ParticipantOptions {
  std::string qos_file;  // see ResolveQosFile
  // The run: its partition scopes every endpoint, and the participant
  // announces run id, role, process name and incarnation in its discovery
  // data (properties airdrop.run_id, airdrop.role, airdrop.process,
  // airdrop.incarnation), from which peers tell members from everyone else
  // (common/runtime/run_roster.h).
  std::string run_id;
  std::string role;     // replay | learner | actor | monitor
  std::string process;  // default: the participant name
  uint64_t incarnation = 0;
  // Partitions instead of the run's (a monitor: {"*"} sees every run).
  std::vector<std::string> partitions;
  // Non-empty: DDS Security (PKI-DH, permissions, AES-GCM-GMAC) with the
  // identity of `role` from this folder (deploy/security/make_security.sh).
  std::string security_dir;
  // Transports, discovery and statistics (common/dds/network.h).
  NetworkOptions network;
};

// Which QoS file a Participant loads. The first of these that is given wins:
//   1. explicit_path, if not empty;
//   2. the FASTRTPS_DEFAULT_PROFILES_FILE environment variable (the variable
//      Fast DDS 2.9 reads; 3.x renamed it), if set and not empty;
//   3. <dir of the executable>/../share/airdrop/qos/airdrop_qos.xml (install);
//   4. the source tree's deploy/qos/airdrop_qos.xml (baked in at build time).
// A path given by 1 or 2 must exist. Throws std::runtime_error naming every
// path tried when none is usable.
std::string ResolveQosFile(std::string_view explicit_path);

// The options of a run's process: run id, role, process name, incarnation;
// with `secure`, DDS Security with `role`'s identity from `security_dir`
// (empty: DefaultSecurityDir() of common/dds/security.h).
ParticipantOptions MemberOptions(const std::string& qos_file, const std::string& run_id,
                                 const std::string& role, const std::string& process,
                                 uint64_t incarnation, bool secure, const std::string& security_dir,
                                 const NetworkOptions& network = {});
// The same from a cluster process's options: its QoS file, run id,
// security and network.
ParticipantOptions MemberOptions(const ProcessOptions& process, const std::string& role,
                                 const std::string& name, uint64_t incarnation);

class Participant {
 public:
  // Joins DDS domain `domain_id` (0..kMaxDomainId) as a participant named
  // `name` (shown by DDS tools), with the participant profile
  // kParticipantProfile from the QoS file chosen by ResolveQosFile(qos_file).
  // Throws std::runtime_error naming what failed (bad domain id, missing or
  // unparsable QoS file, missing profile, participant creation).
  Participant(int domain_id, std::string_view name, std::string_view qos_file = {});
  // As above, joining a run as `options` says. Also throws when the run id
  // is malformed or the security files are missing (naming the file).
  Participant(int domain_id, std::string_view name, const ParticipantOptions& options);
  ~Participant();

  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;
  Participant(Participant&&) = delete;
  Participant& operator=(Participant&&) = delete;

  int domain_id() const { return domain_id_; }
  const std::string& name() const { return name_; }
  // The QoS file actually loaded.
  const std::string& qos_file() const { return qos_file_; }
  // The participant's lease (QoS file, discovery_config leaseDuration):
  // peers silent this long are removed, and so is this participant by
  // peers it could not reach for this long.
  double lease_duration_s() const;

  eprosima::fastdds::dds::DomainParticipant& native() { return *participant_; }

  // The partitions every Writer and Reader of this participant uses (empty:
  // the default partition).
  const std::vector<std::string>& partitions() const { return partitions_; }
  const std::string& run_id() const { return options_.run_id; }
  bool secure() const { return !options_.security_dir.empty(); }
  // Who is who on the domain, from discovery (never null).
  const RunRoster& roster() const { return *roster_; }
  RunRoster& mutable_roster() const { return *roster_; }

  // For Writer and Reader: the topic `topic_name` carrying `type`, created on
  // first use (registering the type) and shared by every endpoint of this
  // participant on that topic. Each call must be paired with ReleaseTopic.
  // Throws std::runtime_error if the topic exists with another type or
  // cannot be created.
  eprosima::fastdds::dds::Topic* AcquireTopic(std::string_view topic_name,
                                              const eprosima::fastdds::dds::TypeSupport& type)
      EXCLUDES(mutex_);
  void ReleaseTopic(eprosima::fastdds::dds::Topic* topic) EXCLUDES(mutex_);

 private:
  struct TopicEntry {
    eprosima::fastdds::dds::Topic* topic = nullptr;
    int users = 0;
  };

  class Listener;

  int domain_id_;
  std::string name_;
  ParticipantOptions options_;
  std::string qos_file_;
  std::vector<std::string> partitions_;
  std::unique_ptr<RunRoster> roster_;
  std::unique_ptr<Listener> listener_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;

  Mutex mutex_;
  std::map<std::string, TopicEntry, std::less<>> topics_ GUARDED_BY(mutex_);
};

}  // namespace airdrop::dds
