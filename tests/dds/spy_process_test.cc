// airdrop-spy run as a subprocess, as an operator would.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <string>
#include <thread>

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
        status(participant, kStatus) {}

  bool WaitForMatch(std::chrono::nanoseconds timeout) const {
    return transitions.WaitForMatch(1, timeout) && sample_requests.WaitForMatch(1, timeout) &&
           sample_batches.WaitForMatch(1, timeout) && priority_updates.WaitForMatch(1, timeout) &&
           weights.WaitForMatch(1, timeout) && episodes.WaitForMatch(1, timeout) &&
           control.WaitForMatch(1, timeout) && status.WaitForMatch(1, timeout);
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
  }

  TransitionWriter transitions;
  SampleRequestWriter sample_requests;
  SampleBatchWriter sample_batches;
  PriorityUpdateWriter priority_updates;
  WeightsWriter weights;
  EpisodeWriter episodes;
  ControlWriter control;
  StatusWriter status;
};

TEST(Spy, PrintsEveryTopicAsJsonLines) {
  const testing::TestDomain domain(4);
  testing::Subprocess spy({AIRDROP_SPY_PATH, "--domain", domain.str(), "--json", "--count", "24"});
  Participant participant(domain.id(), "spy-test-publisher");
  AllWriters writers(participant);
  ASSERT_TRUE(writers.WaitForMatch(seconds(10))) << spy.stderr_text();

  // The spy reads lossless topics best-effort and may match a writer a moment
  // after the writer matched it, so publish rounds until it has seen enough.
  std::atomic<bool> spy_done{false};
  std::thread publisher([&] {
    for (unsigned long long round = 0; round < 100 && !spy_done.load(); ++round) {
      writers.PublishRound(round);
      std::this_thread::sleep_for(milliseconds(100));
    }
  });
  const auto exit_code = spy.Finish(seconds(15));
  spy_done.store(true);
  publisher.join();

  ASSERT_TRUE(exit_code.has_value()) << "spy did not exit; output so far:\n" << spy.stdout_text();
  EXPECT_EQ(*exit_code, 0) << spy.stderr_text();
  const std::string& out = spy.stdout_text();
  for (const TopicSpec& topic : kAllTopics) {
    EXPECT_NE(out.find("{\"topic\":\"" + std::string(topic.short_name) + "\""), std::string::npos)
        << "no " << topic.short_name << " line in:\n"
        << out;
  }
  EXPECT_NE(out.find("\"states\":{\"len\":192,\"first\":[0.5,0.5,0.5,0.5]}"), std::string::npos)
      << out;
  EXPECT_NE(out.find("\"reason\":\"say \\\"hi\\\"\""), std::string::npos) << out;
  std::size_t lines = 0;
  for (std::size_t begin = 0, end; (end = out.find('\n', begin)) != std::string::npos;
       begin = end + 1) {
    const std::string line = out.substr(begin, end - begin);
    EXPECT_TRUE(line.front() == '{' && line.back() == '}') << line;
    ++lines;
  }
  EXPECT_EQ(lines, 24u);
}

TEST(Spy, SeesNewestWeightsPublishedBeforeItStarted) {
  const testing::TestDomain domain(5);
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

TEST(Spy, HelpPrintsUsage) {
  testing::Subprocess spy({AIRDROP_SPY_PATH, "--help"});
  const auto exit_code = spy.Finish(seconds(5));
  ASSERT_TRUE(exit_code.has_value());
  EXPECT_EQ(*exit_code, 0);
  EXPECT_NE(spy.stdout_text().find("usage: airdrop-spy --domain D"), std::string::npos);
}

}  // namespace
}  // namespace airdrop::dds
