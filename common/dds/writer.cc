#include "common/dds/writer.h"

#include <algorithm>
#include <cstdio>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <stdexcept>

#include "common/dds/internal.h"

namespace airdrop::dds::detail {
namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

// A concurrent MatchedSubscriptions() clears the status trigger a waiter is
// waiting for; waking at least this often bounds the cost of that race.
constexpr std::chrono::milliseconds kMaxWaitSlice{50};

}  // namespace

WriterBase::WriterBase(Participant& participant, std::string_view topic_name,
                       std::string_view profile, const fdds::TypeSupport& type)
    : participant_(participant), topic_name_(topic_name) {
  topic_ = participant_.AcquireTopic(topic_name, type);
  fdds::DomainParticipant& native = participant_.native();
  try {
    fdds::PublisherQos publisher_qos = native.get_default_publisher_qos();
    for (const std::string& partition : participant_.partitions()) {
      publisher_qos.partition().push_back(partition.c_str());
    }
    publisher_ = native.create_publisher(publisher_qos);
    if (publisher_ == nullptr) {
      throw std::runtime_error("airdrop::dds: cannot create Publisher for topic '" + topic_name_ +
                               "'");
    }
    const std::string profile_name(profile);
    fdds::DataWriterQos qos;
    if (publisher_->get_datawriter_qos_from_profile(profile_name, qos) !=
        ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("airdrop::dds: no data_writer profile '" + profile_name +
                               "' in QoS file '" + participant_.qos_file() + "' (topic '" +
                               topic_name_ + "')");
    }
    writer_ = publisher_->create_datawriter_with_profile(topic_, profile_name);
    if (writer_ == nullptr) {
      throw std::runtime_error("airdrop::dds: cannot create DataWriter for topic '" + topic_name_ +
                               "' with profile '" + profile_name + "' (inconsistent QoS?)");
    }
  } catch (...) {
    if (publisher_ != nullptr) {
      native.delete_publisher(publisher_);
    }
    participant_.ReleaseTopic(topic_);
    throw;
  }
}

WriterBase::~WriterBase() {
  if (publisher_->delete_datawriter(writer_) != ReturnCode_t::RETCODE_OK ||
      participant_.native().delete_publisher(publisher_) != ReturnCode_t::RETCODE_OK) {
    std::fprintf(stderr, "airdrop::dds: failed to delete writer of topic '%s'\n",
                 topic_name_.c_str());
  }
  participant_.ReleaseTopic(topic_);
}

bool WriterBase::Write(void* sample) { return writer_->write(sample); }

int WriterBase::MatchedSubscriptions() const {
  fdds::PublicationMatchedStatus status;
  if (writer_->get_publication_matched_status(status) != ReturnCode_t::RETCODE_OK) {
    return 0;
  }
  return status.current_count;
}

bool WriterBase::WaitForMatch(int count, std::chrono::nanoseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  fdds::StatusCondition& condition = writer_->get_statuscondition();
  condition.set_enabled_statuses(fdds::StatusMask::publication_matched());
  fdds::WaitSet wait_set;
  wait_set.attach_condition(condition);
  while (true) {
    // Reading the status resets its trigger, so a match that lands after this
    // read wakes the wait below: no lost wake-up.
    if (MatchedSubscriptions() >= count) {
      return true;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) {
      return false;
    }
    fdds::ConditionSeq active;
    wait_set.wait(active, internal::ToDuration(
                              std::min<std::chrono::nanoseconds>(deadline - now, kMaxWaitSlice)));
  }
}

bool WriterBase::WaitForAcknowledgments(std::chrono::nanoseconds timeout) const {
  return writer_->wait_for_acknowledgments(internal::ToDuration(timeout)) ==
         ReturnCode_t::RETCODE_OK;
}

}  // namespace airdrop::dds::detail
