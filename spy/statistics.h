// airdrop-spy --statistics: Fast DDS's statistics topics (_fastdds_statistics_*,
// published by every participant started with --statistics, see
// common/runtime/network_options.h) summarised per DDS entity, so that an operator
// sees a run's link health without eProsima's Fast DDS Monitor.
//
// Two parts:
//   StatisticsTable    pure bookkeeping of the samples, and the summary lines
//                      (text or JSON). No DDS; unit-testable.
//   StatisticsMonitor  the DDS side: readers of the statistics topics on an
//                      airdrop Participant, feeding a StatisticsTable, and the
//                      names the lines use (GUID prefix -> process from the
//                      participant's roster; GUID -> topic from endpoint
//                      discovery).
//
// What is read, and what it means (all cumulative counts are Fast DDS's own,
// since the entity was created; the spy keeps the highest value seen):
//   writer       DATA_COUNT (DATA/DATAFRAG submessages sent), RESENT_DATAS
//                (of those, re-sent after a NACK: lost on a link to one of
//                its readers, or refused by a full KEEP_ALL reader; seen in a
//                local guidance run: the actors' airdrop/transitions writers
//                re-sent about 94 % of what they sent, lost_packets 0, since
//                the replay's reader holds 16 batches), HEARTBEAT_COUNT,
//                GAP_COUNT (samples announced as gone, e.g. a KEEP_LAST writer
//                overwrote them before a reader got them),
//                PUBLICATION_THROUGHPUT (bytes/s per change; mean and max).
//   reader       ACKNACK_COUNT, NACKFRAG_COUNT, SUBSCRIPTION_THROUGHPUT.
//   participant  PDP_PACKETS, EDP_PACKETS, PHYSICAL_DATA (host:domain, user,
//                pid).
//   latency      HISTORY_LATENCY: write() to the reader's history, per
//                writer -> reader pair (mean, max).
//   network      NETWORK_LATENCY: datagram send to reception, per source
//                participant -> receiving participant and locator (seen
//                here for UDP datagrams only; with shm+udp that is mostly
//                multicast discovery).
//   lost         RTPS_LOST: datagrams (and bytes) the receiving participant
//                saw missing in a source participant's sequence.
// Not read: RTPS_SENT and SAMPLE_DATAS (one sample per datagram or per
// sample written: too much for a summary), DISCOVERY_TOPIC.
// Caveats: a writer and a reader in one process use Fast DDS's intraprocess
// delivery, which sends no DATA or ACKNACK submessage, so their counts stay 0
// (every airdrop process is its own, so this shows only in tests). Topics
// come from endpoint discovery seen after the monitor installed its
// listener, a moment after the spy's participant was created: an endpoint
// announced in between would show "topic=-".
//
// Reader QoS: every topic but PHYSICAL_DATA is read BEST_EFFORT, VOLATILE,
// KEEP_LAST: it matches Fast DDS's RELIABLE TRANSIENT_LOCAL KEEP_LAST 10
// statistics writers (pull mode; best-effort readers are pushed to), never
// acknowledges and so never holds a writer back; counts are cumulative, so a
// missed sample costs nothing. PHYSICAL_DATA is written once per participant,
// at its creation: only a RELIABLE TRANSIENT_LOCAL reader gets it later
// (harmless: the writer is KEEP_LAST and never blocks). The readers are in
// the default partition, where Fast DDS's builtin statistics publisher is
// (PUBLISHER_QOS_DEFAULT in its DomainParticipantImpl), whatever partitions
// the spy's own Participant joins.
//
// Thread-safety: StatisticsTable is not thread-safe (the spy's Run thread
// owns it). StatisticsMonitor: Poll and Report from one thread at a time;
// its discovery bookkeeping is locked (Fast DDS calls it from its threads).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "common/runtime/run_roster.h"
#include "spy/format.h"

namespace eprosima::fastdds::dds {
class Subscriber;
}  // namespace eprosima::fastdds::dds

namespace airdrop::dds {
class Participant;
}  // namespace airdrop::dds

namespace airdrop::dds::spy {

// A DDS entity's GUID: its participant's GUID prefix (12 octets), then its
// entity id (4 octets, the last one its kind).
using Guid = std::array<std::uint8_t, 16>;

ParticipantKey PrefixOf(const Guid& guid);
// As Fast DDS prints them: "01.0f.3c.5a.9e.0b.00.00.01.00.00.00|0.0.1.3".
std::string FormatGuid(const Guid& guid);
std::string FormatPrefix(const ParticipantKey& prefix);

enum class EntityKind { kParticipant, kWriter, kReader, kOther };
EntityKind KindOf(const Guid& guid);
// One of Fast DDS's own statistics writers (entity kind 0x6?).
bool IsStatisticsEntity(const Guid& guid);

// An RTPS locator as the statistics samples carry it.
struct Locator {
  std::int32_t kind = 0;  // 1 UDPv4, 2 UDPv6, 4 TCPv4, 8 TCPv6, 16 SHM
  std::uint32_t port = 0;
  std::array<std::uint8_t, 16> address{};
  bool operator<(const Locator& o) const {
    return std::tie(kind, port, address) < std::tie(o.kind, o.port, o.address);
  }
};
// "UDPv4:127.0.0.1:7411", "SHM:7411", ...
std::string FormatLocator(const Locator& locator);

// How the table names what it reports.
class Namer {
 public:
  virtual ~Namer() = default;
  // The participant behind a GUID prefix (kUnknown: never discovered).
  virtual RunRoster::Identity Who(const ParticipantKey& prefix) const = 0;
  // The topic of a writer or reader, "" if its discovery was not seen.
  virtual std::string TopicOf(const Guid& guid) const = 0;
};

class StatisticsTable {
 public:
  enum class Counter {
    kData,
    kResent,
    kHeartbeats,
    kGaps,
    kAcknacks,
    kNackfrags,
    kPdpPackets,
    kEdpPackets,
  };
  static constexpr int kCounters = 8;

  // A cumulative count reported for `guid` (the highest one seen is kept).
  void SetCount(Counter counter, const Guid& guid, std::uint64_t count);
  // One PUBLICATION_ or SUBSCRIPTION_THROUGHPUT value, bytes/s.
  void AddThroughput(const Guid& guid, double bytes_per_s);
  void AddHistoryLatency(const Guid& writer, const Guid& reader, double ns);
  // A datagram from `source` received by `receiver` on `where` took `ns`.
  void AddNetworkLatency(const ParticipantKey& source, const ParticipantKey& receiver,
                         const Locator& where, double ns);
  // Cumulative datagrams and bytes from `source` that `receiver` lost on `where`.
  void SetLost(const ParticipantKey& source, const ParticipantKey& receiver, const Locator& where,
               std::uint64_t packets, std::uint64_t bytes);
  void SetPhysical(const ParticipantKey& participant, std::string host, std::string user,
                   std::string process);

  // Samples taken so far (every kind).
  std::uint64_t samples() const { return samples_; }

  // The summary: a header line ("stats report elapsed_s=... final=..."),
  // then one line per writer, reader, participant, writer -> reader pair,
  // network path and lossy path, each starting "stats <what>" (text) or
  // {"stats":"<what>",...} (JSON). Entities are named by GUID and, through
  // `namer`, by participant name, process/role/run and topic. Fast DDS's own
  // statistics writers are left out. With `run_id` non-empty, only
  // participants announcing that run id (and pairs with one side in it) are
  // listed.
  std::vector<std::string> Report(const Namer& namer, Format format, double elapsed_s, bool final,
                                  const std::string& run_id = {}) const;

 private:
  struct Gauge {
    std::uint64_t n = 0;
    double sum = 0;
    double max = 0;
    void Add(double value);
  };
  struct Entity {
    std::array<std::uint64_t, kCounters> counts{};
    std::array<bool, kCounters> seen{};
    Gauge throughput;
  };
  struct Physical {
    std::string host, user, process;
  };
  struct Lost {
    std::uint64_t packets = 0, bytes = 0;
  };
  using Path = std::tuple<ParticipantKey, ParticipantKey, Locator>;  // source, receiver, where

  std::map<Guid, Entity> entities_;
  std::map<std::pair<Guid, Guid>, Gauge> history_latency_;
  std::map<Path, Gauge> network_latency_;
  std::map<Path, Lost> lost_;
  std::map<ParticipantKey, Physical> physical_;
  std::uint64_t samples_ = 0;
};

class StatisticsMonitor {
 public:
  // Subscribes `participant` (which must outlive the monitor) to the
  // statistics topics, in the default partition. `run_id` filters the
  // report as in StatisticsTable::Report. Throws std::runtime_error naming
  // what could not be created; in particular when the participant already
  // registered Fast DDS's statistics types itself (its statistics writers
  // are on: FASTDDS_STATISTICS or the fastdds.statistics property).
  StatisticsMonitor(Participant& participant, std::string run_id);
  ~StatisticsMonitor();

  StatisticsMonitor(const StatisticsMonitor&) = delete;
  StatisticsMonitor& operator=(const StatisticsMonitor&) = delete;

  // Takes every waiting statistics sample into the table; returns how many.
  std::uint64_t Poll();
  std::vector<std::string> Report(Format format, double elapsed_s, bool final) const;
  const StatisticsTable& table() const { return table_; }

  class Tap;        // one statistics topic's reader (statistics.cc)
  class Discovery;  // GUID -> topic, from endpoint discovery (statistics.cc)

 private:
  Participant& participant_;
  std::string run_id_;
  StatisticsTable table_;
  std::unique_ptr<Discovery> discovery_;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;  // in the default partition
  std::vector<std::unique_ptr<Tap>> taps_;  // destroyed before subscriber_ is deleted
};

}  // namespace airdrop::dds::spy
