#include "common/runtime/network_options.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <sys/socket.h>

#include <string>

namespace airdrop {
namespace {

// The first IPv4 address `host` resolves to, or an error naming it.
StatusOr<std::string> ResolveIpv4(const std::string& host) {
  if (host.empty()) return Status::Error("empty host name");
  in_addr literal{};
  if (::inet_pton(AF_INET, host.c_str(), &literal) == 1) return host;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  const int rc = ::getaddrinfo(host.c_str(), nullptr, &hints, &found);
  if (rc != 0 || found == nullptr) {
    return Status::Error("host '" + host + "' does not resolve to an IPv4 address (" +
                         ::gai_strerror(rc) + ")");
  }
  char text[INET_ADDRSTRLEN] = {};
  ::inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(found->ai_addr)->sin_addr, text,
              sizeof(text));
  ::freeaddrinfo(found);
  return std::string(text);
}

StatusOr<uint16_t> ParsePort(const std::string& text, const std::string& whole) {
  if (text.empty() || text.size() > 5 ||
      text.find_first_not_of("0123456789") != std::string::npos) {
    return Status::Error("port '" + text + "' in '" + whole + "' is not a number in 1..65535");
  }
  const long port = std::stol(text);
  if (port < 1 || port > 65535) {
    return Status::Error("port '" + text + "' in '" + whole + "' is not a number in 1..65535");
  }
  return static_cast<uint16_t>(port);
}

// "HOST" or "HOST:PORT"; port 0 when absent and allowed.
StatusOr<Endpoint> ParseOne(const std::string& text, bool port_required) {
  const size_t colon = text.rfind(':');
  Endpoint endpoint;
  std::string host = text;
  if (colon != std::string::npos) {
    host = text.substr(0, colon);
    auto port = ParsePort(text.substr(colon + 1), text);
    if (!port.ok()) return port.status();
    endpoint.port = *port;
  } else if (port_required) {
    return Status::Error("'" + text + "' has no port: expected HOST:PORT");
  }
  auto address = ResolveIpv4(host);
  if (!address.ok()) return address.status();
  endpoint.address = *address;
  return endpoint;
}

}  // namespace

StatusOr<Transport> ParseTransport(const std::string& text) {
  if (text == "shm+udp") return Transport::kShmUdp;
  if (text == "udp") return Transport::kUdp;
  return Status::Error("unknown transport '" + text + "': expected shm+udp or udp");
}

const char* TransportName(Transport transport) {
  return transport == Transport::kUdp ? "udp" : "shm+udp";
}

StatusOr<Endpoint> ParseHostPort(const std::string& text) {
  return ParseOne(text, /*port_required=*/true);
}

StatusOr<std::vector<Endpoint>> ParsePeers(const std::string& text) {
  std::vector<Endpoint> peers;
  size_t begin = 0;
  while (begin <= text.size()) {
    const size_t comma = text.find(',', begin);
    const std::string item =
        text.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    if (item.empty()) return Status::Error("empty host in peer list '" + text + "'");
    auto peer = ParseOne(item, /*port_required=*/false);
    if (!peer.ok()) return peer.status();
    peers.push_back(*peer);
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  return peers;
}

Status CheckNetwork(const NetworkOptions& options) {
  if (!options.discovery_server.empty()) {
    auto server = ParseHostPort(options.discovery_server);
    if (!server.ok()) return Status::Error("--discovery-server: " + server.status().message());
  }
  for (const std::string& peer : options.peers) {
    auto parsed = ParsePeers(peer);
    if (!parsed.ok()) return Status::Error("--peers: " + parsed.status().message());
  }
  return Status::Ok();
}

const char* StatisticsTopicList() {
  return "HISTORY_LATENCY_TOPIC;NETWORK_LATENCY_TOPIC;PUBLICATION_THROUGHPUT_TOPIC;"
         "SUBSCRIPTION_THROUGHPUT_TOPIC;RTPS_SENT_TOPIC;RTPS_LOST_TOPIC;RESENT_DATAS_TOPIC;"
         "HEARTBEAT_COUNT_TOPIC;ACKNACK_COUNT_TOPIC;NACKFRAG_COUNT_TOPIC;GAP_COUNT_TOPIC;DATA_"
         "COUNT_TOPIC;"
         "SAMPLE_DATAS_TOPIC;PDP_PACKETS_TOPIC;EDP_PACKETS_TOPIC;DISCOVERY_TOPIC;PHYSICAL_DATA_"
         "TOPIC";
}

}  // namespace airdrop
