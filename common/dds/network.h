// Writes a NetworkOptions (common/runtime/network_options.h: transports, discovery,
// statistics) into a Fast DDS participant QoS.
// Thread-safety: a pure function.
#pragma once

#include "common/runtime/network_options.h"

namespace eprosima::fastdds::dds {
class DomainParticipantQos;
}  // namespace eprosima::fastdds::dds

namespace airdrop::dds {

// Writes transports, discovery and statistics into `qos`. Throws
// std::runtime_error on an invalid option (as CheckNetwork reports it).
// Replaces the transports of the QoS file's profile.
void ApplyNetwork(const NetworkOptions& options, eprosima::fastdds::dds::DomainParticipantQos& qos);

}  // namespace airdrop::dds
