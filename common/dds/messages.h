// Typed endpoints for every airdrop topic: the generated wire types of
// idl/airdrop.idl paired with their Writer/Reader. Use with the TopicSpec of
// topics.h, e.g.
//   dds::TransitionWriter writer(participant, dds::kTransitions);
#pragma once

#include "common/dds/reader.h"
#include "common/dds/topics.h"
#include "common/dds/writer.h"
#include "idl/airdrop.h"
#include "idl/airdropPubSubTypes.h"

namespace airdrop::dds {

using TransitionWriter = Writer<msg::TransitionBatch, msg::TransitionBatchPubSubType>;
using TransitionReader = Reader<msg::TransitionBatch, msg::TransitionBatchPubSubType>;
using SampleRequestWriter = Writer<msg::SampleRequest, msg::SampleRequestPubSubType>;
using SampleRequestReader = Reader<msg::SampleRequest, msg::SampleRequestPubSubType>;
using SampleBatchWriter = Writer<msg::SampleBatch, msg::SampleBatchPubSubType>;
using SampleBatchReader = Reader<msg::SampleBatch, msg::SampleBatchPubSubType>;
using PriorityUpdateWriter = Writer<msg::PriorityUpdate, msg::PriorityUpdatePubSubType>;
using PriorityUpdateReader = Reader<msg::PriorityUpdate, msg::PriorityUpdatePubSubType>;
using WeightsWriter = Writer<msg::ActorWeights, msg::ActorWeightsPubSubType>;
using WeightsReader = Reader<msg::ActorWeights, msg::ActorWeightsPubSubType>;
using EpisodeWriter = Writer<msg::EpisodeResult, msg::EpisodeResultPubSubType>;
using EpisodeReader = Reader<msg::EpisodeResult, msg::EpisodeResultPubSubType>;
using ControlWriter = Writer<msg::Control, msg::ControlPubSubType>;
using ControlReader = Reader<msg::Control, msg::ControlPubSubType>;
using StatusWriter = Writer<msg::ProcessStatus, msg::ProcessStatusPubSubType>;
using StatusReader = Reader<msg::ProcessStatus, msg::ProcessStatusPubSubType>;
using ExitSummaryWriter = Writer<msg::ExitSummary, msg::ExitSummaryPubSubType>;
using ExitSummaryReader = Reader<msg::ExitSummary, msg::ExitSummaryPubSubType>;
using AckWriter = Writer<msg::StreamAck, msg::StreamAckPubSubType>;
using AckReader = Reader<msg::StreamAck, msg::StreamAckPubSubType>;

}  // namespace airdrop::dds
