// airdrop-spy run as a subprocess, as an operator would: every topic of a
// run, partitions (--run-id, the default "*" + ""), --secure, flag errors.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "common/dds/messages.h"
#include "common/dds/participant.h"
#include "tests/dds/test_util.h"

namespace airdrop::dds {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

struct AllWriters {
  explicit AllWriters(Participant& participant)
      : transitions(participant, kTransitions),
        sample_requests(participant, kSampleRequests),
        sample_batches(participant, kSampleBatches),
        priority_updates(participant, kPriorityUpdates),
        weights(participant, kWeights),
        episodes(participant, kEpisodes),
        control(participant, kControl),
        status(participant, kStatus),
        acks(participant, kAcks) {}

  bool WaitForMatch(std::chrono::nanoseconds timeout) const {
    return transitions.WaitForMatch(1, timeout) && sample_requests.WaitForMatch(1, timeout) &&
           sample_batches.WaitForMatch(1, timeout) && priority_updates.WaitForMatch(1, timeout) &&
           weights.WaitForMatch(1, timeout) && episodes.WaitForMatch(1, timeout) &&
           control.WaitForMatch(1, timeout) && status.WaitForMatch(1, timeout) &&
           acks.WaitForMatch(1, timeout);
  }

  // One sample on every topic. Failures are ignored: the caller repeats.
  void PublishRound(unsigned long long round) {
    msg::TransitionBatch batch;
    batch.actor_id("actor-7");
    batch.sequence_number(round);
    batch.state_dim(3);
    batch.count(64);
    batch.states().assign(192, 0.5f);
    (void)transitions.Write(batch);
    msg::SampleRequest request;
    request.request_id(round);
    request.batch_size(64);
    (void)sample_requests.Write(request);
    msg::SampleBatch sample;
    sample.request_id(round);
    sample.keys({1, 2, 3});
    (void)sample_batches.Write(sample);
    msg::PriorityUpdate update;
    update.request_id(round);
    update.keys({1, 2, 3});
    update.abs_td_errors({0.5f, 0.25f, 0.125f});
    (void)priority_updates.Write(update);
    msg::ActorWeights actor_weights;
    actor_weights.version(round + 1);
    (void)weights.Write(actor_weights);
    msg::EpisodeResult episode;
    episode.actor_id("actor-7");
    episode.win(true);
    (void)episodes.Write(episode);
    msg::Control command;
    command.reason("say \"hi\"");
    (void)control.Write(command);
    msg::ProcessStatus process_status;
    process_status.process("learner");
    (void)status.Write(process_status);
    msg::StreamAck ack;
    ack.stream(1);
    ack.consumer_incarnation(0xabcULL);
    ack.producer_incarnations({77});
    ack.next({round + 1000});
    (void)acks.Write(ack);
  }

  TransitionWriter transitions;
  SampleRequestWriter sample_requests;
  SampleBatchWriter sample_batches;
  PriorityUpdateWriter priority_updates;
  WeightsWriter weights;
  EpisodeWriter episodes;
  ControlWriter control;
  StatusWriter status;
  AckWriter acks;
};

// A participant of run `run_id` (its endpoints in RunPartition(run_id)), as
// the run's processes make theirs.
ParticipantOptions RunMember(const std::string& run_id, const std::string& process) {
  ParticipantOptions options;
  options.run_id = run_id;
  options.role = "replay";
  options.process = process;
  return options;
}

using testing::Lines;

// Publishes one status sample per writer every 50 ms, until Stop() or 20 s.
class StatusPublisher {
 public:
  struct Source {
    StatusWriter* writer;
    std::string process;
  };
  explicit StatusPublisher(std::vector<Source> sources)
      : sources_(std::move(sources)), thread_([this] {
          for (int round = 0; round < 400 && !stop_.load(); ++round) {
            for (const Source& source : sources_) {
              msg::ProcessStatus status;
              status.process(source.process);
              status.steps(static_cast<unsigned long long>(round));
              (void)source.writer->Write(status);
            }
            std::this_thread::sleep_for(milliseconds(50));
          }
        }) {}
  ~StatusPublisher() { Stop(); }
  void Stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }

 private:
  std::vector<Source> sources_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

TEST(Spy, PrintsEveryTopicOfARunAsJsonLines) {
  const testing::TestDomain domain(4);
  // 5 rounds of the 9 topics: each topic appears even if the spy's reader of
  // one of them matched a round late.
  constexpr int kLines = 5 * static_cast<int>(kAllTopics.size());
  testing::Subprocess spy({AIRDROP_SPY_PATH, "--domain", domain.str(), "--run-id", "spyrun",
                           "--json", "--count", std::to_string(kLines)});
  Participant participant(domain.id(), "spy-test-publisher", RunMember("spyrun", "replay"));
  ASSERT_EQ(participant.partitions(), (std::vector<std::string>{"airdrop.spyrun"}));
  AllWriters writers(participant);
  ASSERT_TRUE(writers.WaitForMatch(seconds(10))) << spy.stderr_text();

  // The spy reads lossless topics best-effort and may match a writer a moment
  // after the writer matched it, so publish rounds until it has seen enough.
  std::atomic<bool> spy_done{false};
  std::thread publisher([&] {
    for (unsigned long long round = 0; round < 150 && !spy_done.load(); ++round) {
      writers.PublishRound(round);
      std::this_thread::sleep_for(milliseconds(100));
    }
  });
  const auto exit_code = spy.Finish(seconds(20));
  spy_done.store(true);
  publisher.join();

  ASSERT_TRUE(exit_code.has_value()) << "spy did not exit; output so far:\n" << spy.stdout_text();
  EXPECT_EQ(*exit_code, 0) << spy.stderr_text();
  const std::string& out = spy.stdout_text();
  ASSERT_EQ(kAllTopics.size(), 9u);
  for (const TopicSpec& topic : kAllTopics) {
    EXPECT_NE(out.find("{\"topic\":\"" + std::string(topic.short_name) + "\""), std::string::npos)
        << "no " << topic.short_name << " line in:\n"
        << out;
  }
  EXPECT_NE(out.find("\"states\":{\"len\":192,\"first\":[0.5,0.5,0.5,0.5]}"), std::string::npos)
      << out;
  EXPECT_NE(out.find("\"reason\":\"say \\\"hi\\\"\""), std::string::npos) << out;
  EXPECT_NE(out.find("{\"topic\":\"acks\",\"stream\":1,\"consumer_incarnation\":2748,"
                     "\"producer_incarnations\":{\"len\":1,\"first\":[77]},"
                     "\"next\":{\"len\":1,\"first\":[10"),
            std::string::npos)
      << out;
  const std::vector<std::string> lines = Lines(out);
  for (const std::string& line : lines) {
    EXPECT_TRUE(!line.empty() && line.front() == '{' && line.back() == '}') << line;
  }
  EXPECT_EQ(lines.size(), static_cast<std::size_t>(kLines));
}

// By default the spy joins "*" and "": every run's partition, and writers
// of the default partition (which Fast DDS does not match with "*" alone).
TEST(Spy, DefaultSeesEveryRunAndUnpartitionedWriters) {
  const testing::TestDomain domain(7);
  testing::Subprocess spy(
      {AIRDROP_SPY_PATH, "--domain", domain.str(), "--json", "--count", "60", "status"});
  Participant run_a(domain.id(), "spy-test-run-a", RunMember("run-a", "replay"));
  Participant run_b(domain.id(), "spy-test-run-b", RunMember("run-b", "replay"));
  Participant plain(domain.id(), "spy-test-plain");  // no run: default partition
  ASSERT_TRUE(plain.partitions().empty());
  StatusWriter writer_a(run_a, kStatus);
  StatusWriter writer_b(run_b, kStatus);
  StatusWriter writer_plain(plain, kStatus);
  ASSERT_TRUE(writer_a.WaitForMatch(1, seconds(10))) << "run-a\n" << spy.stderr_text();
  ASSERT_TRUE(writer_b.WaitForMatch(1, seconds(10))) << "run-b\n" << spy.stderr_text();
  ASSERT_TRUE(writer_plain.WaitForMatch(1, seconds(10))) << "unpartitioned writer not matched\n"
                                                         << spy.stderr_text();

  StatusPublisher publisher({{&writer_a, "status-of-run-a"},
                             {&writer_b, "status-of-run-b"},
                             {&writer_plain, "status-of-no-run"}});
  const auto exit_code = spy.Finish(seconds(20));
  publisher.Stop();
  ASSERT_TRUE(exit_code.has_value()) << "spy did not exit; output so far:\n" << spy.stdout_text();
  EXPECT_EQ(*exit_code, 0) << spy.stderr_text();
  for (const char* process : {"status-of-run-a", "status-of-run-b", "status-of-no-run"}) {
    EXPECT_NE(spy.stdout_text().find("\"process\":\"" + std::string(process) + "\""),
              std::string::npos)
        << "no line from " << process << " in:\n"
        << spy.stdout_text();
  }
}

// --run-id ID: the samples of run ID, and none of another run or of no run.
TEST(Spy, RunIdSeesOnlyThatRun) {
  const testing::TestDomain domain(8);
  testing::Subprocess spy_run({AIRDROP_SPY_PATH, "--domain", domain.str(), "--run-id", "spyrun",
                               "--json", "--count", "40", "status"});
  testing::Subprocess spy_other({AIRDROP_SPY_PATH, "--domain", domain.str(), "--run-id", "other",
                                 "--json", "--count", "40", "status"});
  Participant run(domain.id(), "spy-test-run", RunMember("spyrun", "replay"));
  Participant other(domain.id(), "spy-test-other", RunMember("other", "replay"));
  Participant plain(domain.id(), "spy-test-plain");
  StatusWriter writer_run(run, kStatus);
  StatusWriter writer_other(other, kStatus);
  StatusWriter writer_plain(plain, kStatus);
  // Each run's writer matches its own spy (one reader).
  ASSERT_TRUE(writer_run.WaitForMatch(1, seconds(10))) << spy_run.stderr_text();
  ASSERT_TRUE(writer_other.WaitForMatch(1, seconds(10))) << spy_other.stderr_text();

  StatusPublisher publisher({{&writer_run, "status-of-spyrun"},
                             {&writer_other, "status-of-other"},
                             {&writer_plain, "status-of-no-run"}});
  // Both spies have been up as long; neither may have matched the other
  // run's writer, nor the unpartitioned one.
  std::this_thread::sleep_for(milliseconds(500));
  EXPECT_EQ(writer_run.MatchedSubscriptions(), 1);
  EXPECT_EQ(writer_other.MatchedSubscriptions(), 1);
  EXPECT_EQ(writer_plain.MatchedSubscriptions(), 0);
  const auto run_exit = spy_run.Finish(seconds(20));
  const auto other_exit = spy_other.Finish(seconds(5));
  publisher.Stop();

  struct Case {
    const testing::Subprocess& spy;
    std::optional<int> exit_code;
    std::string want;
  };
  for (const Case& c : {Case{spy_run, run_exit, "status-of-spyrun"},
                        Case{spy_other, other_exit, "status-of-other"}}) {
    ASSERT_TRUE(c.exit_code.has_value()) << c.want << ": spy did not exit; output so far:\n"
                                         << c.spy.stdout_text();
    EXPECT_EQ(*c.exit_code, 0) << c.spy.stderr_text();
    const std::vector<std::string> lines = Lines(c.spy.stdout_text());
    EXPECT_EQ(lines.size(), 40u) << c.spy.stdout_text();
    for (const std::string& line : lines) {
      EXPECT_NE(line.find("\"process\":\"" + c.want + "\""), std::string::npos)
          << "a spy of " << c.want << " printed: " << line;
    }
  }
}

TEST(Spy, SeesNewestWeightsPublishedBeforeItStarted) {
  const testing::TestDomain domain(5);
  // No run: the writer is in the default partition, which the spy joins by default.
  Participant participant(domain.id(), "spy-test-learner");
  WeightsWriter writer(participant, kWeights);
  for (unsigned long long version = 1; version <= 5; ++version) {
    msg::ActorWeights weights;
    weights.version(version);
    ASSERT_TRUE(writer.Write(weights));
  }
  testing::Subprocess spy(
      {AIRDROP_SPY_PATH, "--domain", domain.str(), "--count", "1", "--duration", "10", "weights"});
  const auto exit_code = spy.Finish(seconds(15));
  ASSERT_TRUE(exit_code.has_value());
  EXPECT_EQ(*exit_code, 0) << spy.stderr_text();
  EXPECT_EQ(spy.stdout_text().rfind("weights version=5 ", 0), 0u) << spy.stdout_text();
}

TEST(Spy, StopsCleanlyOnSigint) {
  const testing::TestDomain domain(6);
  testing::Subprocess spy({AIRDROP_SPY_PATH, "--domain", domain.str(), "status"});
  // Once its reader matches, the spy has its signals blocked and is running.
  Participant participant(domain.id(), "spy-test-status");
  StatusWriter writer(participant, kStatus);
  ASSERT_TRUE(writer.WaitForMatch(1, seconds(10)));
  spy.Signal(SIGINT);
  const auto exit_code = spy.Finish(seconds(5));
  ASSERT_TRUE(exit_code.has_value()) << "spy ignored SIGINT";
  EXPECT_EQ(*exit_code, 0) << spy.stderr_text();
}

TEST(Spy, UnknownFlagFailsNamingIt) {
  testing::Subprocess spy({AIRDROP_SPY_PATH, "--domain", "1", "--frobnicate"});
  const auto exit_code = spy.Finish(seconds(5));
  ASSERT_TRUE(exit_code.has_value());
  EXPECT_NE(*exit_code, 0);
  EXPECT_NE(spy.stderr_text().find("--frobnicate"), std::string::npos) << spy.stderr_text();
  EXPECT_TRUE(spy.stdout_text().empty());
}

TEST(Spy, UnknownTopicFailsNamingIt) {
  testing::Subprocess spy({AIRDROP_SPY_PATH, "--domain", "1", "weights", "gradients"});
  const auto exit_code = spy.Finish(seconds(5));
  ASSERT_TRUE(exit_code.has_value());
  EXPECT_NE(*exit_code, 0);
  EXPECT_NE(spy.stderr_text().find("'gradients'"), std::string::npos) << spy.stderr_text();
}

// A folder made by mkdtemp, removed (with its contents) on destruction.
class TempDir {
 public:
  TempDir() {
    std::string pattern = "/tmp/airdrop-spy-test-XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) {
      throw std::runtime_error("mkdtemp failed");
    }
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// --security-dir: the spy, as "monitor", reads a secure run (its default
// partitions "*" and "" pass the monitor's permissions) and nothing of a
// participant without security.
TEST(Spy, SecureSpyReadsASecureRunOnly) {
  const TempDir pki;
  testing::Subprocess make_pki({"/bin/bash", AIRDROP_MAKE_SECURITY_SCRIPT, "--out", pki.path()});
  const auto made = make_pki.Finish(seconds(30));
  ASSERT_TRUE(made.has_value() && *made == 0) << "make_security.sh failed:\n"
                                              << make_pki.stdout_text() << make_pki.stderr_text();

  const testing::TestDomain domain(9);
  testing::Subprocess spy({AIRDROP_SPY_PATH, "--domain", domain.str(), "--security-dir", pki.path(),
                           "--json", "--count", "30", "status", "acks"});
  ParticipantOptions secure_options = RunMember("spyrun", "replay");
  secure_options.security_dir = pki.path();
  Participant secure(domain.id(), "spy-test-secure-replay", secure_options);
  Participant plain(domain.id(), "spy-test-plain");
  StatusWriter secure_status(secure, kStatus);
  AckWriter secure_acks(secure, kAcks);
  StatusWriter plain_status(plain, kStatus);
  ASSERT_TRUE(secure_status.WaitForMatch(1, seconds(15))) << spy.stderr_text();
  ASSERT_TRUE(secure_acks.WaitForMatch(1, seconds(15))) << spy.stderr_text();

  std::atomic<bool> spy_done{false};
  std::thread publisher([&] {
    for (unsigned long long round = 0; round < 300 && !spy_done.load(); ++round) {
      msg::ProcessStatus status;
      status.process("secure-replay");
      (void)secure_status.Write(status);
      status.process("plain-writer");
      (void)plain_status.Write(status);
      msg::StreamAck ack;
      ack.stream(1);
      ack.next({round});
      (void)secure_acks.Write(ack);
      std::this_thread::sleep_for(milliseconds(50));
    }
  });
  const auto exit_code = spy.Finish(seconds(20));
  spy_done.store(true);
  publisher.join();
  EXPECT_EQ(plain_status.MatchedSubscriptions(), 0) << "a secure spy matched a plain writer";

  ASSERT_TRUE(exit_code.has_value()) << "spy did not exit; output so far:\n" << spy.stdout_text();
  EXPECT_EQ(*exit_code, 0) << spy.stderr_text();
  const std::string& out = spy.stdout_text();
  EXPECT_NE(out.find("\"process\":\"secure-replay\""), std::string::npos) << out;
  EXPECT_NE(out.find("{\"topic\":\"acks\",\"stream\":1,"), std::string::npos) << out;
  EXPECT_EQ(out.find("plain-writer"), std::string::npos) << out;
  EXPECT_EQ(Lines(out).size(), 30u) << out;
}

TEST(Spy, MissingSecurityFilesFailNamingThem) {
  testing::Subprocess spy({AIRDROP_SPY_PATH, "--domain", "1", "--security-dir",
                           "/nonexistent/airdrop-spy-pki", "status"});
  const auto exit_code = spy.Finish(seconds(5));
  ASSERT_TRUE(exit_code.has_value());
  EXPECT_EQ(*exit_code, 2) << spy.stderr_text();
  EXPECT_NE(spy.stderr_text().find("/nonexistent/airdrop-spy-pki/monitor.pem"), std::string::npos)
      << spy.stderr_text();
  EXPECT_TRUE(spy.stdout_text().empty());
}

TEST(Spy, BadRunIdFailsNamingTheFlag) {
  testing::Subprocess spy({AIRDROP_SPY_PATH, "--domain", "1", "--run-id", "run/1"});
  const auto exit_code = spy.Finish(seconds(5));
  ASSERT_TRUE(exit_code.has_value());
  EXPECT_EQ(*exit_code, 2);
  EXPECT_NE(spy.stderr_text().find("--run-id"), std::string::npos) << spy.stderr_text();
}

TEST(Spy, HelpPrintsUsage) {
  testing::Subprocess spy({AIRDROP_SPY_PATH, "--help"});
  const auto exit_code = spy.Finish(seconds(5));
  ASSERT_TRUE(exit_code.has_value());
  EXPECT_EQ(*exit_code, 0);
  EXPECT_NE(spy.stdout_text().find("usage: airdrop-spy --domain D"), std::string::npos);
}

}  // namespace
}  // namespace airdrop::dds
