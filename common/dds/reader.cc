#include "common/dds/reader.h"

#include <algorithm>
#include <cstdio>
#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/ReadCondition.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <stdexcept>
#include <utility>

#include "common/dds/internal.h"

namespace airdrop::dds::detail {
namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

}  // namespace

ReaderBase::ReaderBase(Participant& participant, std::string_view topic_name,
                       std::string_view profile, const fdds::TypeSupport& type)
    : participant_(participant), topic_name_(topic_name) {
  topic_ = participant_.AcquireTopic(topic_name, type);
  fdds::DomainParticipant& native = participant_.native();
  try {
    fdds::SubscriberQos subscriber_qos = native.get_default_subscriber_qos();
    for (const std::string& partition : participant_.partitions()) {
      subscriber_qos.partition().push_back(partition.c_str());
    }
    subscriber_ = native.create_subscriber(subscriber_qos);
    if (subscriber_ == nullptr) {
      throw std::runtime_error("airdrop::dds: cannot create Subscriber for topic '" + topic_name_ +
                               "'");
    }
    const std::string profile_name(profile);
    fdds::DataReaderQos qos;
    if (subscriber_->get_datareader_qos_from_profile(profile_name, qos) !=
        ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("airdrop::dds: no data_reader profile '" + profile_name +
                               "' in QoS file '" + participant_.qos_file() + "' (topic '" +
                               topic_name_ + "')");
    }
    reader_ = subscriber_->create_datareader_with_profile(topic_, profile_name);
    if (reader_ == nullptr) {
      throw std::runtime_error("airdrop::dds: cannot create DataReader for topic '" + topic_name_ +
                               "' with profile '" + profile_name + "' (inconsistent QoS?)");
    }
    read_condition_ = reader_->create_readcondition(fdds::ANY_SAMPLE_STATE, fdds::ANY_VIEW_STATE,
                                                    fdds::ANY_INSTANCE_STATE);
    if (read_condition_ == nullptr) {
      throw std::runtime_error("airdrop::dds: cannot create ReadCondition for topic '" +
                               topic_name_ + "'");
    }
    wake_ = std::make_unique<fdds::GuardCondition>();
    wait_set_ = std::make_unique<fdds::WaitSet>();
    if (wait_set_->attach_condition(*read_condition_) != ReturnCode_t::RETCODE_OK ||
        wait_set_->attach_condition(*wake_) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("airdrop::dds: cannot attach conditions to a WaitSet for topic '" +
                               topic_name_ + "'");
    }
  } catch (...) {
    wait_set_.reset();
    if (read_condition_ != nullptr) {
      reader_->delete_readcondition(read_condition_);
    }
    if (reader_ != nullptr) {
      subscriber_->delete_datareader(reader_);
    }
    if (subscriber_ != nullptr) {
      native.delete_subscriber(subscriber_);
    }
    participant_.ReleaseTopic(topic_);
    throw;
  }
}

ReaderBase::~ReaderBase() {
  wait_set_.reset();  // detaches both conditions
  wake_.reset();
  if (reader_->delete_readcondition(read_condition_) != ReturnCode_t::RETCODE_OK ||
      subscriber_->delete_datareader(reader_) != ReturnCode_t::RETCODE_OK ||
      participant_.native().delete_subscriber(subscriber_) != ReturnCode_t::RETCODE_OK) {
    std::fprintf(stderr, "airdrop::dds: failed to delete reader of topic '%s'\n",
                 topic_name_.c_str());
  }
  participant_.ReleaseTopic(topic_);
}

ReaderBase::TakeResult ReaderBase::TakeNext(void* sample, ParticipantKey* sender) {
  fdds::SampleInfo info;
  if (reader_->take_next_sample(sample, &info) != ReturnCode_t::RETCODE_OK) {
    return TakeResult::kEmpty;
  }
  if (sender != nullptr) {
    const auto& prefix = info.sample_identity.writer_guid().guidPrefix.value;
    std::copy(std::begin(prefix), std::end(prefix), sender->begin());
  }
  return info.valid_data ? TakeResult::kValid : TakeResult::kInvalid;
}

bool ReaderBase::Wait(std::chrono::nanoseconds timeout) {
  fdds::ConditionSeq active;
  // RETCODE_TIMEOUT leaves `active` empty; the trigger values below decide.
  wait_set_->wait(active, internal::ToDuration(timeout));
  if (wake_->get_trigger_value()) {
    wake_->set_trigger_value(false);
  }
  return read_condition_->get_trigger_value();
}

void ReaderBase::Wake() { wake_->set_trigger_value(true); }

int ReaderBase::MatchedPublications() const {
  fdds::SubscriptionMatchedStatus status;
  if (reader_->get_subscription_matched_status(status) != ReturnCode_t::RETCODE_OK) {
    return 0;
  }
  return status.current_count;
}

fdds::Condition& ReaderBase::data_condition() { return *read_condition_; }

}  // namespace airdrop::dds::detail
