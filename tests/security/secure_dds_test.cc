// DDS Security: a PKI made by deploy/security/make_security.sh, raw Fast DDS
// participants configured through common/dds/security.h (UDPv4 only, the
// project's transport), endpoints in partition "airdrop.test" unless said.
// Checks that the governance and the per-role permissions do what
// deploy/security/README.md claims: authorised roles talk; a participant
// without security, or with an identity from another CA, neither receives nor
// injects anything; a role cannot create endpoints its permissions do not
// grant; tampered or mismatched documents stop the participant. Every wait is
// bounded. Fast DDS logs each access-control denial on stderr ("[SECURITY
// Error] ..."); that noise is expected here.
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "common/dds/security.h"
#include "common/dds/topics.h"
#include "idl/airdrop.h"
#include "idl/airdropPubSubTypes.h"
#include "tests/dds/test_util.h"

#ifndef AIRDROP_MAKE_SECURITY_SCRIPT
#error "AIRDROP_MAKE_SECURITY_SCRIPT must be defined by the build (tests/security/CMakeLists.txt)"
#endif

namespace airdrop::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace fs = std::filesystem;
using eprosima::fastrtps::types::ReturnCode_t;
using std::chrono::milliseconds;
using std::chrono::seconds;

constexpr const char* kPartition = "airdrop.test";
// Secure participants authenticate (a few handshake messages) before their
// endpoints can match; a few seconds is plenty on loopback.
constexpr seconds kMatchTimeout{15};
constexpr const char* kAcksTopic = "airdrop/acks";

// A DDS domain id of this test process's own, in 150..160: the start is
// derived from the pid; an id is skipped if another test holds it (the same
// flock files as tests/dds/test_util.h's TestDomain, so the two agree) or a
// participant already uses its discovery port.
class SecureTestDomain {
 public:
  SecureTestDomain() {
    const std::string dir = "/tmp/airdrop-dds-test-domains";
    mkdir(dir.c_str(), 0777);
    constexpr int kFirst = 150;
    constexpr int kCount = 11;
    const int start = static_cast<int>(getpid() % kCount);
    for (int i = 0; i < kCount; ++i) {
      const int id = kFirst + (start + i) % kCount;
      const std::string lock = dir + "/" + std::to_string(id) + ".lock";
      const int fd = open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
      if (fd < 0) continue;
      if (flock(fd, LOCK_EX | LOCK_NB) != 0 || PortBound(7400 + 250 * id)) {
        close(fd);
        continue;
      }
      id_ = id;
      fd_ = fd;
      return;
    }
    throw std::runtime_error("no free DDS domain id in 150..160 for the security tests");
  }
  ~SecureTestDomain() { close(fd_); }
  SecureTestDomain(const SecureTestDomain&) = delete;
  SecureTestDomain& operator=(const SecureTestDomain&) = delete;

  int id() const { return id_; }

 private:
  static bool PortBound(int port) {
    char suffix[8];
    std::snprintf(suffix, sizeof(suffix), ":%04X", port);
    for (const char* table : {"/proc/net/udp", "/proc/net/udp6"}) {
      std::ifstream file(table);
      std::string line;
      std::getline(file, line);
      while (std::getline(file, line)) {
        std::istringstream fields(line);
        std::string slot;
        std::string local;
        fields >> slot >> local;
        if (local.size() > 5 && local.compare(local.size() - 5, 5, suffix) == 0) return true;
      }
    }
    return false;
  }

  int id_ = -1;
  int fd_ = -1;
};

// A temporary directory, removed with everything in it.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "airdrop-security-test.XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code error;
    fs::remove_all(path_, error);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

struct ScriptRun {
  int exit_code = -1;
  std::string output;  // stdout + stderr
};

// Runs make_security.sh with `args`; bounded (30 s).
ScriptRun RunMakeSecurity(const std::vector<std::string>& args) {
  std::vector<std::string> argv{"/bin/bash", AIRDROP_MAKE_SECURITY_SCRIPT};
  argv.insert(argv.end(), args.begin(), args.end());
  testing::Subprocess script(argv);
  const std::optional<int> code = script.Finish(seconds(30));
  return {code.value_or(-1), script.stdout_text() + script.stderr_text()};
}

// A PKI made once per test process (and removed at exit).
class Pki {
 public:
  Pki() {
    const ScriptRun run = RunMakeSecurity({"--out", dir_.path()});
    if (run.exit_code != 0) {
      throw std::runtime_error("make_security.sh failed (" + std::to_string(run.exit_code) +
                               "): " + run.output);
    }
  }
  const std::string& dir() const { return dir_.path(); }
  SecurityFiles Files(const std::string& role) const { return ResolveSecurityFiles(dir(), role); }

 private:
  TempDir dir_;
};

const Pki& MainPki() {
  static const Pki pki;
  return pki;
}
// A second, independent PKI: same roles and subject names, another CA.
const Pki& OtherPki() {
  static const Pki pki;
  return pki;
}

bool WaitFor(const std::function<bool()>& done, milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(milliseconds(20));
  }
  return true;
}

int Matched(fdds::DataWriter* writer) {
  fdds::PublicationMatchedStatus status;
  writer->get_publication_matched_status(status);
  return status.current_count;
}
int Matched(fdds::DataReader* reader) {
  fdds::SubscriptionMatchedStatus status;
  reader->get_subscription_matched_status(status);
  return status.current_count;
}
int EverMatched(fdds::DataWriter* writer) {
  fdds::PublicationMatchedStatus status;
  writer->get_publication_matched_status(status);
  return status.total_count;
}
int EverMatched(fdds::DataReader* reader) {
  fdds::SubscriptionMatchedStatus status;
  reader->get_subscription_matched_status(status);
  return status.total_count;
}

// Takes every sample `reader` has now.
template <typename T>
std::vector<T> TakeAll(fdds::DataReader* reader) {
  std::vector<T> taken;
  T sample;
  fdds::SampleInfo info;
  while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
    if (info.valid_data) taken.push_back(sample);
  }
  return taken;
}

// Takes samples until `count` arrived or `timeout` passed.
template <typename T>
std::vector<T> TakeUntil(fdds::DataReader* reader, std::size_t count, milliseconds timeout) {
  std::vector<T> taken;
  WaitFor(
      [&] {
        for (T& sample : TakeAll<T>(reader)) taken.push_back(std::move(sample));
        return taken.size() >= count;
      },
      timeout);
  return taken;
}

// Records the participants a participant was told about (SPDP: DDS Security
// never protects it, so every participant on the domain shows up here) and
// the ones it authenticated (PKI-DH handshake and permissions accepted).
class DiscoveryLog : public fdds::DomainParticipantListener {
 public:
  void on_participant_discovery(
      fdds::DomainParticipant* /*participant*/,
      eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status == eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) {
      std::lock_guard<std::mutex> lock(mutex_);
      names_[info.info.m_guid.guidPrefix] = info.info.m_participantName.to_string();
    }
  }
  void onParticipantAuthentication(
      fdds::DomainParticipant* /*participant*/,
      eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (info.status ==
        eprosima::fastrtps::rtps::ParticipantAuthenticationInfo::AUTHORIZED_PARTICIPANT) {
      authorised_.insert(info.guid.guidPrefix);
    } else {
      refused_.insert(info.guid.guidPrefix);
    }
  }
  std::set<std::string> discovered() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::set<std::string> names;
    for (const auto& [prefix, name] : names_) names.insert(name);
    return names;
  }
  // Names of the participants authenticated (as far as discovered by name).
  std::set<std::string> authorised() const { return Named(authorised_); }
  std::set<std::string> refused() const { return Named(refused_); }

 private:
  using Prefix = eprosima::fastrtps::rtps::GuidPrefix_t;
  std::set<std::string> Named(const std::set<Prefix>& prefixes) const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::set<std::string> named;
    for (const Prefix& prefix : prefixes) {
      const auto it = names_.find(prefix);
      named.insert(it == names_.end() ? std::string("?") : it->second);
    }
    return named;
  }

  mutable std::mutex mutex_;
  std::map<Prefix, std::string> names_;  // GUARDED_BY(mutex_)
  std::set<Prefix> authorised_;          // GUARDED_BY(mutex_)
  std::set<Prefix> refused_;             // GUARDED_BY(mutex_)
};

std::string Join(const std::set<std::string>& names) {
  std::string joined;
  for (const std::string& name : names) joined += (joined.empty() ? "" : " ") + name;
  return joined.empty() ? "none" : joined;
}

fdds::DomainParticipantQos ParticipantQos(const std::string& name,
                                          const std::optional<SecurityFiles>& files) {
  fdds::DomainParticipantQos qos = fdds::PARTICIPANT_QOS_DEFAULT;
  qos.name(name);
  qos.transport().use_builtin_transports = false;
  qos.transport().user_transports.push_back(
      std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
  if (files) AddSecurityProperties(*files, qos);
  return qos;
}

// One raw participant: with the security of `files`, or none (nullopt).
// Publishers and Subscribers are made per partition on demand.
class Node {
 public:
  Node(int domain, const std::string& name, const std::optional<SecurityFiles>& files)
      : name_(name) {
    participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(
        static_cast<fdds::DomainId_t>(domain), ParticipantQos(name, files), &log_);
    if (participant_ == nullptr) {
      throw std::runtime_error("cannot create participant '" + name + "'");
    }
  }
  ~Node() {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  // A writer on `topic` carrying PubSubType's type, or nullptr if refused.
  // RELIABLE, KEEP_LAST 256, VOLATILE.
  template <typename PubSubType>
  fdds::DataWriter* Writer(const std::string& topic, const std::string& partition = kPartition) {
    fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
    qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    qos.history().depth = 256;
    return PublisherFor(partition)->create_datawriter(TopicFor<PubSubType>(topic), qos);
  }
  template <typename PubSubType>
  fdds::DataReader* Reader(const std::string& topic, const std::string& partition = kPartition) {
    fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
    qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    qos.history().depth = 256;
    return SubscriberFor(partition)->create_datareader(TopicFor<PubSubType>(topic), qos);
  }

  std::set<std::string> discovered() const { return log_.discovered(); }
  std::set<std::string> authorised() const { return log_.authorised(); }
  std::set<std::string> refused() const { return log_.refused(); }

 private:
  template <typename PubSubType>
  fdds::Topic* TopicFor(const std::string& name) {
    if (auto it = topics_.find(name); it != topics_.end()) return it->second;
    fdds::TypeSupport type(new PubSubType());
    if (participant_->find_type(type.get_type_name()).empty()) {
      type.register_type(participant_);
    }
    fdds::Topic* topic =
        participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (topic == nullptr) throw std::runtime_error("cannot create topic " + name);
    topics_[name] = topic;
    return topic;
  }
  // "" = no partition (the default one).
  fdds::Publisher* PublisherFor(const std::string& partition) {
    if (auto it = publishers_.find(partition); it != publishers_.end()) return it->second;
    fdds::PublisherQos qos = fdds::PUBLISHER_QOS_DEFAULT;
    if (!partition.empty()) qos.partition().push_back(partition.c_str());
    fdds::Publisher* publisher = participant_->create_publisher(qos);
    if (publisher == nullptr) throw std::runtime_error("cannot create publisher");
    return publishers_[partition] = publisher;
  }
  fdds::Subscriber* SubscriberFor(const std::string& partition) {
    if (auto it = subscribers_.find(partition); it != subscribers_.end()) return it->second;
    fdds::SubscriberQos qos = fdds::SUBSCRIBER_QOS_DEFAULT;
    if (!partition.empty()) qos.partition().push_back(partition.c_str());
    fdds::Subscriber* subscriber = participant_->create_subscriber(qos);
    if (subscriber == nullptr) throw std::runtime_error("cannot create subscriber");
    return subscribers_[partition] = subscriber;
  }

  std::string name_;
  DiscoveryLog log_;  // outlives participant_ (destroyed after ~Node's body)
  fdds::DomainParticipant* participant_ = nullptr;
  std::map<std::string, fdds::Topic*> topics_;
  std::map<std::string, fdds::Publisher*> publishers_;
  std::map<std::string, fdds::Subscriber*> subscribers_;
};

msg::ProcessStatus Status(const std::string& process, unsigned long long steps) {
  msg::ProcessStatus status;
  status.process(process);
  status.role(process);
  status.steps(steps);
  return status;
}

msg::TransitionBatch Batch(const std::string& actor, unsigned long long sequence) {
  msg::TransitionBatch batch;
  batch.actor_id(actor);
  batch.sequence_number(sequence);
  batch.state_dim(3);
  batch.count(2);
  batch.states({1, 2, 3, 4, 5, 6});
  batch.actions({0.5f, -0.5f});
  batch.rewards({1, 0});
  batch.next_states({2, 3, 4, 5, 6, 7});
  batch.terminals({0, 1});
  return batch;
}

class CleanShm : public ::testing::Test {
 protected:
  void TearDown() override { testing::CleanSharedMemory(); }
};

using SecureDds = CleanShm;

// (a) Authorised roles exchange samples, both ways: learner -> replay on
// sample_requests, replay -> learner on sample_batches.
TEST_F(SecureDds, AuthorisedRolesExchangeSamples) {
  const SecureTestDomain domain;
  Node learner(domain.id(), "learner", MainPki().Files("learner"));
  Node replay(domain.id(), "replay", MainPki().Files("replay"));

  fdds::DataWriter* requests_out =
      learner.Writer<msg::SampleRequestPubSubType>(std::string(kSampleRequests.name));
  fdds::DataReader* requests_in =
      replay.Reader<msg::SampleRequestPubSubType>(std::string(kSampleRequests.name));
  fdds::DataWriter* batches_out =
      replay.Writer<msg::SampleBatchPubSubType>(std::string(kSampleBatches.name));
  fdds::DataReader* batches_in =
      learner.Reader<msg::SampleBatchPubSubType>(std::string(kSampleBatches.name));
  ASSERT_NE(requests_out, nullptr);
  ASSERT_NE(requests_in, nullptr);
  ASSERT_NE(batches_out, nullptr);
  ASSERT_NE(batches_in, nullptr);
  ASSERT_TRUE(WaitFor(
      [&] {
        return Matched(requests_out) == 1 && Matched(requests_in) == 1 &&
               Matched(batches_out) == 1 && Matched(batches_in) == 1;
      },
      kMatchTimeout))
      << "secure learner and replay did not match within " << kMatchTimeout.count() << " s";

  constexpr int kSamples = 20;
  for (int i = 0; i < kSamples; ++i) {
    msg::SampleRequest request;
    request.request_id(static_cast<unsigned long long>(i));
    request.batch_size(64);
    ASSERT_TRUE(requests_out->write(&request));
    msg::SampleBatch batch;
    batch.request_id(static_cast<unsigned long long>(i));
    batch.count(1);
    batch.keys({static_cast<unsigned long long>(100 + i)});
    ASSERT_TRUE(batches_out->write(&batch));
  }
  const auto requests = TakeUntil<msg::SampleRequest>(requests_in, kSamples, seconds(5));
  const auto batches = TakeUntil<msg::SampleBatch>(batches_in, kSamples, seconds(5));
  ASSERT_EQ(requests.size(), static_cast<std::size_t>(kSamples));
  ASSERT_EQ(batches.size(), static_cast<std::size_t>(kSamples));
  for (int i = 0; i < kSamples; ++i) {
    EXPECT_EQ(requests[i].request_id(), static_cast<unsigned long long>(i));
    EXPECT_EQ(requests[i].batch_size(), 64u);
    EXPECT_EQ(batches[i].request_id(), static_cast<unsigned long long>(i));
    ASSERT_EQ(batches[i].keys().size(), 1u);
    EXPECT_EQ(batches[i].keys()[0], static_cast<unsigned long long>(100 + i));
  }
  EXPECT_EQ(learner.authorised(), std::set<std::string>{"replay"});
  EXPECT_EQ(replay.authorised(), std::set<std::string>{"learner"});
}

// (b) Participants without security on the same domain neither receive nor
// inject anything, and the secure ones never authenticate them. Two of them
// (a writer and a reader) so that their own traffic shows they work.
TEST_F(SecureDds, UnauthenticatedParticipantIsShutOut) {
  const SecureTestDomain domain;
  Node actor(domain.id(), "actor", MainPki().Files("actor"));
  Node replay(domain.id(), "replay", MainPki().Files("replay"));
  Node intruder_out(domain.id(), "intruder-writer", std::nullopt);
  Node intruder_in(domain.id(), "intruder-reader", std::nullopt);
  const std::string topic(kStatus.name);
  fdds::DataWriter* secure_writer = actor.Writer<msg::ProcessStatusPubSubType>(topic);
  fdds::DataReader* secure_reader = replay.Reader<msg::ProcessStatusPubSubType>(topic);
  fdds::DataWriter* intruder_writer = intruder_out.Writer<msg::ProcessStatusPubSubType>(topic);
  fdds::DataReader* intruder_reader = intruder_in.Reader<msg::ProcessStatusPubSubType>(topic);
  ASSERT_NE(secure_writer, nullptr);
  ASSERT_NE(secure_reader, nullptr);
  ASSERT_NE(intruder_writer, nullptr);
  ASSERT_NE(intruder_reader, nullptr);
  // Positive controls: the secure pair finds each other, so do the intruders.
  ASSERT_TRUE(WaitFor(
      [&] {
        return Matched(secure_writer) == 1 && Matched(secure_reader) == 1 &&
               Matched(intruder_writer) == 1 && Matched(intruder_reader) == 1;
      },
      kMatchTimeout));

  // Both sides publish for 2 s more.
  const auto until = std::chrono::steady_clock::now() + seconds(2);
  std::vector<msg::ProcessStatus> secure_got;
  std::vector<msg::ProcessStatus> intruder_got;
  for (unsigned long long i = 0; std::chrono::steady_clock::now() < until; ++i) {
    msg::ProcessStatus genuine = Status("actor-0", i);
    msg::ProcessStatus forged = Status("intruder", i);
    ASSERT_TRUE(secure_writer->write(&genuine));
    ASSERT_TRUE(intruder_writer->write(&forged));
    std::this_thread::sleep_for(milliseconds(50));
    for (auto& s : TakeAll<msg::ProcessStatus>(secure_reader)) secure_got.push_back(s);
    for (auto& s : TakeAll<msg::ProcessStatus>(intruder_reader)) intruder_got.push_back(s);
  }
  ASSERT_FALSE(secure_got.empty());
  ASSERT_FALSE(intruder_got.empty());
  for (const auto& status : secure_got) {
    ASSERT_EQ(status.process(), "actor-0") << "the secure reader took a sample from an intruder";
  }
  for (const auto& status : intruder_got) {
    ASSERT_EQ(status.process(), "intruder") << "an intruder read a secure writer's sample";
  }
  // Nobody matched across the line, ever.
  EXPECT_EQ(EverMatched(intruder_writer), 1);
  EXPECT_EQ(EverMatched(intruder_reader), 1);
  EXPECT_EQ(EverMatched(secure_reader), 1);
  EXPECT_EQ(EverMatched(secure_writer), 1);
  EXPECT_EQ(actor.authorised(), std::set<std::string>{"replay"});
  EXPECT_EQ(replay.authorised(), std::set<std::string>{"actor"});
  // SPDP announcements are not protected by DDS Security: every participant
  // sees every other one's name and locators (informational).
  std::printf("actor was told about: %s; authenticated: %s; refused: %s\n",
              Join(actor.discovered()).c_str(), Join(actor.authorised()).c_str(),
              Join(actor.refused()).c_str());
  std::printf("intruder-reader was told about: %s\n", Join(intruder_in.discovered()).c_str());
}

// (c) An actor may write transitions, episodes and status, in "airdrop.*"
// partitions only; never weights or control; it may not read sample batches.
TEST_F(SecureDds, ActorCannotWriteWeightsOrControl) {
  const SecureTestDomain domain;
  Node actor(domain.id(), "actor", MainPki().Files("actor"));
  EXPECT_EQ(actor.Writer<msg::ActorWeightsPubSubType>(std::string(kWeights.name)), nullptr);
  EXPECT_EQ(actor.Writer<msg::ControlPubSubType>(std::string(kControl.name)), nullptr);
  EXPECT_NE(actor.Writer<msg::TransitionBatchPubSubType>(std::string(kTransitions.name)), nullptr);
  EXPECT_NE(actor.Writer<msg::EpisodeResultPubSubType>(std::string(kEpisodes.name)), nullptr);
  EXPECT_NE(actor.Writer<msg::ProcessStatusPubSubType>(std::string(kStatus.name)), nullptr);
  EXPECT_NE(actor.Reader<msg::ActorWeightsPubSubType>(std::string(kWeights.name)), nullptr);
  EXPECT_NE(actor.Reader<msg::ControlPubSubType>(std::string(kControl.name)), nullptr);
  EXPECT_NE(actor.Reader<msg::StreamAckPubSubType>(kAcksTopic), nullptr);
  EXPECT_EQ(actor.Reader<msg::SampleBatchPubSubType>(std::string(kSampleBatches.name)), nullptr);
  EXPECT_EQ(actor.Writer<msg::StreamAckPubSubType>(kAcksTopic), nullptr);
  // Partitions: another run's ("airdrop.other") is fine, anything outside
  // "airdrop.*" (none, the default partition, or "*") is not.
  EXPECT_NE(
      actor.Writer<msg::TransitionBatchPubSubType>(std::string(kTransitions.name), "airdrop.other"),
      nullptr);
  EXPECT_EQ(actor.Writer<msg::TransitionBatchPubSubType>(std::string(kTransitions.name), "other"),
            nullptr);
  EXPECT_EQ(actor.Writer<msg::TransitionBatchPubSubType>(std::string(kTransitions.name), ""),
            nullptr);
  EXPECT_EQ(actor.Writer<msg::TransitionBatchPubSubType>(std::string(kTransitions.name), "*"),
            nullptr);
  // Fast DDS statistics topics (no partition) are the one exception, in a
  // rule of their own: its "*" partition does not leak to the airdrop topics
  // (the two lines above).
  EXPECT_NE(actor.Writer<msg::ProcessStatusPubSubType>("_fastdds_statistics_airdrop_test", ""),
            nullptr);
}

// With FASTDDS_STATISTICS set, a secure process creates the statistics
// writers; Fast DDS 2.9.1 crashes (SIGSEGV) if access control refuses them,
// so the permissions let the process roles publish them.
TEST_F(SecureDds, StatisticsWritersDoNotCrashASecureProcess) {
  const SecureTestDomain domain;
  setenv("FASTDDS_STATISTICS", "HISTORY_LATENCY_TOPIC;PUBLICATION_THROUGHPUT_TOPIC", 1);
  {
    Node learner(domain.id(), "learner", MainPki().Files("learner"));
    Node replay(domain.id(), "replay", MainPki().Files("replay"));
    unsetenv("FASTDDS_STATISTICS");
    fdds::DataWriter* writer =
        learner.Writer<msg::SampleRequestPubSubType>(std::string(kSampleRequests.name));
    fdds::DataReader* reader =
        replay.Reader<msg::SampleRequestPubSubType>(std::string(kSampleRequests.name));
    ASSERT_NE(writer, nullptr);
    ASSERT_NE(reader, nullptr);
    ASSERT_TRUE(
        WaitFor([&] { return Matched(writer) == 1 && Matched(reader) == 1; }, kMatchTimeout));
    msg::SampleRequest request;
    request.request_id(7);
    ASSERT_TRUE(writer->write(&request));
    const auto got = TakeUntil<msg::SampleRequest>(reader, 1, seconds(5));
    ASSERT_EQ(got.size(), 1u);
    EXPECT_EQ(got[0].request_id(), 7u);
  }
  unsetenv("FASTDDS_STATISTICS");
}

// (d) A monitor reads status (joined with partition "*") but cannot write
// any topic.
TEST_F(SecureDds, MonitorReadsButCannotWrite) {
  const SecureTestDomain domain;
  Node actor(domain.id(), "actor", MainPki().Files("actor"));
  Node monitor(domain.id(), "monitor", MainPki().Files("monitor"));
  const std::string topic(kStatus.name);
  fdds::DataWriter* writer = actor.Writer<msg::ProcessStatusPubSubType>(topic);
  fdds::DataReader* any_run = monitor.Reader<msg::ProcessStatusPubSubType>(topic, "*");
  fdds::DataReader* this_run = monitor.Reader<msg::ProcessStatusPubSubType>(topic, kPartition);
  ASSERT_NE(writer, nullptr);
  ASSERT_NE(any_run, nullptr);
  ASSERT_NE(this_run, nullptr);
  ASSERT_TRUE(WaitFor([&] { return Matched(writer) == 2; }, kMatchTimeout));
  for (unsigned long long i = 0; i < 5; ++i) {
    msg::ProcessStatus status = Status("actor-0", i);
    ASSERT_TRUE(writer->write(&status));
  }
  EXPECT_EQ(TakeUntil<msg::ProcessStatus>(any_run, 5, seconds(5)).size(), 5u);
  EXPECT_EQ(TakeUntil<msg::ProcessStatus>(this_run, 5, seconds(5)).size(), 5u);

  // Readers on every airdrop topic are allowed...
  EXPECT_NE(monitor.Reader<msg::TransitionBatchPubSubType>(std::string(kTransitions.name), "*"),
            nullptr);
  EXPECT_NE(monitor.Reader<msg::StreamAckPubSubType>(kAcksTopic, "*"), nullptr);
  // ...writers on none, in any partition. Access control looks at the topic
  // name only, so one type serves for every topic here.
  std::vector<std::string> topics;
  for (const TopicSpec& spec : kAllTopics) topics.emplace_back(spec.name);
  topics.emplace_back(kAcksTopic);
  topics.emplace_back("airdrop/anything");
  for (const std::string& name : topics) {
    for (const char* partition : {"*", kPartition, ""}) {
      EXPECT_EQ(monitor.Writer<msg::ProcessStatusPubSubType>(name, partition), nullptr)
          << "monitor could create a writer on " << name << " in partition '" << partition << "'";
    }
  }
}

// (e) An identity from another CA (same role names and subjects) is not
// matched, in either direction.
TEST_F(SecureDds, IdentityFromAnotherCaIsNotMatched) {
  const SecureTestDomain domain;
  Node replay(domain.id(), "replay", MainPki().Files("replay"));
  Node actor(domain.id(), "actor", MainPki().Files("actor"));
  Node foreign_actor(domain.id(), "foreign-actor", OtherPki().Files("actor"));
  Node foreign_replay(domain.id(), "foreign-replay", OtherPki().Files("replay"));
  const std::string topic(kTransitions.name);
  fdds::DataReader* reader = replay.Reader<msg::TransitionBatchPubSubType>(topic);
  fdds::DataWriter* writer = actor.Writer<msg::TransitionBatchPubSubType>(topic);
  fdds::DataWriter* foreign_writer = foreign_actor.Writer<msg::TransitionBatchPubSubType>(topic);
  fdds::DataReader* foreign_reader = foreign_replay.Reader<msg::TransitionBatchPubSubType>(topic);
  ASSERT_NE(reader, nullptr);
  ASSERT_NE(writer, nullptr);
  ASSERT_NE(foreign_writer, nullptr);
  ASSERT_NE(foreign_reader, nullptr);
  // Positive controls: each PKI's own pair matches.
  ASSERT_TRUE(WaitFor(
      [&] {
        return Matched(writer) == 1 && Matched(reader) == 1 && Matched(foreign_writer) == 1 &&
               Matched(foreign_reader) == 1;
      },
      kMatchTimeout));
  const auto until = std::chrono::steady_clock::now() + seconds(2);
  std::vector<msg::TransitionBatch> got;
  std::vector<msg::TransitionBatch> foreign_got;
  for (unsigned long long i = 0; std::chrono::steady_clock::now() < until; ++i) {
    msg::TransitionBatch genuine = Batch("actor-0", i);
    msg::TransitionBatch forged = Batch("foreign", i);
    ASSERT_TRUE(writer->write(&genuine));
    ASSERT_TRUE(foreign_writer->write(&forged));
    std::this_thread::sleep_for(milliseconds(50));
    for (auto& b : TakeAll<msg::TransitionBatch>(reader)) got.push_back(b);
    for (auto& b : TakeAll<msg::TransitionBatch>(foreign_reader)) foreign_got.push_back(b);
  }
  ASSERT_FALSE(got.empty());
  ASSERT_FALSE(foreign_got.empty());
  for (const auto& batch : got) EXPECT_EQ(batch.actor_id(), "actor-0");
  for (const auto& batch : foreign_got) EXPECT_EQ(batch.actor_id(), "foreign");
  EXPECT_EQ(EverMatched(reader), 1);
  EXPECT_EQ(EverMatched(writer), 1);
  EXPECT_EQ(EverMatched(foreign_writer), 1);
  EXPECT_EQ(EverMatched(foreign_reader), 1);
  // Each participant authenticated only the peers of its own CA.
  EXPECT_EQ(replay.authorised(), std::set<std::string>{"actor"});
  EXPECT_EQ(actor.authorised(), std::set<std::string>{"replay"});
  EXPECT_EQ(foreign_actor.authorised(), std::set<std::string>{"foreign-replay"});
  EXPECT_EQ(foreign_replay.authorised(), std::set<std::string>{"foreign-actor"});
  std::printf("replay was told about: %s; authenticated: %s; refused: %s\n",
              Join(replay.discovered()).c_str(), Join(replay.authorised()).c_str(),
              Join(replay.refused()).c_str());
}

// Copies the files of `role` from `pki` into `dir` (the layout
// ResolveSecurityFiles expects).
void CopyRoleFiles(const Pki& pki, const std::string& role, const std::string& dir) {
  for (const std::string& name : {std::string("ca.pem"), role + ".pem", role + ".key",
                                  std::string("governance.p7s"), "permissions-" + role + ".p7s"}) {
    fs::copy_file(fs::path(pki.dir()) / name, fs::path(dir) / name,
                  fs::copy_options::overwrite_existing);
  }
}

fdds::DomainParticipant* TryCreateParticipant(int domain, const SecurityFiles& files) {
  return fdds::DomainParticipantFactory::get_instance()->create_participant(
      static_cast<fdds::DomainId_t>(domain), ParticipantQos("refused", files));
}

void DeleteParticipant(fdds::DomainParticipant* participant) {
  if (participant == nullptr) return;
  participant->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
}

// Edited permissions (an actor granting itself airdrop/weights) no longer
// match their signature: Fast DDS refuses to create the participant.
TEST_F(SecureDds, TamperedPermissionsStopTheParticipant) {
  const SecureTestDomain domain;
  const TempDir dir;
  CopyRoleFiles(MainPki(), "actor", dir.path());
  const fs::path permissions = fs::path(dir.path()) / "permissions-actor.p7s";
  std::string text;
  {
    std::ifstream in(permissions);
    std::stringstream buffer;
    buffer << in.rdbuf();
    text = buffer.str();
  }
  const std::string from = "<topic>airdrop/episodes</topic>";
  const std::size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, from.size(), "<topic>airdrop/weights</topic>");
  std::ofstream(permissions, std::ios::trunc) << text;

  // Control: the untouched copy works.
  const TempDir good;
  CopyRoleFiles(MainPki(), "actor", good.path());
  fdds::DomainParticipant* ok =
      TryCreateParticipant(domain.id(), ResolveSecurityFiles(good.path(), "actor"));
  EXPECT_NE(ok, nullptr);
  DeleteParticipant(ok);

  fdds::DomainParticipant* refused =
      TryCreateParticipant(domain.id(), ResolveSecurityFiles(dir.path(), "actor"));
  EXPECT_EQ(refused, nullptr);
  DeleteParticipant(refused);
}

// An actor certificate with the learner's (validly signed) permissions: the
// grant's subject does not match the certificate, so no participant.
TEST_F(SecureDds, PermissionsOfAnotherRoleStopTheParticipant) {
  const SecureTestDomain domain;
  SecurityFiles files = MainPki().Files("actor");
  files.permissions = MainPki().Files("learner").permissions;
  fdds::DomainParticipant* refused = TryCreateParticipant(domain.id(), files);
  EXPECT_EQ(refused, nullptr);
  DeleteParticipant(refused);
  // And a certificate from the other CA with this CA's permissions.
  SecurityFiles mixed = OtherPki().Files("actor");
  mixed.permissions = MainPki().Files("actor").permissions;
  mixed.governance = MainPki().Files("actor").governance;
  fdds::DomainParticipant* refused_mixed = TryCreateParticipant(domain.id(), mixed);
  EXPECT_EQ(refused_mixed, nullptr);
  DeleteParticipant(refused_mixed);
}

// ------------------------------------------------------------------ files

TEST(SecurityFilesTest, ResolvesEveryFileOfARole) {
  for (std::string_view role : kSecurityRoles) {
    const SecurityFiles files = MainPki().Files(std::string(role));
    const fs::path dir = fs::path(MainPki().dir()).lexically_normal();
    EXPECT_EQ(files.ca, (dir / "ca.pem").string());
    EXPECT_EQ(files.certificate, (dir / (std::string(role) + ".pem")).string());
    EXPECT_EQ(files.private_key, (dir / (std::string(role) + ".key")).string());
    EXPECT_EQ(files.governance, (dir / "governance.p7s").string());
    EXPECT_EQ(files.permissions, (dir / ("permissions-" + std::string(role) + ".p7s")).string());
  }
}

TEST(SecurityFilesTest, MissingFileIsNamed) {
  const TempDir dir;
  CopyRoleFiles(MainPki(), "actor", dir.path());
  fs::remove(fs::path(dir.path()) / "permissions-actor.p7s");
  try {
    ResolveSecurityFiles(dir.path(), "actor");
    FAIL() << "no exception for a missing permissions-actor.p7s";
  } catch (const std::runtime_error& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find("permissions-actor.p7s"), std::string::npos) << what;
    EXPECT_NE(what.find("missing"), std::string::npos) << what;
    EXPECT_NE(what.find("make_security.sh"), std::string::npos) << what;
    EXPECT_EQ(what.find("ca.pem"), std::string::npos) << "names a file that is there: " << what;
  }
  // The other roles' files are not needed by the actor, nor the CA key.
  EXPECT_FALSE(fs::exists(fs::path(dir.path()) / "ca.key"));
  EXPECT_THROW(ResolveSecurityFiles(dir.path(), "learner"), std::runtime_error);
}

TEST(SecurityFilesTest, UnreadableOrOddEntriesAreNamed) {
  const TempDir dir;
  CopyRoleFiles(MainPki(), "replay", dir.path());
  fs::remove(fs::path(dir.path()) / "replay.key");
  fs::create_directory(fs::path(dir.path()) / "replay.key");
  try {
    ResolveSecurityFiles(dir.path(), "replay");
    FAIL() << "no exception for a directory in place of replay.key";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("replay.key' (not a regular file)"), std::string::npos)
        << error.what();
  }
}

TEST(SecurityFilesTest, UnknownRoleIsRefused) {
  try {
    ResolveSecurityFiles(MainPki().dir(), "intruder");
    FAIL() << "no exception for role 'intruder'";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("'intruder'"), std::string::npos) << error.what();
  }
  EXPECT_FALSE(IsSecurityRole("intruder"));
  EXPECT_TRUE(IsSecurityRole("monitor"));
}

TEST(SecurityFilesTest, DefaultDirFollowsTheEnvironment) {
  const char* saved = std::getenv("AIRDROP_SECURITY_DIR");
  const std::optional<std::string> previous =
      saved ? std::optional<std::string>(saved) : std::nullopt;
  setenv("AIRDROP_SECURITY_DIR", "/some/where", 1);
  EXPECT_EQ(DefaultSecurityDir(), "/some/where");
  unsetenv("AIRDROP_SECURITY_DIR");
  const std::string fallback = DefaultSecurityDir();
  EXPECT_TRUE(fallback.ends_with("/deploy/security/pki")) << fallback;
  EXPECT_TRUE(fs::exists(fs::path(fallback).parent_path() / "make_security.sh")) << fallback;
  if (previous) setenv("AIRDROP_SECURITY_DIR", previous->c_str(), 1);
}

TEST(SecurityFilesTest, AddSecurityPropertiesReplacesEarlierOnes) {
  fdds::DomainParticipantQos qos;
  qos.properties().properties().emplace_back("dds.sec.auth.plugin", "something.else");
  qos.properties().properties().emplace_back("unrelated", "kept");
  AddSecurityProperties(MainPki().Files("actor"), qos);
  std::map<std::string, std::vector<std::string>> found;
  for (const auto& property : qos.properties().properties()) {
    found[property.name()].push_back(property.value());
  }
  EXPECT_EQ(found["dds.sec.auth.plugin"], std::vector<std::string>{"builtin.PKI-DH"});
  EXPECT_EQ(found["dds.sec.access.plugin"], std::vector<std::string>{"builtin.Access-Permissions"});
  EXPECT_EQ(found["dds.sec.crypto.plugin"], std::vector<std::string>{"builtin.AES-GCM-GMAC"});
  EXPECT_EQ(found["dds.sec.access.builtin.Access-Permissions.permissions"],
            std::vector<std::string>{"file://" + MainPki().Files("actor").permissions});
  EXPECT_EQ(found["unrelated"], std::vector<std::string>{"kept"});
}

// ------------------------------------------------------------------ script

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

TEST(MakeSecurityScript, SecondRunChangesNothingAndKeysArePrivate) {
  const fs::path dir = MainPki().dir();
  const std::string ca = ReadFile(dir / "ca.pem");
  const std::string permissions = ReadFile(dir / "permissions-actor.p7s");
  const ScriptRun again = RunMakeSecurity({"--out", dir.string()});
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("up to date"), std::string::npos) << again.output;
  EXPECT_EQ(ReadFile(dir / "ca.pem"), ca);
  EXPECT_EQ(ReadFile(dir / "permissions-actor.p7s"), permissions);
  for (const std::string key :
       {"ca.key", "replay.key", "learner.key", "actor.key", "monitor.key"}) {
    struct stat st {};
    ASSERT_EQ(stat((dir / key).c_str(), &st), 0) << key;
    EXPECT_EQ(st.st_mode & 0777, 0600u) << key;
  }
}

TEST(MakeSecurityScript, RepairsWhatIsMissingAndForceMakesANewCa) {
  const TempDir dir;
  ASSERT_EQ(RunMakeSecurity({"--out", dir.path(), "--days", "30"}).exit_code, 0);
  const fs::path base = dir.path();
  const std::string ca = ReadFile(base / "ca.pem");
  const std::string learner_cert = ReadFile(base / "learner.pem");
  fs::remove(base / "actor.key");
  const ScriptRun repair = RunMakeSecurity({"--out", dir.path()});
  EXPECT_EQ(repair.exit_code, 0) << repair.output;
  EXPECT_NE(repair.output.find("actor.key actor.pem"), std::string::npos) << repair.output;
  EXPECT_EQ(ReadFile(base / "ca.pem"), ca);
  EXPECT_EQ(ReadFile(base / "learner.pem"), learner_cert);

  fs::remove(base / "ca.key");
  const ScriptRun no_ca = RunMakeSecurity({"--out", dir.path()});
  EXPECT_NE(no_ca.exit_code, 0);
  EXPECT_NE(no_ca.output.find("ca.key is missing"), std::string::npos) << no_ca.output;
  EXPECT_NE(no_ca.output.find("--force"), std::string::npos) << no_ca.output;

  const ScriptRun forced = RunMakeSecurity({"--out", dir.path(), "--force"});
  EXPECT_EQ(forced.exit_code, 0) << forced.output;
  EXPECT_NE(ReadFile(base / "ca.pem"), ca);
  EXPECT_NO_THROW(ResolveSecurityFiles(dir.path(), "learner"));

  const ScriptRun bad = RunMakeSecurity({"--out", dir.path(), "--days", "zero"});
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
}

}  // namespace
}  // namespace airdrop::dds
