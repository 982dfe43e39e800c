// The network flags' parsing (common/runtime/network_options.h): transports,
// HOST:PORT for a discovery server, peer lists; errors name what is wrong.
#include "common/runtime/network_options.h"

#include <gtest/gtest.h>

namespace airdrop {
namespace {

TEST(NetworkOptions, Transports) {
  ASSERT_TRUE(ParseTransport("shm+udp").ok());
  EXPECT_EQ(*ParseTransport("shm+udp"), Transport::kShmUdp);
  EXPECT_EQ(*ParseTransport("udp"), Transport::kUdp);
  EXPECT_STREQ(TransportName(Transport::kUdp), "udp");
  const auto bad = ParseTransport("tcp");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("'tcp'"), std::string::npos) << bad.status().message();
}

TEST(NetworkOptions, HostPort) {
  const auto e = ParseHostPort("10.1.2.3:11811");
  ASSERT_TRUE(e.ok()) << e.status().message();
  EXPECT_EQ(e->address, "10.1.2.3");
  EXPECT_EQ(e->port, 11811);
  const auto local = ParseHostPort("localhost:7400");  // a name resolves to IPv4
  ASSERT_TRUE(local.ok()) << local.status().message();
  EXPECT_EQ(local->address.rfind("127.", 0), 0u) << local->address;
  for (const char* text :
       {"10.1.2.3", "10.1.2.3:", "10.1.2.3:0", "10.1.2.3:65536", "10.1.2.3:x1"}) {
    EXPECT_FALSE(ParseHostPort(text).ok()) << text;
  }
  const auto unknown = ParseHostPort("no-such-host.invalid:1");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("no-such-host.invalid"), std::string::npos);
}

TEST(NetworkOptions, Peers) {
  const auto p = ParsePeers("10.0.0.1,10.0.0.2:7412,127.0.0.1");
  ASSERT_TRUE(p.ok()) << p.status().message();
  ASSERT_EQ(p->size(), 3u);
  EXPECT_EQ((*p)[0], (Endpoint{"10.0.0.1", 0}));  // no port: the ids' default ports
  EXPECT_EQ((*p)[1], (Endpoint{"10.0.0.2", 7412}));
  for (const char* text : {"", ",", "10.0.0.1,", "10.0.0.1,,10.0.0.2", "10.0.0.1:99999"}) {
    EXPECT_FALSE(ParsePeers(text).ok()) << "'" << text << "'";
  }
}

TEST(NetworkOptions, CheckNamesTheFlag) {
  NetworkOptions o;
  EXPECT_TRUE(CheckNetwork(o).ok());
  o.discovery_server = "10.0.0.1";
  ASSERT_FALSE(CheckNetwork(o).ok());
  EXPECT_NE(CheckNetwork(o).message().find("--discovery-server"), std::string::npos);
  o.discovery_server.clear();
  o.peers = {"10.0.0.1,,"};
  EXPECT_NE(CheckNetwork(o).message().find("--peers"), std::string::npos);
}

}  // namespace
}  // namespace airdrop
