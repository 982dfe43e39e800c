#include "spy/statistics.h"

#include <fastrtps/config.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/statistics/topic_names.hpp>
#include <functional>
#include <optional>
#include <set>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "common/base/mutex.h"
#include "common/dds/participant.h"
#include "fastdds_statistics/fastdds_statistics_types.h"
#include "fastdds_statistics/fastdds_statistics_typesPubSubTypes.h"

namespace airdrop::dds::spy {

namespace fdds = eprosima::fastdds::dds;
namespace fst = eprosima::fastdds::statistics;     // topic names
namespace st = airdrop_fdds::fastdds::statistics;  // our copy of the types
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

constexpr char kHex[] = "0123456789abcdef";

void AppendHexByte(std::string& out, std::uint8_t byte) {
  out += kHex[byte >> 4];
  out += kHex[byte & 0xf];
}

// Entity id octets as Fast DDS prints them: hex without padding, dot-separated.
void AppendEntityId(std::string& out, const std::uint8_t* id) {
  for (int i = 0; i < 4; ++i) {
    if (i > 0) out += '.';
    if (id[i] >= 16) out += kHex[id[i] >> 4];
    out += kHex[id[i] & 0xf];
  }
}

// A text value as is when it is a plain word, else JSON-quoted.
std::string TextValue(std::string_view value) {
  const bool plain = !value.empty() && std::all_of(value.begin(), value.end(), [](char c) {
    return c > ' ' && c < 0x7f && c != '"' && c != '=' && c != '\\';
  });
  return plain ? std::string(value) : JsonQuote(value);
}

std::string Fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  return buffer;
}

// One summary line, field by field, in either format.
class Fields : public FieldLine {
 public:
  Fields(std::string_view what, Format format)
      : FieldLine(format, format == Format::kJson ? "{\"stats\":" + JsonQuote(what)
                                                  : "stats " + std::string(what)) {}
  // Text: the value alone ("stats writer <guid> ..."); JSON: "key":"value".
  Fields& Positional(std::string_view key, std::string_view value) {
    if (format_ == Format::kJson) return Str(key, value);
    line_ += ' ';
    line_ += value;
    return *this;
  }
  // Text only: " ->" between two positional GUIDs.
  Fields& Arrow() {
    if (format_ == Format::kText) line_ += " ->";
    return *this;
  }
  Fields& Str(std::string_view key, std::string_view value) {
    Key(key);
    line_ += format_ == Format::kJson ? JsonQuote(value) : TextValue(value);
    return *this;
  }
  // An absent value: "-" in text, null in JSON.
  Fields& None(std::string_view key) {
    Key(key);
    line_ += format_ == Format::kJson ? "null" : "-";
    return *this;
  }
  Fields& Count(std::string_view key, std::uint64_t value) {
    Key(key);
    line_ += std::to_string(value);
    return *this;
  }
  Fields& Real(std::string_view key, std::optional<double> value, int decimals) {
    if (!value || !std::isfinite(*value)) return None(key);
    Key(key);
    line_ += Fixed(*value, decimals);
    return *this;
  }
  Fields& Bool(std::string_view key, bool value) {
    Key(key);
    line_ += value ? "true" : "false";
    return *this;
  }
};

// The short name of a participant in pair lines: its process name, else its
// DDS participant name, else "?".
std::string Label(const RunRoster::Identity& who) {
  if (!who.claims.process.empty()) return who.claims.process;
  if (!who.claims.name.empty()) return who.claims.name;
  return "?";
}

// participant=<DDS name> [process=... role=... run=...] [impostor=true]
void AddWho(Fields& fields, const RunRoster::Identity& who) {
  if (who.verdict == RunRoster::Verdict::kUnknown) {
    fields.None("participant");
    return;
  }
  fields.Str("participant", who.claims.name);
  if (!who.claims.process.empty()) {
    fields.Str("process", who.claims.process);
    if (!who.claims.role.empty()) fields.Str("role", who.claims.role);
    if (!who.claims.run_id.empty()) fields.Str("run", who.claims.run_id);
  }
  if (who.verdict == RunRoster::Verdict::kImpostor) fields.Bool("impostor", true);
}

void AddTopic(Fields& fields, const std::string& topic) {
  if (topic.empty()) {
    fields.None("topic");
  } else {
    fields.Str("topic", topic);
  }
}

std::optional<double> Mean(std::uint64_t n, double sum) {
  return n == 0 ? std::nullopt : std::optional<double>(sum / static_cast<double>(n));
}

}  // namespace

ParticipantKey PrefixOf(const Guid& guid) {
  ParticipantKey key;
  std::copy(guid.begin(), guid.begin() + 12, key.begin());
  return key;
}

std::string FormatPrefix(const ParticipantKey& prefix) {
  std::string out;
  out.reserve(35);
  for (std::size_t i = 0; i < prefix.size(); ++i) {
    if (i > 0) out += '.';
    AppendHexByte(out, prefix[i]);
  }
  return out;
}

std::string FormatGuid(const Guid& guid) {
  std::string out = FormatPrefix(PrefixOf(guid));
  out += '|';
  AppendEntityId(out, guid.data() + 12);
  return out;
}

EntityKind KindOf(const Guid& guid) {
  switch (guid[15] & 0x3f) {
    case 0x01:
      return EntityKind::kParticipant;
    case 0x02:  // with key
    case 0x03:  // without key
      return EntityKind::kWriter;
    case 0x04:  // without key
    case 0x07:  // with key
      return EntityKind::kReader;
    default:
      return EntityKind::kOther;
  }
}

bool IsStatisticsEntity(const Guid& guid) { return (guid[15] & 0xe0) == 0x60; }

std::string FormatLocator(const Locator& locator) {
  const auto& a = locator.address;
  const std::string port = std::to_string(locator.port);
  switch (locator.kind) {
    case 1:  // UDPv4
    case 4:  // TCPv4
      return std::string(locator.kind == 1 ? "UDPv4:" : "TCPv4:") + std::to_string(a[12]) + "." +
             std::to_string(a[13]) + "." + std::to_string(a[14]) + "." + std::to_string(a[15]) +
             ":" + port;
    case 2:    // UDPv6
    case 8: {  // TCPv6
      std::string out = locator.kind == 2 ? "UDPv6:[" : "TCPv6:[";
      for (std::size_t i = 0; i < a.size(); i += 2) {
        if (i > 0) out += ':';
        AppendHexByte(out, a[i]);
        AppendHexByte(out, a[i + 1]);
      }
      return out + "]:" + port;
    }
    case 16:  // shared memory: the port is the segment's port id
      return "SHM:" + port;
    default:
      return "kind" + std::to_string(locator.kind) + ":" + port;
  }
}

void StatisticsTable::Gauge::Add(double value) {
  if (!std::isfinite(value)) return;
  max = n == 0 ? value : std::max(max, value);
  sum += value;
  ++n;
}

void StatisticsTable::SetCount(Counter counter, const Guid& guid, std::uint64_t count) {
  ++samples_;
  Entity& entity = entities_[guid];
  const auto i = static_cast<std::size_t>(counter);
  entity.counts[i] = std::max(entity.counts[i], count);
  entity.seen[i] = true;
}

void StatisticsTable::AddThroughput(const Guid& guid, double bytes_per_s) {
  ++samples_;
  entities_[guid].throughput.Add(bytes_per_s);
}

void StatisticsTable::AddHistoryLatency(const Guid& writer, const Guid& reader, double ns) {
  ++samples_;
  history_latency_[{writer, reader}].Add(ns);
}

void StatisticsTable::AddNetworkLatency(const ParticipantKey& source,
                                        const ParticipantKey& receiver, const Locator& where,
                                        double ns) {
  ++samples_;
  network_latency_[Path{source, receiver, where}].Add(ns);
}

void StatisticsTable::SetLost(const ParticipantKey& source, const ParticipantKey& receiver,
                              const Locator& where, std::uint64_t packets, std::uint64_t bytes) {
  ++samples_;
  Lost& lost = lost_[Path{source, receiver, where}];
  lost.packets = std::max(lost.packets, packets);
  lost.bytes = std::max(lost.bytes, bytes);
}

void StatisticsTable::SetPhysical(const ParticipantKey& participant, std::string host,
                                  std::string user, std::string process) {
  ++samples_;
  physical_[participant] = Physical{std::move(host), std::move(user), std::move(process)};
}

std::vector<std::string> StatisticsTable::Report(const Namer& namer, Format format,
                                                 double elapsed_s, bool final,
                                                 const std::string& run_id) const {
  std::map<ParticipantKey, RunRoster::Identity> who_cache;
  const auto who = [&](const ParticipantKey& prefix) -> const RunRoster::Identity& {
    auto it = who_cache.find(prefix);
    if (it == who_cache.end()) it = who_cache.emplace(prefix, namer.Who(prefix)).first;
    return it->second;
  };
  const auto included = [&](const ParticipantKey& prefix) {
    return run_id.empty() || who(prefix).claims.run_id == run_id;
  };
  const auto idx = [](Counter c) { return static_cast<std::size_t>(c); };

  // Sorted by (kind, participant label, topic, GUID): one process's entities together.
  std::vector<std::pair<std::tuple<int, std::string, std::string, std::string>, std::string>> lines;
  std::set<ParticipantKey> participants;
  std::uint64_t writers = 0, readers = 0, resent = 0, lost_packets = 0;

  for (const auto& [guid, entity] : entities_) {
    if (IsStatisticsEntity(guid)) continue;
    const ParticipantKey prefix = PrefixOf(guid);
    if (!included(prefix)) continue;
    participants.insert(prefix);
    const EntityKind kind = KindOf(guid);
    if (kind == EntityKind::kParticipant) continue;  // its counts go on its participant line
    const std::string topic = namer.TopicOf(guid);
    const std::string guid_text = FormatGuid(guid);
    const auto& entity_counts = entity.counts;  // a lambda may not capture a structured binding
    const auto counts = [&](Counter c) { return entity_counts[idx(c)]; };
    std::string what = kind == EntityKind::kWriter   ? "writer"
                       : kind == EntityKind::kReader ? "reader"
                                                     : "entity";
    Fields fields(what, format);
    fields.Positional("guid", guid_text);
    AddWho(fields, who(prefix));
    AddTopic(fields, topic);
    if (kind != EntityKind::kReader) {
      ++writers;
      resent += counts(Counter::kResent);
      // Fast DDS reports a resend only when there is one: no report means 0.
      fields.Count("data", counts(Counter::kData))
          .Count("resent", counts(Counter::kResent))
          .Count("heartbeats", counts(Counter::kHeartbeats))
          .Count("gaps", counts(Counter::kGaps));
    }
    if (kind != EntityKind::kWriter) {
      ++readers;
      fields.Count("acknacks", counts(Counter::kAcknacks))
          .Count("nackfrags", counts(Counter::kNackfrags));
    }
    fields.Real("throughput_mean_Bps", Mean(entity.throughput.n, entity.throughput.sum), 0)
        .Real(
            "throughput_max_Bps",
            entity.throughput.n == 0 ? std::nullopt : std::optional<double>(entity.throughput.max),
            0);
    lines.push_back({{kind == EntityKind::kWriter ? 1 : 2, Label(who(prefix)), topic, guid_text},
                     fields.Finish()});
  }

  for (const auto& [pair, gauge] : history_latency_) {
    const auto& [writer, reader] = pair;
    if (IsStatisticsEntity(writer) || IsStatisticsEntity(reader)) continue;
    if (!included(PrefixOf(writer)) && !included(PrefixOf(reader))) continue;
    std::string topic = namer.TopicOf(writer);
    if (topic.empty()) topic = namer.TopicOf(reader);
    Fields fields("latency", format);
    fields.Positional("writer_guid", FormatGuid(writer))
        .Arrow()
        .Positional("reader_guid", FormatGuid(reader))
        .Str("from", Label(who(PrefixOf(writer))))
        .Str("to", Label(who(PrefixOf(reader))));
    AddTopic(fields, topic);
    fields.Real("mean_us", Mean(gauge.n, gauge.sum / 1e3), 1)
        .Real("max_us", gauge.max / 1e3, 1)
        .Count("samples", gauge.n);
    lines.push_back(
        {{4, Label(who(PrefixOf(writer))), topic, FormatGuid(writer) + FormatGuid(reader)},
         fields.Finish()});
  }

  const auto path_fields = [&](std::string_view what, const Path& path) {
    const auto& [source, receiver, where] = path;
    Fields fields(what, format);
    fields.Positional("from_guid_prefix", FormatPrefix(source))
        .Arrow()
        .Positional("to_guid_prefix", FormatPrefix(receiver))
        .Str("from", Label(who(source)))
        .Str("to", Label(who(receiver)))
        .Str("locator", FormatLocator(where));
    return fields;
  };
  for (const auto& [path, gauge] : network_latency_) {
    const auto& [source, receiver, where] = path;
    if (!included(source) && !included(receiver)) continue;
    Fields fields = path_fields("network", path);
    fields.Real("mean_us", Mean(gauge.n, gauge.sum / 1e3), 1)
        .Real("max_us", gauge.max / 1e3, 1)
        .Count("samples", gauge.n);
    lines.push_back(
        {{5, Label(who(source)), Label(who(receiver)), FormatLocator(where)}, fields.Finish()});
  }
  for (const auto& [path, lost] : lost_) {
    const auto& [source, receiver, where] = path;
    if (!included(source) && !included(receiver)) continue;
    lost_packets += lost.packets;
    Fields fields = path_fields("lost", path);
    fields.Count("packets", lost.packets).Count("bytes", lost.bytes);
    lines.push_back(
        {{6, Label(who(source)), Label(who(receiver)), FormatLocator(where)}, fields.Finish()});
  }

  for (const auto& [prefix, physical] : physical_) {
    if (included(prefix)) participants.insert(prefix);
  }
  for (const ParticipantKey& prefix : participants) {
    Fields fields("participant", format);
    fields.Positional("guid_prefix", FormatPrefix(prefix));
    AddWho(fields, who(prefix));
    if (const auto it = physical_.find(prefix); it != physical_.end()) {
      fields.Str("host", it->second.host)
          .Str("user", it->second.user)
          .Str("pid", it->second.process);
    } else {
      fields.None("host").None("user").None("pid");
    }
    // The participant's own counts are reported under its GUID prefix|0.0.1.c1.
    Guid guid{};
    std::copy(prefix.begin(), prefix.end(), guid.begin());
    guid[12] = 0x00, guid[13] = 0x00, guid[14] = 0x01, guid[15] = 0xc1;
    const auto it = entities_.find(guid);
    const auto count = [&](Counter c) {
      return it == entities_.end() ? 0 : it->second.counts[idx(c)];
    };
    fields.Count("pdp_packets", count(Counter::kPdpPackets))
        .Count("edp_packets", count(Counter::kEdpPackets));
    lines.push_back({{0, Label(who(prefix)), "", FormatPrefix(prefix)}, fields.Finish()});
  }

  std::sort(lines.begin(), lines.end());
  Fields header("report", format);
  header.Real("elapsed_s", elapsed_s, 1)
      .Bool("final", final)
      .Count("participants", participants.size())
      .Count("writers", writers)
      .Count("readers", readers)
      .Count("resent", resent)
      .Count("lost_packets", lost_packets)
      .Count("samples", samples_);
  if (samples_ == 0) {
    header.Str("hint", "no statistics received yet: are the processes run with --statistics?");
  }
  std::vector<std::string> out;
  out.reserve(lines.size() + 1);
  out.push_back(header.Finish());
  for (auto& line : lines) out.push_back(std::move(line.second));
  return out;
}

// ---------------------------------------------------------------------------
// The DDS side.

namespace {

Guid ToGuid(const st::detail::GUID_s& guid) {
  Guid out;
  std::copy(guid.guidPrefix().value().begin(), guid.guidPrefix().value().end(), out.begin());
  std::copy(guid.entityId().value().begin(), guid.entityId().value().end(), out.begin() + 12);
  return out;
}

Guid ToGuid(const eprosima::fastrtps::rtps::GUID_t& guid) {
  Guid out;
  std::copy(std::begin(guid.guidPrefix.value), std::end(guid.guidPrefix.value), out.begin());
  std::copy(std::begin(guid.entityId.value), std::end(guid.entityId.value), out.begin() + 12);
  return out;
}

Locator ToLocator(const st::detail::Locator_s& locator) {
  Locator out;
  out.kind = locator.kind();
  out.port = locator.port();
  out.address = locator.address();
  return out;
}

// Our generated types are named "airdrop_fdds::fastdds::statistics::X"; the
// statistics writers register "eprosima::fastdds::statistics::X", and type
// names must be equal to match.
template <typename PubSubType>
fdds::TypeSupport FastddsType() {
  auto* type = new PubSubType();
  std::string name = type->getName();
  constexpr std::string_view kOurs = "airdrop_fdds::";
  if (name.compare(0, kOurs.size(), kOurs) == 0) name = "eprosima::" + name.substr(kOurs.size());
  type->setName(name.c_str());
  return fdds::TypeSupport(type);
}

}  // namespace

// Chained in front of the Participant's own listener (which keeps the
// roster): records which topic each discovered writer and reader is on, and
// passes every callback on.
class StatisticsMonitor::Discovery final : public fdds::DomainParticipantListener {
 public:
  explicit Discovery(fdds::DomainParticipant& participant)
      : participant_(participant),
        // Not const in fact: get_listener() only returns it so.
        next_(const_cast<fdds::DomainParticipantListener*>(participant.get_listener())) {
    // StatusMask::none() as the Participant set it: discovery callbacks only.
    if (participant_.set_listener(this, fdds::StatusMask::none()) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("airdrop-spy: cannot install the statistics discovery listener");
    }
  }
  ~Discovery() override {
    // Waits for callbacks in progress.
    if (participant_.set_listener(next_, fdds::StatusMask::none()) != ReturnCode_t::RETCODE_OK) {
      std::fprintf(stderr, "airdrop-spy: failed to restore the participant listener\n");
    }
  }

  void on_participant_discovery(
      fdds::DomainParticipant* participant,
      eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    if (next_ != nullptr) next_->on_participant_discovery(participant, std::move(info));
  }
#if HAVE_SECURITY
  void onParticipantAuthentication(
      fdds::DomainParticipant* participant,
      eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override {
    if (next_ != nullptr) next_->onParticipantAuthentication(participant, std::move(info));
  }
#endif
  void on_publisher_discovery(fdds::DomainParticipant* participant,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    Record(ToGuid(info.info.guid()), info.info.topicName().to_string());
    if (next_ != nullptr) next_->on_publisher_discovery(participant, std::move(info));
  }
  void on_subscriber_discovery(fdds::DomainParticipant* participant,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    Record(ToGuid(info.info.guid()), info.info.topicName().to_string());
    if (next_ != nullptr) next_->on_subscriber_discovery(participant, std::move(info));
  }

  std::string TopicOf(const Guid& guid) const EXCLUDES(mutex_) {
    MutexLock lock(mutex_);
    const auto it = topics_.find(guid);
    return it == topics_.end() ? std::string() : it->second;
  }

 private:
  // Kept after the endpoint is removed: its statistics stay in the report.
  void Record(const Guid& guid, std::string topic) EXCLUDES(mutex_) {
    MutexLock lock(mutex_);
    topics_[guid] = std::move(topic);
  }

  fdds::DomainParticipant& participant_;
  fdds::DomainParticipantListener* next_;
  mutable Mutex mutex_;
  std::map<Guid, std::string> topics_ GUARDED_BY(mutex_);
};

class StatisticsMonitor::Tap {
 public:
  virtual ~Tap() = default;
  virtual std::uint64_t Take(StatisticsTable& table) = 0;
};

namespace {

template <typename T, typename PubSubType>
class StatisticsTap final : public StatisticsMonitor::Tap {
 public:
  // `sender` is the participant that published the sample (the reporter).
  using Handler = std::function<void(StatisticsTable&, const T&, const ParticipantKey& sender)>;

  StatisticsTap(Participant& participant, fdds::Subscriber& subscriber, const char* topic_name,
                bool durable, Handler handler)
      : participant_(participant), subscriber_(subscriber), handler_(std::move(handler)) {
    topic_ = participant_.AcquireTopic(topic_name, FastddsType<PubSubType>());
    fdds::DataReaderQos qos = subscriber_.get_default_datareader_qos();
    const int depth = durable ? 1 : 64;  // per instance (entity): counts are cumulative
    qos.reliability().kind =
        durable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
    qos.durability().kind =
        durable ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
    qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    qos.history().depth = depth;
    qos.resource_limits().max_samples = 0;    // unlimited, as is
    qos.resource_limits().max_instances = 0;  // the number of entities
    qos.resource_limits().max_samples_per_instance = depth;
    reader_ = subscriber_.create_datareader(topic_, qos);
    if (reader_ == nullptr) {
      participant_.ReleaseTopic(topic_);
      throw std::runtime_error(std::string("airdrop-spy: cannot create a DataReader for '") +
                               topic_name + "'");
    }
  }

  ~StatisticsTap() override {
    if (subscriber_.delete_datareader(reader_) != ReturnCode_t::RETCODE_OK) {
      std::fprintf(stderr, "airdrop-spy: failed to delete the reader of '%s'\n",
                   topic_->get_name().c_str());
    }
    participant_.ReleaseTopic(topic_);
  }

  std::uint64_t Take(StatisticsTable& table) override {
    std::uint64_t taken = 0;
    fdds::SampleInfo info;
    while (reader_->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      handler_(table, sample_, PrefixOf(ToGuid(info.sample_identity.writer_guid())));
      ++taken;
    }
    return taken;
  }

 private:
  Participant& participant_;
  fdds::Subscriber& subscriber_;
  Handler handler_;
  fdds::Topic* topic_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
  T sample_;
};

using EntityCountTap = StatisticsTap<st::EntityCount, st::EntityCountPubSubType>;
using EntityDataTap = StatisticsTap<st::EntityData, st::EntityDataPubSubType>;

// The statistics types, as the writers name them.
std::vector<std::string> StatisticsTypeNames() {
  return {FastddsType<st::EntityCountPubSubType>().get_type_name(),
          FastddsType<st::EntityDataPubSubType>().get_type_name(),
          FastddsType<st::WriterReaderDataPubSubType>().get_type_name(),
          FastddsType<st::Locator2LocatorDataPubSubType>().get_type_name(),
          FastddsType<st::Entity2LocatorTrafficPubSubType>().get_type_name(),
          FastddsType<st::PhysicalDataPubSubType>().get_type_name()};
}

}  // namespace

StatisticsMonitor::StatisticsMonitor(Participant& participant, std::string run_id)
    : participant_(participant), run_id_(std::move(run_id)) {
  fdds::DomainParticipant& native = participant_.native();
  // If this participant publishes statistics itself, Fast DDS registered its
  // own (private) C++ types under these names: ours must not share them.
  for (const std::string& name : StatisticsTypeNames()) {
    if (!native.find_type(name).empty()) {
      throw std::runtime_error(
          "airdrop-spy: the spy's own participant already has the statistics type '" + name +
          "' (its statistics writers are on: unset FASTDDS_STATISTICS)");
    }
  }
  discovery_ = std::make_unique<Discovery>(native);
  fdds::SubscriberQos subscriber_qos = native.get_default_subscriber_qos();
  subscriber_qos.partition().clear();  // the default partition: the statistics writers' one
  subscriber_ = native.create_subscriber(subscriber_qos);
  if (subscriber_ == nullptr) {
    discovery_.reset();
    throw std::runtime_error("airdrop-spy: cannot create the statistics Subscriber");
  }
  try {
    using Counter = StatisticsTable::Counter;
    const auto count_tap = [&](const char* topic, Counter counter) {
      taps_.push_back(std::make_unique<EntityCountTap>(
          participant_, *subscriber_, topic, false,
          [counter](StatisticsTable& table, const st::EntityCount& s, const ParticipantKey&) {
            table.SetCount(counter, ToGuid(s.guid()), s.count());
          }));
    };
    count_tap(fst::RESENT_DATAS_TOPIC, Counter::kResent);
    count_tap(fst::DATA_COUNT_TOPIC, Counter::kData);
    count_tap(fst::HEARTBEAT_COUNT_TOPIC, Counter::kHeartbeats);
    count_tap(fst::GAP_COUNT_TOPIC, Counter::kGaps);
    count_tap(fst::ACKNACK_COUNT_TOPIC, Counter::kAcknacks);
    count_tap(fst::NACKFRAG_COUNT_TOPIC, Counter::kNackfrags);
    count_tap(fst::PDP_PACKETS_TOPIC, Counter::kPdpPackets);
    count_tap(fst::EDP_PACKETS_TOPIC, Counter::kEdpPackets);
    for (const char* topic :
         {fst::PUBLICATION_THROUGHPUT_TOPIC, fst::SUBSCRIPTION_THROUGHPUT_TOPIC}) {
      taps_.push_back(std::make_unique<EntityDataTap>(
          participant_, *subscriber_, topic, false,
          [](StatisticsTable& table, const st::EntityData& s, const ParticipantKey&) {
            table.AddThroughput(ToGuid(s.guid()), s.data());
          }));
    }
    taps_.push_back(
        std::make_unique<StatisticsTap<st::WriterReaderData, st::WriterReaderDataPubSubType>>(
            participant_, *subscriber_, fst::HISTORY_LATENCY_TOPIC, false,
            [](StatisticsTable& table, const st::WriterReaderData& s, const ParticipantKey&) {
              table.AddHistoryLatency(ToGuid(s.writer_guid()), ToGuid(s.reader_guid()), s.data());
            }));
    // The source participant's GUID prefix travels in the source locator's address.
    taps_.push_back(
        std::make_unique<StatisticsTap<st::Locator2LocatorData, st::Locator2LocatorDataPubSubType>>(
            participant_, *subscriber_, fst::NETWORK_LATENCY_TOPIC, false,
            [](StatisticsTable& table, const st::Locator2LocatorData& s,
               const ParticipantKey& sender) {
              ParticipantKey source;
              std::copy(s.src_locator().address().begin(), s.src_locator().address().begin() + 12,
                        source.begin());
              table.AddNetworkLatency(source, sender, ToLocator(s.dst_locator()), s.data());
            }));
    taps_.push_back(std::make_unique<
                    StatisticsTap<st::Entity2LocatorTraffic, st::Entity2LocatorTrafficPubSubType>>(
        participant_, *subscriber_, fst::RTPS_LOST_TOPIC, false,
        [](StatisticsTable& table, const st::Entity2LocatorTraffic& s,
           const ParticipantKey& sender) {
          table.SetLost(PrefixOf(ToGuid(s.src_guid())), sender, ToLocator(s.dst_locator()),
                        s.packet_count(), s.byte_count());
        }));
    taps_.push_back(std::make_unique<StatisticsTap<st::PhysicalData, st::PhysicalDataPubSubType>>(
        participant_, *subscriber_, fst::PHYSICAL_DATA_TOPIC, true,
        [](StatisticsTable& table, const st::PhysicalData& s, const ParticipantKey&) {
          table.SetPhysical(PrefixOf(ToGuid(s.participant_guid())), s.host(), s.user(),
                            s.process());
        }));
  } catch (...) {
    taps_.clear();
    native.delete_subscriber(subscriber_);
    discovery_.reset();
    throw;
  }
}

StatisticsMonitor::~StatisticsMonitor() {
  taps_.clear();
  if (participant_.native().delete_subscriber(subscriber_) != ReturnCode_t::RETCODE_OK) {
    std::fprintf(stderr, "airdrop-spy: failed to delete the statistics Subscriber\n");
  }
  discovery_.reset();
}

std::uint64_t StatisticsMonitor::Poll() {
  std::uint64_t taken = 0;
  for (const auto& tap : taps_) taken += tap->Take(table_);
  return taken;
}

std::vector<std::string> StatisticsMonitor::Report(Format format, double elapsed_s,
                                                   bool final) const {
  class MonitorNamer final : public Namer {
   public:
    MonitorNamer(Participant& participant, const Discovery& discovery)
        : participant_(participant),
          discovery_(discovery),
          self_(PrefixOf(ToGuid(participant.native().guid()))) {}
    RunRoster::Identity Who(const ParticipantKey& prefix) const override {
      if (prefix == self_) {
        // The roster holds the others; the spy's participant is named as such.
        RunRoster::Identity me;
        me.verdict = RunRoster::Verdict::kForeign;
        me.claims.name = participant_.name();
        return me;
      }
      return participant_.roster().Lookup(prefix);
    }
    std::string TopicOf(const Guid& guid) const override { return discovery_.TopicOf(guid); }

   private:
    const Participant& participant_;
    const Discovery& discovery_;
    const ParticipantKey self_;
  };
  return table_.Report(MonitorNamer(participant_, *discovery_), format, elapsed_s, final, run_id_);
}

}  // namespace airdrop::dds::spy
