// The airdrop topics and QoS profile names: one place that says which topic
// carries which type, under which profile. Constants only; thread-safe.
//
// Topic names use '/' as a separator ("airdrop/transitions"). Fast DDS 2.9
// and Cyclone DDS 0.10 both accept it (checked by hand, see the report of
// common/dds); it is also how ROS 2 names its DDS topics ("rt/...").
#pragma once

#include <array>
#include <string_view>

namespace airdrop::dds {

// Profile names in deploy/qos/airdrop_qos.xml.
inline constexpr std::string_view kParticipantProfile = "airdrop_participant";
// RELIABLE, KEEP_ALL, bounded history; a failed write is back-pressure.
inline constexpr std::string_view kLosslessProfile = "lossless";
// RELIABLE, KEEP_LAST 1, TRANSIENT_LOCAL: late joiners get the newest sample.
inline constexpr std::string_view kLatestStateProfile = "latest_state";
// Reader only, control topic: KEEP_ALL, so a foreign writer's samples
// cannot displace the learner's stop before it is taken.
inline constexpr std::string_view kControlReaderProfile = "control";
// BEST_EFFORT, KEEP_LAST small.
inline constexpr std::string_view kStatusProfile = "status";
// Reader only: BEST_EFFORT KEEP_LAST, for tools that must never slow a
// lossless stream down (they never acknowledge).
inline constexpr std::string_view kMonitorProfile = "monitor";
// Reader only, status topic: RELIABLE, TRANSIENT_LOCAL, so a starting
// process sees every peer's latest status at once.
inline constexpr std::string_view kPeersProfile = "peers";

// A topic: its short name (airdrop-spy's argument), its DDS name, the IDL
// type carried, and the profile its writers and readers use.
struct TopicSpec {
  std::string_view short_name;
  std::string_view name;
  std::string_view type_name;
  std::string_view profile;
};

// Lossless with short queues: the replay's rate limiter back-pressures actors.
inline constexpr std::string_view kTransitionsProfile = "transitions";
inline constexpr TopicSpec kTransitions{"transitions", "airdrop/transitions",
                                        "airdrop::msg::TransitionBatch", kTransitionsProfile};
inline constexpr TopicSpec kSampleRequests{"sample_requests", "airdrop/sample_requests",
                                           "airdrop::msg::SampleRequest", kLosslessProfile};
inline constexpr TopicSpec kSampleBatches{"sample_batches", "airdrop/sample_batches",
                                          "airdrop::msg::SampleBatch", kLosslessProfile};
inline constexpr TopicSpec kPriorityUpdates{"priority_updates", "airdrop/priority_updates",
                                            "airdrop::msg::PriorityUpdate", kLosslessProfile};
inline constexpr TopicSpec kWeights{"weights", "airdrop/weights", "airdrop::msg::ActorWeights",
                                    kLatestStateProfile};
inline constexpr std::string_view kEpisodesProfile = "episodes";
inline constexpr TopicSpec kEpisodes{"episodes", "airdrop/episodes", "airdrop::msg::EpisodeResult",
                                     kEpisodesProfile};
inline constexpr TopicSpec kControl{"control", "airdrop/control", "airdrop::msg::Control",
                                    kLatestStateProfile};
inline constexpr TopicSpec kStatus{"status", "airdrop/status", "airdrop::msg::ProcessStatus",
                                   kStatusProfile};
// Flow control of the actors' streams (replay -> actors): KEEP_LAST 1.
inline constexpr std::string_view kSummariesProfile = "summaries";
// Not in kAllTopics (the spy's list): one message per process at its exit.
inline constexpr TopicSpec kSummaries{"summaries", "airdrop/summaries", "airdrop::msg::ExitSummary",
                                      kSummariesProfile};
inline constexpr std::string_view kAcksProfile = "acks";
inline constexpr TopicSpec kAcks{"acks", "airdrop/acks", "airdrop::msg::StreamAck", kAcksProfile};

inline constexpr std::array<TopicSpec, 9> kAllTopics{
    kTransitions, kSampleRequests, kSampleBatches, kPriorityUpdates, kWeights, kEpisodes,
    kControl,     kStatus,         kAcks};

// The topic whose short name is `short_name`, or nullptr.
constexpr const TopicSpec* FindTopic(std::string_view short_name) {
  for (const TopicSpec& topic : kAllTopics) {
    if (topic.short_name == short_name) {
      return &topic;
    }
  }
  return nullptr;
}

// Largest domain id usable with the default RTPS port mapping (PB 7400, DG 250,
// PG 2): 7400 + 250 * id + offsets must stay below 65536.
inline constexpr int kMaxDomainId = 232;

}  // namespace airdrop::dds
