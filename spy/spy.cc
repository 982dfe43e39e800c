#include "spy/spy.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <limits>
#include <ostream>
#include <string_view>

#include "common/dds/internal.h"
#include "common/dds/messages.h"
#include "common/dds/participant.h"
#include "common/dds/security.h"
#include "spy/statistics.h"

namespace airdrop::dds::spy {

namespace fdds = eprosima::fastdds::dds;

// Type-erased view of one subscribed topic.
class Spy::Tap {
 public:
  virtual ~Tap() = default;
  virtual fdds::Condition& condition() = 0;
  // Formats and writes up to `max` waiting samples to `out`; returns how many.
  virtual std::uint64_t Drain(std::uint64_t max, Format format, std::ostream& out) = 0;
};

namespace {

template <typename T, typename PubSubType>
class TypedTap final : public Spy::Tap {
 public:
  TypedTap(Participant& participant, const TopicSpec& topic)
      : short_name_(topic.short_name), reader_(participant, topic.name, ReaderProfile(topic)) {}

  fdds::Condition& condition() override { return reader_.data_condition(); }

  std::uint64_t Drain(std::uint64_t max, Format format, std::ostream& out) override {
    std::uint64_t printed = 0;
    while (printed < max && reader_.TakeNext(sample_)) {
      out << FormatSample(short_name_, sample_, format) << '\n';
      ++printed;
    }
    return printed;
  }

 private:
  // A tool must never acknowledge a lossless stream: a slow or stopped spy
  // would otherwise hold back the writers (see spy.h). Only the latest-state
  // and status profiles are safe to share; everything else (lossless
  // streams, episodes, acks) is watched with the best-effort monitor profile.
  static std::string_view ReaderProfile(const TopicSpec& topic) {
    if (topic.profile == kLatestStateProfile || topic.profile == kStatusProfile) {
      return topic.profile;
    }
    return kMonitorProfile;
  }

  std::string_view short_name_;
  Reader<T, PubSubType> reader_;
  T sample_;  // reused: its sequences keep their capacity
};

std::unique_ptr<Spy::Tap> MakeTap(Participant& participant, const TopicSpec& topic) {
  const std::string_view name = topic.short_name;
  if (name == kTransitions.short_name) {
    return std::make_unique<TypedTap<msg::TransitionBatch, msg::TransitionBatchPubSubType>>(
        participant, topic);
  }
  if (name == kSampleRequests.short_name) {
    return std::make_unique<TypedTap<msg::SampleRequest, msg::SampleRequestPubSubType>>(participant,
                                                                                        topic);
  }
  if (name == kSampleBatches.short_name) {
    return std::make_unique<TypedTap<msg::SampleBatch, msg::SampleBatchPubSubType>>(participant,
                                                                                    topic);
  }
  if (name == kPriorityUpdates.short_name) {
    return std::make_unique<TypedTap<msg::PriorityUpdate, msg::PriorityUpdatePubSubType>>(
        participant, topic);
  }
  if (name == kWeights.short_name) {
    return std::make_unique<TypedTap<msg::ActorWeights, msg::ActorWeightsPubSubType>>(participant,
                                                                                      topic);
  }
  if (name == kEpisodes.short_name) {
    return std::make_unique<TypedTap<msg::EpisodeResult, msg::EpisodeResultPubSubType>>(participant,
                                                                                        topic);
  }
  if (name == kControl.short_name) {
    return std::make_unique<TypedTap<msg::Control, msg::ControlPubSubType>>(participant, topic);
  }
  if (name == kStatus.short_name) {
    return std::make_unique<TypedTap<msg::ProcessStatus, msg::ProcessStatusPubSubType>>(participant,
                                                                                        topic);
  }
  if (name == kAcks.short_name) {
    return std::make_unique<TypedTap<msg::StreamAck, msg::StreamAckPubSubType>>(participant, topic);
  }
  AIRDROP_CHECK(false && "topic missing from MakeTap");
  return nullptr;
}

}  // namespace

Spy::Spy(const SpyOptions& options, std::ostream& out)
    : options_(options), out_(out), stop_condition_(std::make_unique<fdds::GuardCondition>()) {
  ParticipantOptions participant_options;
  participant_options.qos_file = options_.qos_file;
  participant_options.run_id = options_.run_id;
  participant_options.role = std::string(kSpyRole);
  // One name per spy process: two spies on a run are not impostors of each other.
  participant_options.process = "airdrop-spy-" + std::to_string(::getpid());
  // Always explicit: an empty list would mean "the default partition only".
  if (!options_.partitions.empty()) {
    participant_options.partitions = options_.partitions;
  } else if (!options_.run_id.empty()) {
    participant_options.partitions = {RunPartition(options_.run_id)};
  } else {
    participant_options.partitions = kDefaultPartitions;
  }
  if (options_.secure) {
    participant_options.security_dir =
        options_.security_dir.empty() ? DefaultSecurityDir() : options_.security_dir;
  }
  participant_options.network = options_.network;
  if (options_.statistics) {
    // The spy's own participant must not publish statistics: Fast DDS would
    // register its own C++ types under the names the spy's readers use.
    participant_options.network.statistics = false;
    ::unsetenv("FASTDDS_STATISTICS");
  }
  participant_ =
      std::make_unique<Participant>(options_.domain_id, "airdrop-spy", participant_options);
  if (options_.statistics) {
    // With --run-id, only the run's participants are reported.
    statistics_ = std::make_unique<StatisticsMonitor>(*participant_, options_.run_id);
  }
  // Status last: once a status writer matches the spy, all its readers
  // exist (tests wait for that).
  std::vector<const TopicSpec*> topics = options_.topics;
  std::stable_partition(topics.begin(), topics.end(), [](const TopicSpec* topic) {
    return topic->short_name != kStatus.short_name;
  });
  for (const TopicSpec* topic : topics) {
    taps_.push_back(MakeTap(*participant_, *topic));
  }
}

Spy::~Spy() = default;

std::uint64_t Spy::Run() {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  const Clock::time_point deadline =
      options_.duration_s ? start + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(*options_.duration_s))
                          : Clock::time_point::max();
  const std::uint64_t limit = options_.count.value_or(std::numeric_limits<std::uint64_t>::max());
  // Statistics are taken every kStatisticsPoll (their readers keep the
  // newest samples of each entity meanwhile) and summarised every period.
  constexpr std::chrono::milliseconds kStatisticsPoll(200);
  const Clock::duration period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options_.stats_period_s));
  Clock::time_point next_poll = start + kStatisticsPoll;
  Clock::time_point next_report = start + period;
  const auto report = [&](bool final) {
    statistics_->Poll();
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    for (const std::string& line : statistics_->Report(options_.format, elapsed, final)) {
      out_ << line << '\n';
    }
    out_.flush();
  };

  // Local to Run(): destroyed, detaching every condition, before the readers are.
  fdds::WaitSet wait_set;
  wait_set.attach_condition(*stop_condition_);
  for (const auto& tap : taps_) {
    wait_set.attach_condition(tap->condition());
  }

  std::uint64_t printed = 0;
  while (printed < limit && !stop_requested_.load(std::memory_order_acquire)) {
    const Clock::time_point now = Clock::now();
    if (now >= deadline) {
      break;
    }
    const Clock::time_point wake = statistics_ ? std::min(deadline, next_poll) : deadline;
    fdds::ConditionSeq active;
    // A far-away deadline saturates in ToDuration.
    wait_set.wait(active, wake == Clock::time_point::max()
                              ? internal::ToDuration(std::chrono::hours(24))
                              : internal::ToDuration(wake - now));
    for (const auto& tap : taps_) {
      if (printed >= limit) {
        break;
      }
      printed += tap->Drain(limit - printed, options_.format, out_);
    }
    out_.flush();
    if (statistics_ && Clock::now() >= next_poll) {
      statistics_->Poll();
      next_poll = Clock::now() + kStatisticsPoll;
      if (Clock::now() >= next_report && Clock::now() < deadline) {
        report(false);
        while (next_report <= Clock::now()) {
          next_report += period;
        }
      }
    }
  }
  if (statistics_) {
    report(true);
  }
  return printed;
}

void Spy::Stop() {
  stop_requested_.store(true, std::memory_order_release);
  stop_condition_->set_trigger_value(true);
}

}  // namespace airdrop::dds::spy
