// How a participant reaches its peers: the transports it uses (shared memory
// for same-host peers plus UDPv4, or UDPv4 only), how it discovers them
// (multicast, a Fast DDS discovery server, or unicast initial peers), and
// whether it publishes Fast DDS's statistics topics.
//
// Plain C++ (no DDS), unit-tested; common/dds/network.h writes the choice
// into a Fast DDS participant QoS.
// Thread-safety: none needed (values and pure functions).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/base/status.h"

namespace airdrop {

enum class Transport {
  kShmUdp,  // shared memory to peers on this host, UDPv4 to the others
  kUdp,     // UDPv4 only (loopback included)
};

// "shm+udp" | "udp".
StatusOr<Transport> ParseTransport(const std::string& text);
const char* TransportName(Transport transport);

// An IPv4 address and a UDP port.
struct Endpoint {
  std::string address;  // dotted quad, resolved
  uint16_t port = 0;
  bool operator==(const Endpoint& o) const { return address == o.address && port == o.port; }
};

// "HOST:PORT" (HOST a dotted quad or a name this machine resolves to IPv4;
// PORT 1..65535). The error names the part that is wrong.
StatusOr<Endpoint> ParseHostPort(const std::string& text);
// "HOST[,HOST...]": each HOST a dotted quad or a resolvable name, optionally
// with ":PORT" (a participant's metatraffic unicast port; without one, the
// ports of participant ids 0..kPeerParticipantIds-1 on the domain are tried).
StatusOr<std::vector<Endpoint>> ParsePeers(const std::string& text);

// How many participant ids per peer host are contacted when a peer has no
// port: every airdrop process on a host takes the lowest free id, so 32
// covers a host with 30 actors plus a monitor.
constexpr int kPeerParticipantIds = 32;

struct NetworkOptions {
  Transport transport = Transport::kShmUdp;
  // Non-empty: discovery through the Fast DDS discovery server (server id 0,
  // as `fastdds discovery -i 0 -l HOST -p PORT` runs it) at this endpoint,
  // instead of multicast. Peers the server knows are found; nothing else.
  std::string discovery_server;  // "HOST:PORT"
  // Unicast initial peers (hosts), in addition to multicast.
  std::vector<std::string> peers;
  // Fast DDS statistics topics (_fastdds_statistics_*: latency, throughput,
  // resent data, lost packets, ...), as eProsima's Fast DDS Monitor reads.
  bool statistics = false;
  // A monitoring tool: with a discovery server, a SUPER_CLIENT (it hears of
  // every participant, not only those sharing its topics).
  bool monitor = false;
};

// Checks `options` (addresses resolve, ports in range); the error names the
// flag's value that is wrong.
Status CheckNetwork(const NetworkOptions& options);

// The statistics topics --statistics turns on (the value of Fast DDS's
// "fastdds.statistics" property).
const char* StatisticsTopicList();

}  // namespace airdrop
