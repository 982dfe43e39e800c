// airdrop-spy's line formats and flag parsing (no DDS traffic).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include "common/dds/participant.h"
#include "common/dds/security.h"
#include "spy/format.h"
#include "spy/spy.h"

namespace airdrop::dds::spy {
namespace {

TEST(SpyFormat, JsonHasTopicScalarsAndArraySummaries) {
  msg::TransitionBatch batch;
  batch.actor_id("actor-3");
  batch.actor_index(3);
  batch.sequence_number(12);
  batch.task(2);
  batch.state_dim(3);
  batch.count(2);
  batch.states({0.5f, 1.0f, -2.0f, 3.0f, 4.0f, 5.0f});
  batch.terminals({0, 1});
  EXPECT_EQ(FormatSample("transitions", batch, Format::kJson),
            "{\"topic\":\"transitions\",\"actor_id\":\"actor-3\",\"actor_index\":3,"
            "\"sequence_number\":12,\"task\":2,\"state_dim\":3,\"count\":2,\"weight_version\":0,"
            "\"states\":{\"len\":6,\"first\":[0.5,1,-2,3]},"
            "\"actions\":{\"len\":0,\"first\":[]},\"rewards\":{\"len\":0,\"first\":[]},"
            "\"next_states\":{\"len\":0,\"first\":[]},\"terminals\":{\"len\":2,\"first\":[0,1]},"
            "\"priorities\":{\"len\":0,\"first\":[]}}");
}

TEST(SpyFormat, TextIsOneReadableLine) {
  msg::EpisodeResult episode;
  episode.actor_id("actor-1");
  episode.steps(250);
  episode.win(true);
  episode.total_reward(-12.5f);
  EXPECT_EQ(FormatSample("episodes", episode, Format::kText),
            "episodes actor_id=\"actor-1\" actor_index=0 actor_episode=0 steps=250 win=true "
            "out_of_bounds=false total_reward=-12.5 weight_version=0");
  msg::ActorWeights weights;
  weights.version(7);
  weights.params({1, 2, 3, 4, 5});
  EXPECT_EQ(FormatSample("weights", weights, Format::kText),
            "weights version=7 task=0 layer_sizes=[0:] activations=[0:] params=[5: 1 2 3 4 ...]");
}

TEST(SpyFormat, JsonEscapesStringsAndNullsNonFiniteNumbers) {
  msg::ProcessStatus status;
  status.process("replay");
  status.note("table \"full\"\n\\");
  status.rate(std::numeric_limits<double>::quiet_NaN());
  const std::string line = FormatSample("status", status, Format::kJson);
  EXPECT_NE(line.find("\"note\":\"table \\\"full\\\"\\n\\\\\""), std::string::npos) << line;
  EXPECT_NE(line.find("\"rate\":null"), std::string::npos) << line;
  EXPECT_EQ(JsonQuote(std::string("a\x01z", 3)), "\"a\\u0001z\"");
}

TEST(SpyFormat, AcksShowIncarnationsAndPositions) {
  msg::StreamAck ack;
  ack.stream(1);
  ack.consumer_incarnation(0xfeedULL);
  ack.producer_incarnations({11, 12, 13, 14, 15});
  ack.next({100, 200, 300, 400, 500});
  EXPECT_EQ(FormatSample("acks", ack, Format::kText),
            "acks stream=1 consumer_incarnation=65261 producer_incarnations=[5: 11 12 13 14 ...] "
            "next=[5: 100 200 300 400 ...]");
  EXPECT_EQ(FormatSample("acks", ack, Format::kJson),
            "{\"topic\":\"acks\",\"stream\":1,\"consumer_incarnation\":65261,"
            "\"producer_incarnations\":{\"len\":5,\"first\":[11,12,13,14]},"
            "\"next\":{\"len\":5,\"first\":[100,200,300,400]}}");
  msg::StreamAck empty;
  EXPECT_EQ(FormatSample("acks", empty, Format::kText),
            "acks stream=0 consumer_incarnation=0 producer_incarnations=[0:] next=[0:]");
}

TEST(SpyFormat, ControlShowsTheCommandsName) {
  msg::Control stop;
  stop.command(msg::CONTROL_STOP);
  stop.episodes_done(200);
  stop.reason("episode budget reached");
  EXPECT_EQ(FormatSample("control", stop, Format::kText),
            "control command=CONTROL_STOP episodes_done=200 reason=\"episode budget reached\"");
  EXPECT_EQ(FormatSample("control", stop, Format::kJson),
            "{\"topic\":\"control\",\"command\":\"CONTROL_STOP\",\"episodes_done\":200,"
            "\"reason\":\"episode budget reached\"}");
  msg::Control checkpoint;
  checkpoint.command(msg::CONTROL_CHECKPOINT);
  EXPECT_EQ(FormatSample("control", checkpoint, Format::kText),
            "control command=CONTROL_CHECKPOINT episodes_done=0 reason=\"\"");
  // The wire values of the unsigned long the enum replaced.
  EXPECT_EQ(static_cast<uint32_t>(msg::CONTROL_NONE), 0u);
  EXPECT_EQ(static_cast<uint32_t>(msg::CONTROL_STOP), 1u);
  EXPECT_EQ(static_cast<uint32_t>(msg::CONTROL_CHECKPOINT), 2u);
  // A value the IDL does not define (a hostile or newer writer): its number.
  msg::Control unknown;
  unknown.command(static_cast<msg::ControlCommand>(7));
  EXPECT_EQ(FormatSample("control", unknown, Format::kJson),
            "{\"topic\":\"control\",\"command\":7,\"episodes_done\":0,\"reason\":\"\"}");
}

StatusOr<SpyOptions> Parse(std::initializer_list<const char*> args) {
  std::vector<const char*> argv;
  argv.reserve(args.size() + 1);
  argv.push_back("airdrop-spy");
  for (const char* arg : args) {
    argv.push_back(arg);
  }
  return ParseArgs(static_cast<int>(argv.size()), argv.data());
}

TEST(SpyArgs, ParsesFlagsAndTopics) {
  auto options = Parse({"--domain", "42", "--json", "--count=10", "--duration", "2.5", "weights",
                        "status", "weights"});
  ASSERT_TRUE(options.ok()) << options.status().message();
  EXPECT_EQ(options->domain_id, 42);
  EXPECT_EQ(options->format, Format::kJson);
  EXPECT_EQ(options->count, 10u);
  EXPECT_EQ(options->duration_s, 2.5);
  ASSERT_EQ(options->topics.size(), 2u);
  EXPECT_EQ(options->topics[0]->name, "airdrop/weights");
  EXPECT_EQ(options->topics[1]->name, "airdrop/status");
}

TEST(SpyArgs, DefaultsToAllTopicsEveryRunAndNoSecurity) {
  auto options = Parse({"--domain", "0"});
  ASSERT_TRUE(options.ok());
  ASSERT_EQ(kAllTopics.size(), 9u);
  ASSERT_EQ(options->topics.size(), kAllTopics.size());
  EXPECT_EQ(options->topics.back()->name, "airdrop/acks");
  EXPECT_EQ(options->format, Format::kText);
  EXPECT_FALSE(options->count.has_value());
  // "*" for every run, "" for writers in the default partition (Fast DDS
  // does not match those with "*").
  EXPECT_EQ(options->partitions, (std::vector<std::string>{"*", ""}));
  EXPECT_TRUE(options->run_id.empty());
  EXPECT_FALSE(options->secure);
  EXPECT_TRUE(options->security_dir.empty());
}

TEST(SpyArgs, AcksIsATopic) {
  auto options = Parse({"--domain", "0", "acks"});
  ASSERT_TRUE(options.ok()) << options.status().message();
  ASSERT_EQ(options->topics.size(), 1u);
  EXPECT_EQ(options->topics[0]->name, kAcks.name);
  EXPECT_EQ(options->topics[0]->profile, "acks");
}

TEST(SpyArgs, RunIdJoinsThatRunsPartitionOnly) {
  auto options = Parse({"--domain", "3", "--run-id", "exp-7.a_b"});
  ASSERT_TRUE(options.ok()) << options.status().message();
  EXPECT_EQ(options->run_id, "exp-7.a_b");
  EXPECT_EQ(options->partitions, (std::vector<std::string>{RunPartition("exp-7.a_b")}));
  EXPECT_EQ(options->partitions[0], "airdrop.exp-7.a_b");
  auto inline_value = Parse({"--domain", "3", "--run-id=r1"});
  ASSERT_TRUE(inline_value.ok()) << inline_value.status().message();
  EXPECT_EQ(inline_value->partitions, (std::vector<std::string>{"airdrop.r1"}));
}

TEST(SpyArgs, PartitionsAreTakenAsGivenOnceEach) {
  auto options = Parse(
      {"--domain", "3", "--partition", "airdrop.r*", "--partition=", "--partition", "airdrop.r*"});
  ASSERT_TRUE(options.ok()) << options.status().message();
  EXPECT_EQ(options->partitions, (std::vector<std::string>{"airdrop.r*", ""}));
  EXPECT_TRUE(options->run_id.empty());
}

TEST(SpyArgs, SecureUsesTheDefaultFolderUnlessOneIsGiven) {
  auto secure = Parse({"--domain", "3", "--secure"});
  ASSERT_TRUE(secure.ok()) << secure.status().message();
  EXPECT_TRUE(secure->secure);
  EXPECT_EQ(secure->security_dir, DefaultSecurityDir());
  auto with_dir = Parse({"--domain", "3", "--security-dir", "/etc/airdrop/pki"});
  ASSERT_TRUE(with_dir.ok()) << with_dir.status().message();
  EXPECT_TRUE(with_dir->secure) << "--security-dir implies --secure";
  EXPECT_EQ(with_dir->security_dir, "/etc/airdrop/pki");
  auto both = Parse({"--domain", "3", "--security-dir=/x", "--secure"});
  ASSERT_TRUE(both.ok()) << both.status().message();
  EXPECT_EQ(both->security_dir, "/x");
}

TEST(SpyArgs, MissingSecurityFilesAreNamed) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("airdrop-spy-format-test-" + std::to_string(static_cast<long>(getpid())));
  std::filesystem::create_directories(dir);
  auto options = Parse({"--domain", "3", "--security-dir", dir.c_str()});
  ASSERT_TRUE(options.ok()) << options.status().message();
  const Status status = CheckSecurityFiles(*options);
  std::filesystem::remove_all(dir);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find((dir / "monitor.pem").string()), std::string::npos)
      << status.message();
  EXPECT_NE(status.message().find("permissions-monitor.p7s"), std::string::npos)
      << status.message();
  auto plain = Parse({"--domain", "3"});
  ASSERT_TRUE(plain.ok());
  EXPECT_TRUE(CheckSecurityFiles(*plain).ok()) << "no --secure: nothing to check";
}

TEST(SpyArgs, ErrorsNameTheCulprit) {
  EXPECT_NE(Parse({"--domain", "1", "--verbose"}).status().message().find("'--verbose'"),
            std::string::npos);
  EXPECT_NE(Parse({"--domain", "1", "-v"}).status().message().find("'-v'"), std::string::npos);
  EXPECT_NE(Parse({"--domain", "1", "gradients"}).status().message().find("'gradients'"),
            std::string::npos);
  EXPECT_NE(Parse({"--domain", "233"}).status().message().find("'233'"), std::string::npos);
  EXPECT_NE(Parse({"--domain"}).status().message().find("needs a value"), std::string::npos);
  EXPECT_NE(Parse({}).status().message().find("--domain"), std::string::npos);
  EXPECT_NE(Parse({"--domain", "1", "--count", "0"}).status().message().find("--count"),
            std::string::npos);
  EXPECT_NE(Parse({"--domain", "1", "--duration", "-1"}).status().message().find("--duration"),
            std::string::npos);
  EXPECT_NE(Parse({"--domain", "1", "--json=yes"}).status().message().find("takes no value"),
            std::string::npos);
}

TEST(SpyArgs, BadRunPartitionAndSecurityFlagsAreNamed) {
  const auto message = [](std::initializer_list<const char*> args) {
    auto parsed = Parse(args);
    return parsed.ok() ? std::string("(parsed fine)") : parsed.status().message();
  };
  std::string error = message({"--domain", "1", "--run-id", "run/1"});
  EXPECT_NE(error.find("--run-id"), std::string::npos) << error;
  EXPECT_NE(error.find("'/'"), std::string::npos) << error;
  error = message({"--domain", "1", "--run-id", "bad id"});
  EXPECT_NE(error.find("--run-id"), std::string::npos) << error;
  error = message({"--domain", "1", "--run-id="});
  EXPECT_NE(error.find("--run-id"), std::string::npos) << error;
  error = message({"--domain", "1", "--run-id", std::string(65, 'a').c_str()});
  EXPECT_NE(error.find("--run-id"), std::string::npos) << error;
  error = message({"--domain", "1", "--run-id"});
  EXPECT_NE(error.find("'--run-id' needs a value"), std::string::npos) << error;
  error = message({"--domain", "1", "--partition"});
  EXPECT_NE(error.find("'--partition' needs a value"), std::string::npos) << error;
  error = message({"--domain", "1", "--run-id", "r1", "--partition", "airdrop.r2"});
  EXPECT_NE(error.find("'--run-id'"), std::string::npos) << error;
  EXPECT_NE(error.find("'--partition'"), std::string::npos) << error;
  error = message({"--domain", "1", "--secure=yes"});
  EXPECT_NE(error.find("'--secure' takes no value"), std::string::npos) << error;
  error = message({"--domain", "1", "--security-dir"});
  EXPECT_NE(error.find("'--security-dir' needs a value"), std::string::npos) << error;
  error = message({"--domain", "1", "--security-dir="});
  EXPECT_NE(error.find("--security-dir"), std::string::npos) << error;
}

TEST(SpyArgs, HelpNeedsNothingElse) {
  auto options = Parse({"--help"});
  ASSERT_TRUE(options.ok());
  EXPECT_TRUE(options->help);
  const std::string usage = Usage();
  for (const char* flag : {"--duration SEC", "--run-id ID", "--partition P", "--secure",
                           "--security-dir DIR", "acks"}) {
    EXPECT_NE(usage.find(flag), std::string::npos) << flag << " missing from:\n" << usage;
  }
}

}  // namespace
}  // namespace airdrop::dds::spy
