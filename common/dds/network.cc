#include "common/dds/network.h"

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <memory>
#include <stdexcept>

namespace airdrop::dds {
namespace {

eprosima::fastrtps::rtps::Locator_t UdpLocator(const Endpoint& endpoint) {
  eprosima::fastrtps::rtps::Locator_t locator;
  locator.kind = LOCATOR_KIND_UDPv4;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(locator, endpoint.address);
  locator.port = endpoint.port;
  return locator;
}

}  // namespace

void ApplyNetwork(const NetworkOptions& options,
                  eprosima::fastdds::dds::DomainParticipantQos& qos) {
  namespace rtps = eprosima::fastdds::rtps;
  if (const Status status = CheckNetwork(options); !status.ok()) {
    throw std::runtime_error("airdrop::dds: " + status.message());
  }
  // Transports. The shared-memory segment is 32 MiB: the default 512 KiB
  // overflowed under a burst (PLATFORM.md).
  auto& transport = qos.transport();
  transport.use_builtin_transports = false;
  transport.user_transports.clear();
  if (options.transport == Transport::kShmUdp) {
    auto shm = std::make_shared<rtps::SharedMemTransportDescriptor>();
    shm->segment_size(32u << 20);
    shm->port_queue_capacity(1024);
    shm->healthy_check_timeout_ms(250);
    transport.user_transports.push_back(shm);
  }
  auto udp = std::make_shared<rtps::UDPv4TransportDescriptor>();
  udp->maxInitialPeersRange = kPeerParticipantIds;
  transport.user_transports.push_back(udp);

  auto& builtin = qos.wire_protocol().builtin;
  for (const std::string& list : options.peers) {
    const auto peers = ParsePeers(list);  // named: *ParsePeers(list) in the range-for would dangle
    for (const Endpoint& peer : *peers) {
      builtin.initialPeersList.push_back(UdpLocator(peer));  // port 0: ids 0..kPeerParticipantIds-1
    }
  }
  if (!options.discovery_server.empty()) {
    rtps::RemoteServerAttributes server;
    rtps::get_server_client_default_guidPrefix(0, server.guidPrefix);
    server.metatrafficUnicastLocatorList.push_back(
        UdpLocator(*ParseHostPort(options.discovery_server)));
    auto& discovery = builtin.discovery_config;
    discovery.discoveryProtocol = options.monitor
                                      ? eprosima::fastrtps::rtps::DiscoveryProtocol_t::SUPER_CLIENT
                                      : eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
    discovery.m_DiscoveryServers.push_back(server);
    // Ping a server not yet found every 250 ms (default 450 ms).
    discovery.discoveryServer_client_syncperiod = eprosima::fastrtps::Duration_t(0, 250000000);
  }
  if (options.statistics) {
    qos.properties().properties().emplace_back("fastdds.statistics", StatisticsTopicList());
  }
}

}  // namespace airdrop::dds
