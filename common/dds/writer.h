// Writer<T, PubSubType>: an RAII DataWriter for one topic, created from a QoS
// profile of the project's XML file (common/dds/topics.h names them).
//
// Write() never drops silently. Under the "lossless" and "transitions"
// profiles (RELIABLE, KEEP_ALL, bounded history) a full history - readers not
// keeping up - makes Write() block for at most the profile's
// max_blocking_time (100 ms) and then return false; Fast DDS 2.9 often gives
// up sooner (0.2-5 ms seen) when an acknowledgement arrives that frees no
// room. Either way false means "not accepted": the caller owns that
// back-pressure (retry, slow down, or count a drop).
//
// Destroying a Writer discards what readers have not acknowledged yet; call
// WaitForAcknowledgments() first when the last samples matter.
//
// Thread-safety: all methods may be called from any thread concurrently.
// The Participant must outlive the Writer.
#pragma once

#include <chrono>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <string>
#include <string_view>

#include "common/dds/participant.h"
#include "common/dds/topics.h"

namespace eprosima::fastdds::dds {
class DataWriter;
class Publisher;
class Topic;
}  // namespace eprosima::fastdds::dds

namespace airdrop::dds {
namespace detail {

// The type-independent part of Writer, compiled once in writer.cc.
class WriterBase {
 public:
  WriterBase(Participant& participant, std::string_view topic_name, std::string_view profile,
             const eprosima::fastdds::dds::TypeSupport& type);
  ~WriterBase();

  WriterBase(const WriterBase&) = delete;
  WriterBase& operator=(const WriterBase&) = delete;

  bool Write(void* sample);
  int MatchedSubscriptions() const;
  bool WaitForMatch(int count, std::chrono::nanoseconds timeout) const;
  bool WaitForAcknowledgments(std::chrono::nanoseconds timeout) const;
  const std::string& topic_name() const { return topic_name_; }

 private:
  Participant& participant_;
  std::string topic_name_;
  eprosima::fastdds::dds::Topic* topic_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

}  // namespace detail

template <typename T, typename PubSubType>
class Writer {
 public:
  // Creates topic (shared within the participant), publisher and writer with
  // data_writer profile `profile`. Throws std::runtime_error naming the
  // entity that could not be created (e.g. a profile missing from the file).
  Writer(Participant& participant, std::string_view topic_name, std::string_view profile)
      : base_(participant, topic_name, profile,
              eprosima::fastdds::dds::TypeSupport(new PubSubType())) {}
  // The topic's own name and profile (topics.h).
  Writer(Participant& participant, const TopicSpec& topic)
      : Writer(participant, topic.name, topic.profile) {}

  // Publishes `sample`. False means it was not accepted: back-pressure (the
  // history stayed full) or an error. Never blocks for longer than the
  // profile's max_blocking_time.
  [[nodiscard]] bool Write(const T& sample) {
    // Fast DDS takes void*, but serialisation only reads the sample.
    return base_.Write(const_cast<T*>(&sample));
  }

  // Readers currently matched.
  int MatchedSubscriptions() const { return base_.MatchedSubscriptions(); }

  // Blocks (without polling) until at least `count` readers are matched or
  // `timeout` passes; returns whether they are.
  bool WaitForMatch(int count, std::chrono::nanoseconds timeout) const {
    return base_.WaitForMatch(count, timeout);
  }

  // Blocks until every reliable reader acknowledged everything written or
  // `timeout` passes; returns whether all was acknowledged. Use before
  // destroying a writer whose last samples must arrive.
  bool WaitForAcknowledgments(std::chrono::nanoseconds timeout) const {
    return base_.WaitForAcknowledgments(timeout);
  }

  const std::string& topic_name() const { return base_.topic_name(); }

 private:
  detail::WriterBase base_;
};

}  // namespace airdrop::dds
