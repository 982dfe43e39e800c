// Plain vs DDS-Security throughput of airdrop/transitions-sized samples over
// UDP loopback: a writer process and a reader process (this program started
// again with --role, so every run gets two fresh processes). Participants
// use the project's participant profile (deploy/qos/airdrop_qos.xml: UDPv4
// only); endpoints are RELIABLE + KEEP_ALL (writer history 1024, blocking
// write = back-pressure; reader 4096, immediate acknowledgements) unless
// --profile names one of the file's endpoint profiles (those may be lossy by
// design: the reader then stops 2 s after the last sample and the lost
// count is printed). Secure participants are configured by
// common/dds/security.h with a PKI from deploy/security/make_security.sh
// (made in a temporary directory unless --security-dir is given). Prints one
// line per run and the best secure/plain ratio.
//
// usage: secure_transport_bench [--samples N] [--transitions T] [--state-dim D]
//          [--profile NAME] [--mode plain|secure|both] [--repeat R]
//          [--keysize 128|256] [--security-dir DIR] [--domain ID]
//
// Not a Google Benchmark: two processes, one number per run. Wall time is
// from the writer's first write() to the reader's last sample (both read
// CLOCK_MONOTONIC, one machine); CPU is user+system of each process over the
// whole run (participant creation included).
#include <fcntl.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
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
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "common/dds/security.h"
#include "common/dds/topics.h"
#include "idl/airdrop.h"
#include "idl/airdropPubSubTypes.h"

#ifndef AIRDROP_QOS_FILE
#error "AIRDROP_QOS_FILE must be defined by the build"
#endif
#ifndef AIRDROP_MAKE_SECURITY_SCRIPT
#error "AIRDROP_MAKE_SECURITY_SCRIPT must be defined by the build"
#endif

extern char** environ;

namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

struct Options {
  std::uint64_t samples = 20000;
  std::uint32_t transitions = 64;
  std::uint32_t state_dim = 8;  // 64 x 8: about 4.7 KB serialised
  std::string profile;          // "" = the explicit KEEP_ALL QoS below
  std::string mode = "both";
  int repeat = 3;
  std::string keysize;  // "" = Fast DDS default (256)
  std::string security_dir;
  int domain = -1;
  // Set for the child processes only.
  std::string role;
  bool secure = false;
  int result_fd = -1;
};

double Now() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double CpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

// A domain id in 150..160 that no participant on this host uses now
// (its discovery port is free), starting at one derived from the pid.
int PickDomain() {
  for (int i = 0; i < 11; ++i) {
    const int id = 150 + static_cast<int>((getpid() + i) % 11);
    const std::string lock = "/tmp/airdrop-dds-test-domains/" + std::to_string(id) + ".lock";
    mkdir("/tmp/airdrop-dds-test-domains", 0777);
    const int fd = open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd >= 0 && flock(fd, LOCK_EX | LOCK_NB) == 0) {
      return id;  // the fd stays open (and locked) until exit
    }
    if (fd >= 0) close(fd);
  }
  throw std::runtime_error("no free domain id in 150..160");
}

std::string KindName(bool secure) { return secure ? "secure" : "plain"; }

struct Endpoints {
  fdds::DomainParticipant* participant = nullptr;
  fdds::Topic* topic = nullptr;
};

Endpoints MakeParticipant(const Options& options, bool secure, const std::string& role) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  static bool loaded = false;  // once per process (the factory keeps profiles)
  if (!loaded && factory->load_XML_profiles_file(AIRDROP_QOS_FILE) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("cannot load " + std::string(AIRDROP_QOS_FILE));
  }
  loaded = true;
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(std::string(airdrop::dds::kParticipantProfile),
                                                qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("no participant profile");
  }
  qos.name("bench-" + role);
  if (secure) {
    airdrop::dds::AddSecurityProperties(
        airdrop::dds::ResolveSecurityFiles(options.security_dir, role), qos);
  }
  Endpoints endpoints;
  endpoints.participant =
      factory->create_participant(static_cast<fdds::DomainId_t>(options.domain), qos);
  if (endpoints.participant == nullptr) throw std::runtime_error("cannot create participant");
  fdds::TypeSupport type(new airdrop::msg::TransitionBatchPubSubType());
  type.register_type(endpoints.participant);
  endpoints.topic = endpoints.participant->create_topic(
      std::string(airdrop::dds::kTransitions.name), type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (endpoints.topic == nullptr) throw std::runtime_error("cannot create topic");
  return endpoints;
}

void AddKeysize(const Options& options, fdds::PropertyPolicyQos& properties) {
  if (!options.keysize.empty()) {
    properties.properties().emplace_back("dds.sec.crypto.keysize", options.keysize);
  }
}

void Destroy(Endpoints& endpoints) {
  endpoints.participant->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(endpoints.participant);
}

fdds::Publisher* MakePublisher(Endpoints& endpoints) {
  fdds::PublisherQos qos = fdds::PUBLISHER_QOS_DEFAULT;
  qos.partition().push_back("airdrop.bench");
  fdds::Publisher* publisher = endpoints.participant->create_publisher(qos);
  if (publisher == nullptr) throw std::runtime_error("cannot create publisher");
  return publisher;
}

fdds::Subscriber* MakeSubscriber(Endpoints& endpoints) {
  fdds::SubscriberQos qos = fdds::SUBSCRIBER_QOS_DEFAULT;
  qos.partition().push_back("airdrop.bench");
  fdds::Subscriber* subscriber = endpoints.participant->create_subscriber(qos);
  if (subscriber == nullptr) throw std::runtime_error("cannot create subscriber");
  return subscriber;
}

void Report(int fd, const std::string& line) {
  if (write(fd, line.data(), line.size()) != static_cast<ssize_t>(line.size())) {
    std::fprintf(stderr, "cannot report result\n");
  }
}

// Reader process: takes `samples` batches (or stops 2 s after the last one,
// or after 120 s), then reports "received first last cpu out_of_order".
int RunReader(const Options& options, bool secure, int out) {
  Endpoints endpoints = MakeParticipant(options, secure, "replay");
  fdds::Subscriber* subscriber = MakeSubscriber(endpoints);
  fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
  if (options.profile.empty()) {
    qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    qos.resource_limits().max_samples = 4096;
    qos.resource_limits().max_instances = 1;
    qos.resource_limits().max_samples_per_instance = 4096;
    qos.resource_limits().allocated_samples = 64;
    qos.reliable_reader_qos().times.heartbeatResponseDelay = eprosima::fastrtps::Duration_t(0, 0);
    qos.endpoint().history_memory_policy =
        eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  } else if (subscriber->get_datareader_qos_from_profile(options.profile, qos) !=
             ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("no data_reader profile " + options.profile);
  }
  AddKeysize(options, qos.properties());
  fdds::DataReader* reader = subscriber->create_datareader(endpoints.topic, qos);
  if (reader == nullptr) throw std::runtime_error("cannot create reader");
  fdds::WaitSet waitset;
  reader->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
  waitset.attach_condition(reader->get_statuscondition());

  std::uint64_t received = 0;
  std::uint64_t next_sequence = 0;
  std::uint64_t out_of_order = 0;
  double first = 0;
  double last = 0;
  const double give_up = Now() + 120;
  airdrop::msg::TransitionBatch batch;
  fdds::SampleInfo info;
  while (received < options.samples && Now() < give_up && (received == 0 || Now() - last < 2.0)) {
    fdds::ConditionSeq active;
    waitset.wait(active, eprosima::fastrtps::Duration_t(0, 200000000));
    while (reader->take_next_sample(&batch, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      last = Now();
      if (received == 0) first = last;
      if (batch.sequence_number() != next_sequence) ++out_of_order;
      next_sequence = batch.sequence_number() + 1;
      ++received;
    }
  }
  // Let the writer see the last acknowledgements before going away.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  Destroy(endpoints);
  char line[256];
  std::snprintf(line, sizeof(line), "%llu %.9f %.9f %.6f %llu\n",
                static_cast<unsigned long long>(received), first, last, CpuSeconds(),
                static_cast<unsigned long long>(out_of_order));
  Report(out, line);
  return 0;
}

// Writer process: waits for the reader (30 s at most), writes `samples`
// batches, waits for their acknowledgement, then reports
// "matched match_s first_write cpu bytes".
int RunWriter(const Options& options, bool secure, int out) {
  const double start = Now();
  Endpoints endpoints = MakeParticipant(options, secure, "actor");
  fdds::Publisher* publisher = MakePublisher(endpoints);
  fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
  if (options.profile.empty()) {
    qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    qos.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(0, 100000000);
    qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    qos.resource_limits().max_samples = 1024;
    qos.resource_limits().max_instances = 1;
    qos.resource_limits().max_samples_per_instance = 1024;
    qos.resource_limits().allocated_samples = 64;
    qos.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 50000000);
    qos.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
    qos.data_sharing().off();
    qos.endpoint().history_memory_policy =
        eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  } else if (publisher->get_datawriter_qos_from_profile(options.profile, qos) !=
             ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("no data_writer profile " + options.profile);
  }
  AddKeysize(options, qos.properties());
  fdds::DataWriter* writer = publisher->create_datawriter(endpoints.topic, qos);
  if (writer == nullptr) throw std::runtime_error("cannot create writer");

  const double match_deadline = Now() + 30;
  fdds::PublicationMatchedStatus matched;
  while (Now() < match_deadline) {
    writer->get_publication_matched_status(matched);
    if (matched.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const double match_s = Now() - start;

  airdrop::msg::TransitionBatch batch;
  batch.actor_id("actor-0");
  batch.task(2);
  batch.state_dim(options.state_dim);
  batch.count(options.transitions);
  const std::size_t values = std::size_t{options.transitions} * options.state_dim;
  batch.states().assign(values, 0.25f);
  batch.next_states().assign(values, 0.5f);
  batch.actions().assign(options.transitions, 0.1f);
  batch.rewards().assign(options.transitions, 1.0f);
  batch.terminals().assign(options.transitions, 0);
  const std::size_t bytes = airdrop::msg::TransitionBatch::getCdrSerializedSize(batch);

  double first_write = 0;
  if (matched.current_count > 0) {
    first_write = Now();
    for (std::uint64_t i = 0; i < options.samples; ++i) {
      batch.sequence_number(i);
      while (!writer->write(&batch)) {
        // Full KEEP_ALL history: back-pressure, retry.
      }
    }
    writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(30, 0));
  }
  Destroy(endpoints);
  char line[256];
  std::snprintf(line, sizeof(line), "%d %.9f %.9f %.6f %zu\n", matched.current_count > 0 ? 1 : 0,
                match_s, first_write, CpuSeconds(), bytes);
  Report(out, line);
  return 0;
}

struct RunResult {
  bool ok = false;
  double match_s = 0;  // writer participant creation to matched
  double wall_s = 0;   // first write to last receipt
  double writer_cpu_s = 0;
  double reader_cpu_s = 0;
  std::uint64_t received = 0;
  std::uint64_t out_of_order = 0;
  std::size_t bytes = 0;
};

// Starts this program again as `role` (writer|reader) reporting on a pipe;
// returns the pid and the pipe's read end.
std::pair<pid_t, int> Spawn(const std::vector<std::string>& base_args, const std::string& role,
                            bool secure) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
  constexpr int kChildFd = 3;  // the write end, as the child sees it
  std::vector<std::string> args = base_args;
  args.insert(args.end(), {"--role", role, "--secure", secure ? "1" : "0", "--result-fd",
                           std::to_string(kChildFd)});
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], kChildFd);  // dup2 clears FD_CLOEXEC
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, "/proc/self/exe", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    throw std::runtime_error("posix_spawn failed");
  }
  return {pid, fds[0]};
}

std::string Collect(pid_t pid, int fd, int& status) {
  std::string line;
  char buffer[256];
  ssize_t n = 0;
  while ((n = read(fd, buffer, sizeof(buffer))) > 0) {
    line.append(buffer, static_cast<std::size_t>(n));
  }
  close(fd);
  waitpid(pid, &status, 0);
  return line;
}

RunResult RunOnce(const Options& options, const std::vector<std::string>& base_args, bool secure) {
  const auto [reader_pid, reader_fd] = Spawn(base_args, "reader", secure);
  const auto [writer_pid, writer_fd] = Spawn(base_args, "writer", secure);
  int writer_status = 0;
  int reader_status = 0;
  const std::string writer_line = Collect(writer_pid, writer_fd, writer_status);
  const std::string reader_line = Collect(reader_pid, reader_fd, reader_status);

  RunResult result;
  int matched = 0;
  double first_write = 0;
  unsigned long long received = 0;
  unsigned long long out_of_order = 0;
  double first = 0;
  double last = 0;
  if (std::sscanf(writer_line.c_str(), "%d %lf %lf %lf %zu", &matched, &result.match_s,
                  &first_write, &result.writer_cpu_s, &result.bytes) == 5 &&
      std::sscanf(reader_line.c_str(), "%llu %lf %lf %lf %llu", &received, &first, &last,
                  &result.reader_cpu_s, &out_of_order) == 5) {
    result.received = received;
    result.out_of_order = out_of_order;
    result.wall_s = matched ? last - first_write : 0;
    result.ok = matched && received == options.samples && WIFEXITED(writer_status) &&
                WEXITSTATUS(writer_status) == 0 && WIFEXITED(reader_status) &&
                WEXITSTATUS(reader_status) == 0;
  }
  return result;
}

std::string MakeTempPki() {
  std::string dir = (std::filesystem::temp_directory_path() / "airdrop-bench-pki.XXXXXX").string();
  if (mkdtemp(dir.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  const double start = Now();
  const std::string command = std::string("/bin/bash '") + AIRDROP_MAKE_SECURITY_SCRIPT +
                              "' --out '" + dir + "' >/dev/null";
  if (std::system(command.c_str()) != 0) throw std::runtime_error("make_security.sh failed");
  std::printf("make_security.sh: %.2f s\n", Now() - start);
  return dir;
}

Options Parse(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--samples") {
      options.samples = std::stoull(value());
    } else if (arg == "--transitions") {
      options.transitions = static_cast<std::uint32_t>(std::stoul(value()));
    } else if (arg == "--state-dim") {
      options.state_dim = static_cast<std::uint32_t>(std::stoul(value()));
    } else if (arg == "--profile") {
      options.profile = value();
    } else if (arg == "--mode") {
      options.mode = value();
    } else if (arg == "--repeat") {
      options.repeat = std::stoi(value());
    } else if (arg == "--keysize") {
      options.keysize = value();
    } else if (arg == "--security-dir") {
      options.security_dir = value();
    } else if (arg == "--domain") {
      options.domain = std::stoi(value());
    } else if (arg == "--role") {
      options.role = value();
    } else if (arg == "--secure") {
      options.secure = value() == "1";
    } else if (arg == "--result-fd") {
      options.result_fd = std::stoi(value());
    } else {
      throw std::runtime_error("unknown argument " + arg);
    }
  }
  if (options.mode != "plain" && options.mode != "secure" && options.mode != "both") {
    throw std::runtime_error("--mode must be plain, secure or both");
  }
  return options;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    Options options = Parse(argc, argv);
    if (options.role == "reader") return RunReader(options, options.secure, options.result_fd);
    if (options.role == "writer") return RunWriter(options, options.secure, options.result_fd);
    if (options.domain < 0) options.domain = PickDomain();
    const bool any_secure = options.mode != "plain";
    std::optional<std::filesystem::path> temp_pki;
    if (any_secure && options.security_dir.empty()) {
      options.security_dir = MakeTempPki();
      temp_pki = options.security_dir;
    }
    // What the writer and reader processes are started with.
    std::vector<std::string> base_args{argv[0],
                                       "--samples",
                                       std::to_string(options.samples),
                                       "--transitions",
                                       std::to_string(options.transitions),
                                       "--state-dim",
                                       std::to_string(options.state_dim),
                                       "--domain",
                                       std::to_string(options.domain)};
    if (!options.profile.empty()) base_args.insert(base_args.end(), {"--profile", options.profile});
    if (!options.keysize.empty()) base_args.insert(base_args.end(), {"--keysize", options.keysize});
    if (!options.security_dir.empty()) {
      base_args.insert(base_args.end(), {"--security-dir", options.security_dir});
    }
    std::vector<bool> kinds;
    if (options.mode != "secure") kinds.push_back(false);
    if (options.mode != "plain") kinds.push_back(true);
    std::vector<double> best(2, 1e30);
    bool all_ok = true;
    for (int r = 0; r < options.repeat; ++r) {
      for (bool secure : kinds) {
        const RunResult result = RunOnce(options, base_args, secure);
        all_ok = all_ok && result.ok;
        const double rate =
            result.wall_s > 0 ? static_cast<double>(result.received) / result.wall_s : 0;
        std::printf(
            "%-6s profile=%s received=%llu bytes=%zu keysize=%s: match %.2f s, wall %.3f s, "
            "%.0f samples/s (%.1f MB/s, %.0f k transitions/s), cpu writer %.2f s reader %.2f s%s\n",
            KindName(secure).c_str(),
            options.profile.empty() ? "keep_all" : options.profile.c_str(),
            static_cast<unsigned long long>(result.received), result.bytes,
            options.keysize.empty() ? "default" : options.keysize.c_str(), result.match_s,
            result.wall_s, rate, rate * static_cast<double>(result.bytes) / 1e6,
            rate * options.transitions / 1e3, result.writer_cpu_s, result.reader_cpu_s,
            result.ok ? "" : "  INCOMPLETE");
        std::fflush(stdout);
        if (result.ok) best[secure ? 1 : 0] = std::min(best[secure ? 1 : 0], result.wall_s);
      }
    }
    if (kinds.size() == 2 && best[0] < 1e29 && best[1] < 1e29) {
      std::printf("best wall: plain %.3f s, secure %.3f s, secure/plain %.2fx\n", best[0], best[1],
                  best[1] / best[0]);
    }
    if (temp_pki) std::filesystem::remove_all(*temp_pki);
    return all_ok ? 0 : 1;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "secure_transport_bench: %s\n", error.what());
    return 2;
  }
}
