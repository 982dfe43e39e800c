// airdrop-spy's line formats and flag parsing (no DDS traffic).
#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include "common/dds/spy/format.h"
#include "common/dds/spy/spy.h"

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

TEST(SpyArgs, DefaultsToAllTopics) {
  auto options = Parse({"--domain", "0"});
  ASSERT_TRUE(options.ok());
  EXPECT_EQ(options->topics.size(), kAllTopics.size());
  EXPECT_EQ(options->format, Format::kText);
  EXPECT_FALSE(options->count.has_value());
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

TEST(SpyArgs, HelpNeedsNothingElse) {
  auto options = Parse({"--help"});
  ASSERT_TRUE(options.ok());
  EXPECT_TRUE(options->help);
  EXPECT_NE(Usage().find("--duration SEC"), std::string::npos);
}

}  // namespace
}  // namespace airdrop::dds::spy
