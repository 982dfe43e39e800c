// Fast DDS statistics (--statistics, NetworkOptions::statistics): a
// participant with them on publishes the _fastdds_statistics_* topics that a
// plain DataReader in the default partition receives, and airdrop-spy
// --statistics summarises them per entity, named by process and topic.
#include "spy/statistics.h"

#include <fastrtps/attributes/LibrarySettingsAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/statistics/topic_names.hpp>
#include <initializer_list>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "common/dds/messages.h"
#include "common/dds/participant.h"
#include "fastdds_statistics/fastdds_statistics_types.h"
#include "fastdds_statistics/fastdds_statistics_typesPubSubTypes.h"
#include "spy/spy.h"
#include "tests/dds/test_util.h"

namespace airdrop::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace st = airdrop_fdds::fastdds::statistics;
using eprosima::fastrtps::types::ReturnCode_t;
using std::chrono::milliseconds;
using std::chrono::seconds;

// A process of run `run_id` with Fast DDS statistics on, as --statistics makes it.
ParticipantOptions StatisticsMember(const std::string& run_id, const std::string& process) {
  ParticipantOptions options;
  options.run_id = run_id;
  options.role = "replay";
  options.process = process;
  options.network.statistics = true;
  return options;
}

ParticipantKey KeyOf(Participant& participant) {
  ParticipantKey key;
  const auto& prefix = participant.native().guid().guidPrefix.value;
  std::copy(std::begin(prefix), std::end(prefix), key.begin());
  return key;
}

using testing::Lines;

// The lines starting with `start` and holding every one of `parts`.
std::vector<std::string> Matching(const std::string& text, const std::string& start,
                                  const std::vector<std::string>& parts) {
  std::vector<std::string> found;
  for (const std::string& line : Lines(text)) {
    if (line.rfind(start, 0) != 0) continue;
    bool all = true;
    for (const std::string& part : parts) all = all && line.find(part) != std::string::npos;
    if (all) found.push_back(line);
  }
  return found;
}

// The integer after `key` (e.g. " data=") in `line`, or nullopt.
std::optional<std::uint64_t> Field(const std::string& line, const std::string& key) {
  const std::size_t at = line.find(key);
  if (at == std::string::npos) return std::nullopt;
  return std::stoull(line.substr(at + key.size()));
}

// Every endpoint of this process talks through the transports, as separate
// processes do. With Fast DDS's default intraprocess delivery, a writer and a
// reader in one process exchange no DATA or ACKNACK submessages at all, so
// DATA_COUNT and ACKNACK_COUNT would stay silent.
void DisableIntraprocessDelivery() {
  eprosima::fastrtps::LibrarySettingsAttributes settings =
      eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings();
  settings.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(settings);
}

// A writer -> reader pair on airdrop/sample_requests (RELIABLE: data,
// heartbeats, acknacks) between two participants with statistics on, with a
// thread publishing a request every 20 ms and the reader taking them.
class StatisticsPair {
 public:
  StatisticsPair(int domain, const std::string& run_id)
      : intraprocess_off_((DisableIntraprocessDelivery(), true)),
        writer_side_(domain, "stats-writer", StatisticsMember(run_id, "stat-writer")),
        reader_side_(domain, "stats-reader", StatisticsMember(run_id, "stat-reader")),
        writer_(writer_side_, kSampleRequests),
        reader_(reader_side_, kSampleRequests) {}
  ~StatisticsPair() { Stop(); }

  bool WaitForMatch() { return writer_.WaitForMatch(1, seconds(10)); }

  void Start() {
    thread_ = std::thread([this] {
      std::vector<msg::SampleRequest> taken;
      for (unsigned long long i = 0; i < 1500 && !stop_.load(); ++i) {
        msg::SampleRequest request;
        request.request_id(i);
        request.batch_size(64);
        (void)writer_.Write(request);
        received_ += reader_.Take(taken, 64);
        std::this_thread::sleep_for(milliseconds(20));
      }
    });
  }
  void Stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }

  Participant& writer_side() { return writer_side_; }
  Participant& reader_side() { return reader_side_; }
  std::uint64_t received() const { return received_.load(); }

 private:
  bool intraprocess_off_;
  Participant writer_side_;
  Participant reader_side_;
  SampleRequestWriter writer_;
  SampleRequestReader reader_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> received_{0};
  std::thread thread_;
};

// A raw Fast DDS reader of one EntityCount statistics topic: best-effort,
// volatile, in the default partition (the statistics writers' partition),
// with our generated copy of the type under Fast DDS's type name.
class RawEntityCountReader {
 public:
  RawEntityCountReader(Participant& participant, const char* topic_name)
      : participant_(participant) {
    auto* type = new st::EntityCountPubSubType();
    type->setName("eprosima::fastdds::statistics::EntityCount");
    topic_ = participant_.AcquireTopic(topic_name, fdds::TypeSupport(type));
    subscriber_ = participant_.native().create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    fdds::DataReaderQos qos = subscriber_->get_default_datareader_qos();
    qos.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
    qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
    qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    qos.history().depth = 16;
    qos.resource_limits().max_samples = 0;
    qos.resource_limits().max_instances = 0;
    qos.resource_limits().max_samples_per_instance = 16;
    reader_ = subscriber_->create_datareader(topic_, qos);
  }
  ~RawEntityCountReader() {
    if (reader_ != nullptr) subscriber_->delete_datareader(reader_);
    participant_.native().delete_subscriber(subscriber_);
    participant_.ReleaseTopic(topic_);
  }

  bool ok() const { return reader_ != nullptr; }

  // Takes every waiting sample; returns the highest count reported for an
  // entity whose GUID prefix is `prefix` and that is a user writer.
  std::uint64_t TakeMaxForWriterOf(const ParticipantKey& prefix, spy::Guid* guid) {
    std::uint64_t best = 0;
    st::EntityCount sample;
    fdds::SampleInfo info;
    while (reader_->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      spy::Guid g;
      std::copy(sample.guid().guidPrefix().value().begin(),
                sample.guid().guidPrefix().value().end(), g.begin());
      std::copy(sample.guid().entityId().value().begin(), sample.guid().entityId().value().end(),
                g.begin() + 12);
      if (spy::PrefixOf(g) == prefix && spy::KindOf(g) == spy::EntityKind::kWriter &&
          !spy::IsStatisticsEntity(g) && sample.count() > best) {
        best = sample.count();
        *guid = g;
      }
    }
    return best;
  }

 private:
  Participant& participant_;
  fdds::Topic* topic_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
};

TEST(Statistics, RawReaderGetsDataCountOfAWriterWithStatisticsOn) {
  const testing::TestDomain domain(20);
  // Plain participant, default partition, statistics off: the observer.
  Participant observer(domain.id(), "stats-observer");
  RawEntityCountReader data_count(observer, eprosima::fastdds::statistics::DATA_COUNT_TOPIC);
  ASSERT_TRUE(data_count.ok());
  StatisticsPair pair(domain.id(), "statrun");
  ASSERT_TRUE(pair.WaitForMatch());
  pair.Start();

  const ParticipantKey writer_prefix = KeyOf(pair.writer_side());
  spy::Guid writer_guid{};
  std::uint64_t count = 0;
  const auto give_up = std::chrono::steady_clock::now() + seconds(15);
  while ((count == 0 || pair.received() == 0) && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(milliseconds(100));
    count = std::max(count, data_count.TakeMaxForWriterOf(writer_prefix, &writer_guid));
  }
  pair.Stop();
  EXPECT_GT(pair.received(), 0u);
  ASSERT_GT(count, 0u) << "no DATA_COUNT sample from a writer of participant "
                       << spy::FormatPrefix(writer_prefix);
  // The writer participant has exactly one user writer: airdrop/sample_requests.
  EXPECT_EQ(spy::PrefixOf(writer_guid), writer_prefix) << spy::FormatGuid(writer_guid);
}

TEST(Statistics, SpyPrintsASummaryPerEntity) {
  const testing::TestDomain domain(21);
  StatisticsPair pair(domain.id(), "statrun");
  ASSERT_TRUE(pair.WaitForMatch());
  testing::Subprocess spy({AIRDROP_SPY_PATH, "--domain", domain.str(), "--statistics",
                           "--stats-period", "1.5", "--duration", "4"});
  pair.Start();
  const auto exit_code = spy.Finish(seconds(20));
  pair.Stop();
  ASSERT_TRUE(exit_code.has_value()) << "spy did not exit; output so far:\n" << spy.stdout_text();
  EXPECT_EQ(*exit_code, 0) << spy.stderr_text();
  const std::string& out = spy.stdout_text();

  // Periodic summaries, then the final one.
  EXPECT_GE(Matching(out, "stats report ", {"final=false"}).size(), 1u) << out;
  ASSERT_EQ(Matching(out, "stats report ", {"final=true"}).size(), 1u) << out;
  const std::string final_part = out.substr(out.find("final=true"));

  const std::string writer_prefix = spy::FormatPrefix(KeyOf(pair.writer_side()));
  const std::string reader_prefix = spy::FormatPrefix(KeyOf(pair.reader_side()));
  const auto writers = Matching(final_part, "stats writer " + writer_prefix + "|",
                                {" participant=stats-writer", " process=stat-writer",
                                 " run=statrun", " topic=airdrop/sample_requests", " resent="});
  ASSERT_EQ(writers.size(), 1u) << out;
  EXPECT_GT(Field(writers[0], " data=").value_or(0), 0u) << writers[0];
  EXPECT_GT(Field(writers[0], " heartbeats=").value_or(0), 0u) << writers[0];
  // Loopback loses nothing, usually; the count is reported either way.
  EXPECT_TRUE(Field(writers[0], " resent=").has_value()) << writers[0];

  const auto readers =
      Matching(final_part, "stats reader " + reader_prefix + "|",
               {" process=stat-reader", " topic=airdrop/sample_requests", " acknacks="});
  ASSERT_EQ(readers.size(), 1u) << out;
  EXPECT_GT(Field(readers[0], " acknacks=").value_or(0), 0u) << readers[0];

  // PHYSICAL_DATA names the process: both participants live in this one.
  const auto participants =
      Matching(final_part, "stats participant " + writer_prefix,
               {" process=stat-writer", " pid=" + std::to_string(getpid()) + " "});
  EXPECT_EQ(participants.size(), 1u) << out;
  EXPECT_FALSE(Matching(final_part, "stats latency ",
                        {" from=stat-writer", " to=stat-reader", " topic=airdrop/sample_requests"})
                   .empty())
      << out;
}

// A reliable writer whose KEEP_ALL reader is full re-sends what the reader
// refused (after each NACK): what RESENT_DATAS counts besides network loss.
// airdrop/transitions: writer KEEP_LAST 64, reader KEEP_ALL 16, heartbeats
// every 5 ms. The reader takes nothing for 300 ms out of every 400.
TEST(Statistics, SpyReportsResentDataOfAWriterWhoseReaderIsFull) {
  const testing::TestDomain domain(24);
  DisableIntraprocessDelivery();
  Participant writer_side(domain.id(), "stats-writer", StatisticsMember("statrun", "stat-actor"));
  Participant reader_side(domain.id(), "stats-reader", StatisticsMember("statrun", "stat-replay"));
  TransitionWriter writer(writer_side, kTransitions);
  TransitionReader reader(reader_side, kTransitions);
  ASSERT_TRUE(writer.WaitForMatch(1, seconds(10)));
  testing::Subprocess spy(
      {AIRDROP_SPY_PATH, "--domain", domain.str(), "--statistics", "--duration", "4"});
  std::atomic<bool> stop{false};
  std::uint64_t taken = 0;
  std::thread traffic([&] {
    msg::TransitionBatch batch;
    batch.actor_id("stat-actor");
    batch.state_dim(3);
    batch.count(4);
    batch.states().assign(12, 0.5f);
    std::vector<msg::TransitionBatch> batches;
    for (unsigned long long round = 0; round < 100 && !stop.load(); ++round) {
      for (int i = 0; i < 32; ++i) {
        batch.sequence_number(round * 32 + i);
        (void)writer.Write(batch);
      }
      std::this_thread::sleep_for(milliseconds(300));
      for (int i = 0; i < 10; ++i) {
        taken += reader.Take(batches, 64);
        std::this_thread::sleep_for(milliseconds(10));
      }
    }
  });
  const auto exit_code = spy.Finish(seconds(20));
  stop.store(true);
  traffic.join();
  ASSERT_TRUE(exit_code.has_value()) << "spy did not exit; output so far:\n" << spy.stdout_text();
  EXPECT_EQ(*exit_code, 0) << spy.stderr_text();
  EXPECT_GT(taken, 0u);
  const std::string& out = spy.stdout_text();
  const auto writers = Matching(out, "stats writer " + spy::FormatPrefix(KeyOf(writer_side)) + "|",
                                {" process=stat-actor", " topic=airdrop/transitions"});
  ASSERT_EQ(writers.size(), 1u) << out;
  EXPECT_GT(Field(writers[0], " resent=").value_or(0), 0u) << writers[0];
  const auto report = Matching(out, "stats report ", {"final=true"});
  ASSERT_EQ(report.size(), 1u) << out;
  EXPECT_GT(Field(report[0], " resent=").value_or(0), 0u) << report[0];
}

TEST(Statistics, SpyJsonWithRunIdListsOnlyThatRun) {
  const testing::TestDomain domain(22);
  StatisticsPair pair(domain.id(), "statrun");
  StatisticsPair other(domain.id(), "otherrun");
  ASSERT_TRUE(pair.WaitForMatch());
  ASSERT_TRUE(other.WaitForMatch());
  testing::Subprocess spy({AIRDROP_SPY_PATH, "--domain", domain.str(), "--run-id", "statrun",
                           "--statistics", "--json", "--duration", "3"});
  pair.Start();
  other.Start();
  const auto exit_code = spy.Finish(seconds(20));
  pair.Stop();
  other.Stop();
  ASSERT_TRUE(exit_code.has_value()) << "spy did not exit; output so far:\n" << spy.stdout_text();
  EXPECT_EQ(*exit_code, 0) << spy.stderr_text();
  const std::string& out = spy.stdout_text();
  for (const std::string& line : Lines(out)) {
    EXPECT_TRUE(line.rfind("{\"stats\":\"", 0) == 0 && line.back() == '}') << line;
  }
  const std::string writer_guid_start =
      "{\"stats\":\"writer\",\"guid\":\"" + spy::FormatPrefix(KeyOf(pair.writer_side())) + "|";
  const auto writers = Matching(out, writer_guid_start,
                                {"\"process\":\"stat-writer\"", "\"run\":\"statrun\"",
                                 "\"topic\":\"airdrop/sample_requests\"", "\"resent\":"});
  EXPECT_EQ(writers.size(), 1u) << out;
  EXPECT_EQ(out.find("otherrun"), std::string::npos) << out;
  EXPECT_EQ(Matching(out, "{\"stats\":\"report\"", {"\"final\":true"}).size(), 1u) << out;
}

TEST(Statistics, SpyWithoutStatisticsAnywhereSaysSo) {
  const testing::TestDomain domain(23);
  testing::Subprocess spy(
      {AIRDROP_SPY_PATH, "--domain", domain.str(), "--statistics", "--duration", "0.5"});
  const auto exit_code = spy.Finish(seconds(10));
  ASSERT_TRUE(exit_code.has_value());
  EXPECT_EQ(*exit_code, 0) << spy.stderr_text();
  const auto reports =
      Matching(spy.stdout_text(), "stats report ", {"final=true", "samples=0", "--statistics"});
  EXPECT_EQ(reports.size(), 1u) << spy.stdout_text();
}

TEST(Statistics, SpyCountNeedsTopicsWithStatistics) {
  testing::Subprocess spy({AIRDROP_SPY_PATH, "--domain", "1", "--statistics", "--count", "3"});
  const auto exit_code = spy.Finish(seconds(5));
  ASSERT_TRUE(exit_code.has_value());
  EXPECT_EQ(*exit_code, 2);
  EXPECT_NE(spy.stderr_text().find("--count"), std::string::npos) << spy.stderr_text();
}

// The table alone (no DDS): line formats, naming, the run filter.
class FakeNamer final : public spy::Namer {
 public:
  RunRoster::Identity Who(const ParticipantKey& prefix) const override {
    RunRoster::Identity who;
    if (prefix[0] == 1) {
      who.verdict = RunRoster::Verdict::kMember;
      who.claims = {"r1", "actor", "actor-1", 0, "airdrop-actor"};
    } else if (prefix[0] == 2) {
      who.verdict = RunRoster::Verdict::kForeign;
      who.claims = {"r2", "replay", "replay", 0, "airdrop replay"};
    }
    return who;
  }
  std::string TopicOf(const spy::Guid& guid) const override {
    return guid[15] == 0x03 ? "airdrop/transitions" : "";
  }
};

TEST(StatisticsTable, LinesNameEntitiesAndKeepTheHighestCount) {
  spy::StatisticsTable table;
  const spy::Guid writer{1, 0x0f, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0x01, 0x03};
  const spy::Guid reader{2, 0x0f, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0x02, 0x04};
  const spy::Guid statistics_writer{1, 0x0f, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0x08, 0, 0x62};
  using Counter = spy::StatisticsTable::Counter;
  table.SetCount(Counter::kData, writer, 10);
  table.SetCount(Counter::kData, writer, 7);  // late, older: ignored
  table.SetCount(Counter::kResent, writer, 2);
  table.SetCount(Counter::kAcknacks, reader, 5);
  table.SetCount(Counter::kData, statistics_writer, 99);
  table.AddThroughput(writer, 100);
  table.AddThroughput(writer, 300);
  table.AddHistoryLatency(writer, reader, 2000);
  const FakeNamer namer;
  const std::vector<std::string> text = table.Report(namer, spy::Format::kText, 2.0, true);
  ASSERT_EQ(text.size(), 6u);  // report, 2 participants, writer, reader, latency
  EXPECT_EQ(text[0],
            "stats report elapsed_s=2.0 final=true participants=2 writers=1 readers=1 resent=2 "
            "lost_packets=0 samples=8");
  EXPECT_EQ(text[1],
            "stats participant 01.0f.00.00.00.00.00.00.00.00.00.00 participant=airdrop-actor "
            "process=actor-1 role=actor run=r1 host=- user=- pid=- pdp_packets=0 edp_packets=0");
  EXPECT_EQ(text[2],
            "stats participant 02.0f.00.00.00.00.00.00.00.00.00.00 participant=\"airdrop replay\" "
            "process=replay role=replay run=r2 host=- user=- pid=- pdp_packets=0 edp_packets=0");
  EXPECT_EQ(text[3],
            "stats writer 01.0f.00.00.00.00.00.00.00.00.00.00|0.0.1.3 participant=airdrop-actor "
            "process=actor-1 role=actor run=r1 topic=airdrop/transitions data=10 resent=2 "
            "heartbeats=0 gaps=0 throughput_mean_Bps=200 throughput_max_Bps=300");
  EXPECT_EQ(
      text[4],
      "stats reader 02.0f.00.00.00.00.00.00.00.00.00.00|0.0.2.4 participant=\"airdrop replay\" "
      "process=replay role=replay run=r2 topic=- acknacks=5 nackfrags=0 "
      "throughput_mean_Bps=- throughput_max_Bps=-");
  EXPECT_EQ(text[5],
            "stats latency 01.0f.00.00.00.00.00.00.00.00.00.00|0.0.1.3 -> "
            "02.0f.00.00.00.00.00.00.00.00.00.00|0.0.2.4 from=actor-1 to=replay "
            "topic=airdrop/transitions mean_us=2.0 max_us=2.0 samples=1");

  const std::vector<std::string> json = table.Report(namer, spy::Format::kJson, 2.0, false, "r1");
  ASSERT_EQ(json.size(), 4u);  // report, r1's participant, its writer, the latency (one side in r1)
  EXPECT_EQ(json[2],
            "{\"stats\":\"writer\",\"guid\":\"01.0f.00.00.00.00.00.00.00.00.00.00|0.0.1.3\","
            "\"participant\":\"airdrop-actor\",\"process\":\"actor-1\",\"role\":\"actor\","
            "\"run\":\"r1\",\"topic\":\"airdrop/transitions\",\"data\":10,\"resent\":2,"
            "\"heartbeats\":0,\"gaps\":0,\"throughput_mean_Bps\":200,\"throughput_max_Bps\":300}");
  EXPECT_EQ(json[0].rfind("{\"stats\":\"report\",\"elapsed_s\":2.0,\"final\":false,", 0), 0u)
      << json[0];
}

TEST(StatisticsTable, LocatorsAndUnknownParticipants) {
  spy::Locator udp;
  udp.kind = 1;
  udp.port = 7411;
  udp.address[12] = 127, udp.address[15] = 1;
  EXPECT_EQ(spy::FormatLocator(udp), "UDPv4:127.0.0.1:7411");
  spy::Locator shm;
  shm.kind = 16;
  shm.port = 3;
  EXPECT_EQ(spy::FormatLocator(shm), "SHM:3");
  spy::StatisticsTable table;
  const ParticipantKey stranger{9};
  const ParticipantKey actor{1};
  table.SetLost(stranger, actor, udp, 3, 300);
  const auto lines = table.Report(FakeNamer(), spy::Format::kText, 1.0, true);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NE(lines[0].find(" lost_packets=3 "), std::string::npos) << lines[0];
  EXPECT_EQ(lines[1],
            "stats lost 09.00.00.00.00.00.00.00.00.00.00.00 -> 01.00.00.00.00.00.00.00.00.00.00.00 "
            "from=? to=actor-1 locator=UDPv4:127.0.0.1:7411 packets=3 bytes=300");
}

TEST(StatisticsArgs, StatisticsReadsNoTopicUnlessNamed) {
  const auto parse = [](std::initializer_list<const char*> args) {
    std::vector<const char*> argv;
    argv.reserve(args.size() + 1);
    argv.push_back("airdrop-spy");
    for (const char* arg : args) argv.push_back(arg);
    return spy::ParseArgs(static_cast<int>(argv.size()), argv.data());
  };
  auto options = parse({"--domain", "3", "--statistics"});
  ASSERT_TRUE(options.ok()) << options.status().message();
  EXPECT_TRUE(options->statistics);
  EXPECT_TRUE(options->topics.empty());
  EXPECT_EQ(options->stats_period_s, 5.0);
  options = parse({"--domain", "3", "--stats-period=0.5", "status"});
  ASSERT_TRUE(options.ok()) << options.status().message();
  EXPECT_TRUE(options->statistics);
  EXPECT_EQ(options->stats_period_s, 0.5);
  ASSERT_EQ(options->topics.size(), 1u);
  EXPECT_EQ(options->topics[0]->short_name, "status");
  options = parse({"--domain", "3"});
  ASSERT_TRUE(options.ok());
  EXPECT_FALSE(options->statistics);
  EXPECT_EQ(options->topics.size(), kAllTopics.size());
  EXPECT_FALSE(parse({"--domain", "3", "--stats-period", "0"}).ok());
  EXPECT_FALSE(parse({"--domain", "3", "--statistics=yes"}).ok());
  EXPECT_TRUE(parse({"--domain", "3", "--statistics", "--count", "2", "status"}).ok());
  EXPECT_NE(spy::Usage().find("--statistics"), std::string::npos);
}

}  // namespace
}  // namespace airdrop::dds
