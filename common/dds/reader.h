// Reader<T, PubSubType>: an RAII DataReader for one topic, created from a QoS
// profile of the project's XML file (common/dds/topics.h names them).
//
// Waiting is event-driven: Wait() blocks on a WaitSet holding the reader's
// ReadCondition (any sample state) and a GuardCondition that Wake() raises,
// so a stopping thread can interrupt a blocked Wait() at once.
//
// Thread-safety: Take, TakeNext, MatchedPublications and Wake may be called
// from any thread. Wait() may be called by one thread at a time. The
// Participant must outlive the Reader. Anything that attaches
// data_condition() to its own WaitSet must destroy or detach that WaitSet
// before the Reader is destroyed.
#pragma once

#include <chrono>
#include <cstddef>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/dds/participant.h"
#include "common/dds/topics.h"

namespace eprosima::fastdds::dds {
class Condition;
class DataReader;
class GuardCondition;
class ReadCondition;
class Subscriber;
class Topic;
class WaitSet;
}  // namespace eprosima::fastdds::dds

namespace airdrop::dds {
namespace detail {

// The type-independent part of Reader, compiled once in reader.cc.
class ReaderBase {
 public:
  ReaderBase(Participant& participant, std::string_view topic_name, std::string_view profile,
             const eprosima::fastdds::dds::TypeSupport& type);
  ~ReaderBase();

  ReaderBase(const ReaderBase&) = delete;
  ReaderBase& operator=(const ReaderBase&) = delete;

  enum class TakeResult { kValid, kInvalid, kEmpty };
  // Takes the next sample, deserialising into *sample if it is valid data.
  // `sender` (if not null) gets the writer's participant GUID prefix.
  TakeResult TakeNext(void* sample, ParticipantKey* sender = nullptr);
  bool Wait(std::chrono::nanoseconds timeout);
  void Wake();
  int MatchedPublications() const;
  eprosima::fastdds::dds::Condition& data_condition();
  const std::string& topic_name() const { return topic_name_; }

 private:
  Participant& participant_;
  std::string topic_name_;
  eprosima::fastdds::dds::Topic* topic_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  eprosima::fastdds::dds::ReadCondition* read_condition_ = nullptr;
  std::unique_ptr<eprosima::fastdds::dds::GuardCondition> wake_;
  std::unique_ptr<eprosima::fastdds::dds::WaitSet> wait_set_;
};

}  // namespace detail

template <typename T, typename PubSubType>
class Reader {
 public:
  // Creates topic (shared within the participant), subscriber and reader with
  // data_reader profile `profile`. Throws std::runtime_error naming the
  // entity that could not be created (e.g. a profile missing from the file).
  Reader(Participant& participant, std::string_view topic_name, std::string_view profile)
      : base_(participant, topic_name, profile,
              eprosima::fastdds::dds::TypeSupport(new PubSubType())) {}
  // The topic's own name and profile (topics.h).
  Reader(Participant& participant, const TopicSpec& topic)
      : Reader(participant, topic.name, topic.profile) {}

  // Replaces the contents of `out` with up to `max` received samples, oldest
  // first, removing them from the reader. Returns how many (0 if none is
  // waiting). Samples that carry no data (e.g. a writer went away) are
  // consumed and not counted.
  std::size_t Take(std::vector<T>& out, std::size_t max) {
    out.clear();
    while (out.size() < max) {
      T& slot = out.emplace_back();
      const auto result = base_.TakeNext(&slot);
      if (result != detail::ReaderBase::TakeResult::kValid) {
        out.pop_back();
        if (result == detail::ReaderBase::TakeResult::kEmpty) {
          break;
        }
      }
    }
    return out.size();
  }

  // Takes one sample into `sample`, reusing its storage; returns false (and
  // leaves `sample` unspecified) when no sample with data is waiting.
  // `sender`, if given, gets the GUID prefix of the writer's participant:
  // the publication's identity, to look up in participant.roster().
  bool TakeNext(T& sample, ParticipantKey* sender = nullptr) {
    while (true) {
      switch (base_.TakeNext(&sample, sender)) {
        case detail::ReaderBase::TakeResult::kValid:
          return true;
        case detail::ReaderBase::TakeResult::kEmpty:
          return false;
        case detail::ReaderBase::TakeResult::kInvalid:
          break;
      }
    }
  }

  // Blocks until a sample is waiting, `timeout` passes or Wake() is called;
  // returns whether a sample is waiting. Returns at once when one already is.
  bool Wait(std::chrono::nanoseconds timeout) { return base_.Wait(timeout); }

  // Makes the Wait() in progress, or else the next one, return at once.
  void Wake() { base_.Wake(); }

  // Writers currently matched.
  int MatchedPublications() const { return base_.MatchedPublications(); }

  // Triggered while samples are waiting; for callers that wait on several
  // readers with one WaitSet.
  eprosima::fastdds::dds::Condition& data_condition() { return base_.data_condition(); }

  const std::string& topic_name() const { return base_.topic_name(); }

 private:
  detail::ReaderBase base_;
};

}  // namespace airdrop::dds
