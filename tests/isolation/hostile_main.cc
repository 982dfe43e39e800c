// airdrop-hostile: a DDS participant that misbehaves on a running airdrop
// cluster's domain, for the isolation tests (tests/isolation): it is what
// another team's run, a stuck monitoring tool, a misconfigured node or an
// attacker could do. Raw Fast DDS with its own copy of the wire types whose
// sequences are unbounded (generated from idl/airdrop.idl with the bounds
// stripped), so it can also send what the real types cannot (a 4 M
// transition batch). It links nothing of airdrop.
//
// usage: airdrop-hostile --domain D --act ACT [--partition P] [--as ROLE:PROCESS:RUN]
//                        [--duration SEC] [--task 1|2]
// ACT: stuck-reader | control-stop | zero-weights | winning-episodes |
//      impostor-status | absurd-rewards | impossible-rewards | huge-batch |
//      far-sequence
// --as makes it announce itself as a member of run RUN (the discovery
// properties airdrop.run_id / role / process that airdrop processes
// announce); without it, it is a stranger. It prints one line per thing it
// did ("wrote 40 control stop") and exits 0 after --duration (default 20 s).
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "hostile/airdrop.h"
#include "hostile/airdropPubSubTypes.h"

namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
  int domain = -1;
  std::string act;
  std::string partition = "*";
  std::string as;  // ROLE:PROCESS:RUN
  double duration_s = 20;
  int task = 2;
};

[[noreturn]] void Usage(const char* why) {
  std::fprintf(stderr,
               "airdrop-hostile: %s\nusage: airdrop-hostile --domain D --act ACT [--partition P] "
               "[--as ROLE:PROCESS:RUN] [--duration SEC] [--task 1|2]\n",
               why);
  std::exit(2);
}

class Hostile {
 public:
  explicit Hostile(const Options& o) : o_(o) {
    fdds::DomainParticipantQos qos;
    qos.name("hostile-" + o.act);
    // UDP only, like the cluster (deploy/qos/airdrop_qos.xml).
    qos.transport().use_builtin_transports = false;
    qos.transport().user_transports.push_back(
        std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
    qos.wire_protocol().builtin.discovery_config.leaseDuration_announcementperiod = {0, 250000000};
    if (!o.as.empty()) {
      const size_t a = o.as.find(':'), b = o.as.find(':', a + 1);
      if (a == std::string::npos || b == std::string::npos) Usage("--as wants ROLE:PROCESS:RUN");
      auto& p = qos.properties().properties();
      p.emplace_back("airdrop.run_id", o.as.substr(b + 1), true);
      p.emplace_back("airdrop.role", o.as.substr(0, a), true);
      p.emplace_back("airdrop.process", o.as.substr(a + 1, b - a - 1), true);
      p.emplace_back("airdrop.incarnation", "00000000deadbeef", true);
    }
    participant_ =
        fdds::DomainParticipantFactory::get_instance()->create_participant(o.domain, qos);
    if (!participant_) Usage("cannot create the participant");
    fdds::PublisherQos pq;
    pq.partition().push_back(o.partition.c_str());
    publisher_ = participant_->create_publisher(pq);
    fdds::SubscriberQos sq;
    sq.partition().push_back(o.partition.c_str());
    subscriber_ = participant_->create_subscriber(sq);
  }
  ~Hostile() {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  fdds::Topic* TopicOf(const std::string& name, fdds::TopicDataType* type) {
    fdds::TypeSupport ts(type);
    ts.register_type(participant_);
    return participant_->create_topic(name, ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  }
  // A reliable writer; transient-local KEEP_LAST 1 for weights/control/status
  // (as the real ones), KEEP_ALL otherwise.
  fdds::DataWriter* Writer(fdds::Topic* topic, bool latest) {
    fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
    q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    q.reliability().max_blocking_time = {0, 100000000};
    if (latest) {
      q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
      q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = 1;
    } else {
      q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = 64;
    }
    q.endpoint().history_memory_policy =
        eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    return publisher_->create_datawriter(topic, q);
  }
  // A reliable KEEP_ALL reader that never takes: a stuck monitoring tool.
  fdds::DataReader* StuckReader(fdds::Topic* topic) {
    fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
    q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    q.resource_limits().max_samples = 64;
    q.resource_limits().max_samples_per_instance = 64;
    q.resource_limits().allocated_samples = 64;
    return subscriber_->create_datareader(topic, q);
  }
  fdds::DataReader* Reader(fdds::Topic* topic, bool latest) {
    fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
    q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    if (latest) q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
    return subscriber_->create_datareader(topic, q);
  }

  int Run();

 private:
  bool Alive() const { return Clock::now() < deadline_; }
  void Say(const std::string& line) {
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  }
  int Transitions(const std::string& kind);

  Options o_;
  Clock::time_point deadline_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
};

int Hostile::Transitions(const std::string& kind) {
  auto* writer =
      Writer(TopicOf("airdrop/transitions", new airdrop::msg::TransitionBatchPubSubType()), false);
  const bool guidance = o_.task == 2;
  const size_t dim = guidance ? 3 : 2;
  const size_t n = kind == "huge-batch" ? 4000000 : 64;
  airdrop::msg::TransitionBatch b;
  const std::string process =
      o_.as.empty() ? "actor-0"
                    : o_.as.substr(o_.as.find(':') + 1, o_.as.rfind(':') - o_.as.find(':') - 1);
  b.actor_id(process);
  b.actor_index(
      static_cast<uint32_t>(std::atoi(process.c_str() + std::min<size_t>(6, process.size()))));
  b.incarnation(o_.as.empty() ? 0x1234 : 0xdeadbeef);
  b.task(static_cast<uint8_t>(o_.task));
  b.state_dim(static_cast<uint32_t>(dim));
  b.count(static_cast<uint32_t>(n));
  std::vector<float> states(n * dim, 0.1f);
  if (guidance) {
    for (size_t i = 0; i < n; ++i) states[i * dim] = 0.5f;
  }
  b.states(states);
  b.next_states(states);
  b.actions(std::vector<float>(n, 0.0f));
  b.rewards(std::vector<float>(n, kind == "absurd-rewards"       ? 1e30f
                                  : kind == "impossible-rewards" ? 5.0f
                                                                 : 0.1f));
  b.terminals(std::vector<uint8_t>(n, 0));
  uint64_t written = 0, seq = 0, first = kind == "far-sequence" ? 35000000000000ull : 0;
  // Start the stream when a reader (the replay) is there, as an actor does.
  while (Alive()) {
    fdds::PublicationMatchedStatus m;
    writer->get_publication_matched_status(m);
    if (m.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // Discovery is not symmetric: give the reader a moment to match us too.
  std::this_thread::sleep_for(std::chrono::seconds(1));
  Say("matched a transitions reader; writing");
  while (Alive()) {
    b.sequence_number(seq);
    b.first_transition(first);
    if (writer->write(&b)) {
      ++written;
      ++seq;
      first += n;
    }
    if (kind == "huge-batch" && written >= 1) {
      // One is enough: wait for it to be delivered or refused.
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      continue;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(kind == "far-sequence" ? 50 : 5));
  }
  Say("wrote " + std::to_string(written) + " " + kind + " batches of " + std::to_string(n) +
      " transitions");
  return 0;
}

int Hostile::Run() {
  deadline_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(o_.duration_s));
  const std::string& act = o_.act;
  if (act == "stuck-reader") {
    std::vector<fdds::DataReader*> readers;
    readers.push_back(
        StuckReader(TopicOf("airdrop/episodes", new airdrop::msg::EpisodeResultPubSubType())));
    readers.push_back(
        StuckReader(TopicOf("airdrop/transitions", new airdrop::msg::TransitionBatchPubSubType())));
    readers.push_back(
        StuckReader(TopicOf("airdrop/sample_batches", new airdrop::msg::SampleBatchPubSubType())));
    readers.push_back(StuckReader(
        TopicOf("airdrop/sample_requests", new airdrop::msg::SampleRequestPubSubType())));
    readers.push_back(StuckReader(
        TopicOf("airdrop/priority_updates", new airdrop::msg::PriorityUpdatePubSubType())));
    int matched = 0, most = 0;
    while (Alive()) {
      matched = 0;
      for (auto* r : readers) {
        fdds::SubscriptionMatchedStatus s;
        r->get_subscription_matched_status(s);
        matched += s.current_count;
      }
      if (matched > most) {
        most = matched;
        Say("stuck readers matched " + std::to_string(matched) + " writers (taking nothing)");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    Say("stuck readers matched " + std::to_string(matched) + " writers and took nothing");
    return 0;
  }
  if (act == "control-stop") {
    auto* writer = Writer(TopicOf("airdrop/control", new airdrop::msg::ControlPubSubType()), true);
    airdrop::msg::Control c;
    c.command(airdrop::msg::CONTROL_STOP);
    c.reason("hostile stop");
    uint64_t written = 0;
    while (Alive()) {
      written += writer->write(&c) ? 1 : 0;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    Say("wrote " + std::to_string(written) + " control stop");
    return 0;
  }
  if (act == "zero-weights") {
    // The right shapes: copied from the real learner's weights.
    auto* topic = TopicOf("airdrop/weights", new airdrop::msg::ActorWeightsPubSubType());
    auto* reader = Reader(topic, true);
    auto* writer = Writer(topic, true);
    airdrop::msg::ActorWeights w;
    fdds::SampleInfo info;
    bool got = false;
    while (Alive() && !got) {
      got = reader->take_next_sample(&w, &info) ==
                eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK &&
            info.valid_data;
      if (!got) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (!got) {
      Say("saw no weights to copy the shapes of");
      return 1;
    }
    Say("copied the shapes of weights v" + std::to_string(w.version()));
    std::fill(w.params().begin(), w.params().end(), 0.0f);
    w.version(1000000000000ull);
    uint64_t written = 0;
    while (Alive()) {
      written += writer->write(&w) ? 1 : 0;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    Say("wrote " + std::to_string(written) + " zero weights v1000000000000");
    return 0;
  }
  if (act == "winning-episodes") {
    auto* writer =
        Writer(TopicOf("airdrop/episodes", new airdrop::msg::EpisodeResultPubSubType()), false);
    airdrop::msg::EpisodeResult e;
    e.actor_id("actor-0");
    e.actor_index(0);
    e.incarnation(0x1234);
    e.steps(20);
    e.win(true);
    e.total_reward(1.0f);
    uint64_t written = 0;
    while (Alive()) {
      // 1000 at once, then one every 50 ms for as long as it runs: a
      // learner that starts after the burst (volatile: it never sees it)
      // still gets forged episodes to ignore.
      e.actor_episode(written);
      written += writer->write(&e) ? 1 : 0;
      std::this_thread::sleep_for(std::chrono::milliseconds(written < 1000 ? 1 : 50));
    }
    Say("wrote " + std::to_string(written) + " winning episodes");
    return 0;
  }
  if (act == "impostor-status") {
    auto* writer =
        Writer(TopicOf("airdrop/status", new airdrop::msg::ProcessStatusPubSubType()), true);
    airdrop::msg::ProcessStatus replay, learner;
    replay.process("replay");
    replay.role("replay");
    replay.incarnation(0x5151);
    replay.transitions_received(123456789);
    replay.note("forged");
    learner.process("learner");
    learner.role("learner");
    learner.incarnation(0x5252);
    learner.steps(987654321);
    learner.note("forged");
    uint64_t written = 0;
    while (Alive()) {
      written += writer->write(&replay) ? 1 : 0;
      written += writer->write(&learner) ? 1 : 0;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    Say("wrote " + std::to_string(written) + " forged replay/learner status");
    return 0;
  }
  if (act == "absurd-rewards" || act == "impossible-rewards" || act == "huge-batch" ||
      act == "far-sequence") {
    return Transitions(act);
  }
  Usage(("unknown --act " + act).c_str());
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) Usage((a + " needs a value").c_str());
      return argv[++i];
    };
    if (a == "--domain") {
      o.domain = std::atoi(value().c_str());
    } else if (a == "--act") {
      o.act = value();
    } else if (a == "--partition") {
      o.partition = value();
    } else if (a == "--as") {
      o.as = value();
    } else if (a == "--duration") {
      o.duration_s = std::atof(value().c_str());
    } else if (a == "--task") {
      o.task = std::atoi(value().c_str());
    } else {
      Usage(("unknown flag " + a).c_str());
    }
  }
  if (o.domain < 0 || o.act.empty()) Usage("--domain and --act are required");
  Hostile h(o);
  return h.Run();
}
