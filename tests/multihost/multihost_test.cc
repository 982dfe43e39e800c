// A run spread over three emulated hosts (Linux network namespaces on a
// bridge; UDP only): replay and learner on host 1, one actor on each of
// hosts 2 and 3, each host's share started by deploy/run_node.sh. Once with
// multicast discovery, once with a Fast DDS discovery server on host 1
// (multicast dropped on the hosts' links, so discovery can only come from
// the server), once with unicast peers (likewise), and once with 5 % random
// UDP loss on every host's link (nftables `numgen random`). Each run must
// finish its budget lossless (every actor's stream is accounted, nothing
// dropped) with the normal win rate, and the learner's report.json must
// hold the remote actors' counters, which reached it only over DDS.
//
// Needs root (CAP_NET_ADMIN) for ip netns / nft: skipped with a message
// otherwise. The namespaces, links and rules are removed by the test.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "tests/cluster/cluster_util.h"

namespace airdrop::cluster_test {
namespace {

using std::chrono::seconds;

// Runs a shell command; returns its exit status (0 = success).
int Sh(const std::string& command) {
  const int rc = std::system((command + " >/dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}

// Three namespaces h1..h3 joined by a bridge; addresses 10.231.S.1..3.
class EmulatedHosts {
 public:
  EmulatedHosts() {
    const int tag = static_cast<int>(::getpid() % 10000);
    prefix_ = "airdrop-mh" + std::to_string(tag);
    bridge_ = "admb" + std::to_string(tag);
    subnet_ = "10.231." + std::to_string(::getpid() % 250) + ".";
    Remove();
    ok_ = Sh("ip link add " + bridge_ + " type bridge") == 0 &&
          Sh("ip link set " + bridge_ + " up") == 0;
    for (int h = 1; ok_ && h <= 3; ++h) {
      const std::string ns = Namespace(h),
                        outer = "adm" + std::to_string(tag) + "o" + std::to_string(h),
                        inner = "adm" + std::to_string(tag) + "i" + std::to_string(h);
      ok_ = Sh("ip netns add " + ns) == 0 &&
            Sh("ip link add " + outer + " type veth peer name " + inner) == 0 &&
            Sh("ip link set " + outer + " master " + bridge_) == 0 &&
            Sh("ip link set " + outer + " up") == 0 &&
            Sh("ip link set " + inner + " netns " + ns) == 0 &&
            Sh(In(h) + "ip link set " + inner + " name eth0") == 0 &&
            Sh(In(h) + "ip addr add " + Address(h) + "/24 dev eth0") == 0 &&
            Sh(In(h) + "ip link set eth0 up") == 0 && Sh(In(h) + "ip link set lo up") == 0 &&
            // Multicast discovery crosses the bridge with this route (PLATFORM.md).
            Sh(In(h) + "ip route add 224.0.0.0/4 dev eth0") == 0;
    }
  }
  ~EmulatedHosts() { Remove(); }
  EmulatedHosts(const EmulatedHosts&) = delete;
  EmulatedHosts& operator=(const EmulatedHosts&) = delete;

  bool ok() const { return ok_; }
  std::string Namespace(int h) const { return prefix_ + "-h" + std::to_string(h); }
  std::string Address(int h) const { return subnet_ + std::to_string(h); }
  std::string In(int h) const { return "ip netns exec " + Namespace(h) + " "; }

  // Drops `percent` % of the UDP datagrams leaving each host on its link
  // (not loopback: the replay and the learner on host 1 talk unharmed).
  bool AddLoss(int percent) {
    for (int h = 1; h <= 3; ++h) {
      if (Sh(In(h) + "nft add table inet airdrop_loss") != 0 ||
          Sh(In(h) +
             "nft add chain inet airdrop_loss out '{ type filter hook output priority 0; }'") !=
              0 ||
          Sh(In(h) +
             "nft add rule inet airdrop_loss out oifname eth0 meta l4proto udp numgen random mod "
             "100 '<' " +
             std::to_string(percent) + " counter drop") != 0) {
        return false;
      }
    }
    return true;
  }
  // Drops every multicast datagram leaving each host on its link.
  bool BlockMulticast() {
    for (int h = 1; h <= 3; ++h) {
      if (Sh(In(h) + "nft add table inet airdrop_mcast") != 0 ||
          Sh(In(h) +
             "nft add chain inet airdrop_mcast out '{ type filter hook output priority 0; }'") !=
              0 ||
          Sh(In(h) + "nft add rule inet airdrop_mcast out oifname eth0 ip daddr 224.0.0.0/4 "
                     "counter drop") != 0) {
        return false;
      }
    }
    return true;
  }
  // The packets a rule of `table` dropped on host h (its nft listing).
  std::string Counters(const std::string& table) const {
    std::string all;
    for (int h = 1; h <= 3; ++h) {
      const std::string path = "/tmp/" + prefix_ + "-nft.txt";
      (void)std::system((In(h) + "nft list table inet " + table + " > " + path + " 2>&1").c_str());
      // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "h" + ...
      all.append("h").append(std::to_string(h)).append(": ").append(ReadFile(path));
      std::remove(path.c_str());
    }
    return all;
  }

 private:
  void Remove() {
    for (int h = 1; h <= 3; ++h) {
      (void)Sh("ip netns del " + Namespace(h));  // takes its veth end and rules along
    }
    (void)Sh("ip link del " + bridge_);
  }

  std::string prefix_, bridge_, subnet_;
  bool ok_ = false;
};

// The ip tool's path (posix_spawn does not search PATH).
std::string IpPath() {
  for (const char* path : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
    if (::access(path, X_OK) == 0) return path;
  }
  return "ip";
}

bool HaveNetAdmin() {
  const std::string probe = "airdrop-mh-probe-" + std::to_string(::getpid());
  const bool ok = Sh("ip netns add " + probe) == 0;
  if (ok) (void)Sh("ip netns del " + probe);
  return ok;
}

class MultiHostTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!HaveNetAdmin()) {
      GTEST_SKIP()
          << "needs CAP_NET_ADMIN (root) to make network namespaces (ip netns add failed); "
             "the multi-host runs were not tested";
    }
    if (Sh("command -v nft") != 0) GTEST_SKIP() << "needs nft (Debian package nftables)";
    hosts_ = std::make_unique<EmulatedHosts>();
    ASSERT_TRUE(hosts_->ok()) << "could not make the emulated hosts (ip netns / veth / bridge)";
    CleanSharedMemory();
  }
  void TearDown() override {
    children_.clear();  // stops whatever is still running, before the namespaces go
    hosts_.reset();
    CleanSharedMemory();
    if (HasFailure()) dir_.keep();
  }

  // deploy/run_node.sh in host h's namespace.
  Child& Node(int h, const std::string& name, const std::vector<std::string>& flags) {
    SpawnOptions o;
    o.argv = {IpPath(),
              "netns",
              "exec",
              hosts_->Namespace(h),
              "/bin/bash",
              Paths::SourceDir() + "/deploy/run_node.sh",
              "--no-build",
              "--domain",
              domain_.str(),
              "--run-id",
              "mh" + std::to_string(::getpid()),
              "--transport",
              "udp",
              "--out",
              dir_ / name};
    o.argv.insert(o.argv.end(), flags.begin(), flags.end());
    o.env["AIRDROP_BIN"] = Paths::BinaryDir();
    SkipFigures(&o, dir_ / "no-figures");
    o.stdout_path = dir_ / (name + ".out");
    children_.push_back(std::make_unique<Child>(o));
    return *children_.back();
  }

  // Replay + learner on host 1, actor-0 on host 2, actor-1 on host 3; waits
  // for the learner's node to finish and checks its report.
  void RunAndCheck(const std::vector<std::string>& network, const std::string& what) {
    std::vector<std::string> run = {"--task", "guidance", "--seed", "1"};
    run.insert(run.end(), network.begin(), network.end());
    auto with = [&](std::vector<std::string> extra) {
      extra.insert(extra.end(), run.begin(), run.end());
      return extra;
    };
    const auto start = std::chrono::steady_clock::now();
    Child& learner = Node(1, "h1-learner", with({"--role", "learner"}));
    Child& replay = Node(1, "h1-replay", with({"--role", "replay"}));
    Child& actors2 =
        Node(2, "h2-actors", with({"--role", "actors", "--actors", "1", "--first-index", "0"}));
    Child& actors3 =
        Node(3, "h3-actors", with({"--role", "actors", "--actors", "1", "--first-index", "1"}));
    const auto code = learner.Wait(seconds(540));
    const double took =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::string logs = learner.Output() + "\n" + learner.Errors() + "\n";
    ASSERT_TRUE(code.has_value()) << what << ": the learner's node did not finish in 540 s\n"
                                  << logs;
    ASSERT_EQ(*code, 0) << what << ": the learner's node failed\n" << logs;
    for (Child* node : {&replay, &actors2, &actors3}) {
      const auto c = node->Wait(seconds(60));
      EXPECT_EQ(c, std::optional<int>(0))
          << what << ": " << node->argv().back() << " did not stop cleanly\n"
          << node->Output();
    }
    const std::string report_path = dir_ / "h1-learner/report.json";
    ASSERT_TRUE(FileExists(report_path)) << what << ": no report.json\n" << logs;
    const auto report = ReadJson(report_path);
    std::printf(
        "[multihost] %s: %.1f s, win rate %.3f, transitions sent %.0f received %.0f dropped %.0f\n",
        what.c_str(), took, Number(report, "eval.win_rate"), Number(report, "transitions.sent"),
        Number(report, "transitions.received"), Number(report, "transitions.dropped"));
    EXPECT_EQ(Number(report, "episodes"), Number(report, "config.schedule.episodes")) << what;
    // Both remote actors' exit summaries reached the learner's host over DDS.
    EXPECT_EQ(Number(report, "actors"), 2) << what << ": the remote actors' summaries are missing";
    EXPECT_GT(Number(report, "transitions.sent"), 0) << what;
    EXPECT_EQ(Number(report, "transitions.dropped"), 0) << what;
    EXPECT_EQ(Number(report, "transitions.received"), Number(report, "transitions.sent")) << what;
    const auto* accounted = Find(report, "transitions_accounted");
    EXPECT_TRUE(accounted != nullptr && accounted->bool_value()) << what;
    EXPECT_GE(Number(report, "eval.win_rate"), 0.95) << what << ": guidance trains to ~98.6 %";
  }

  std::unique_ptr<EmulatedHosts> hosts_;
  DomainLease domain_;
  TempDir dir_{"multihost"};
  std::vector<std::unique_ptr<Child>> children_;
};

TEST_F(MultiHostTest, MulticastDiscovery) { RunAndCheck({}, "multicast"); }

TEST_F(MultiHostTest, DiscoveryServerWithoutMulticast) {
  ASSERT_TRUE(hosts_->BlockMulticast());
  const std::string server = hosts_->Address(1) + ":11811";
  Node(1, "h1-discovery", {"--role", "discovery", "--discovery-server", server});
  RunAndCheck({"--discovery-server", server}, "discovery server");
}

TEST_F(MultiHostTest, UnicastPeersWithoutMulticast) {
  ASSERT_TRUE(hosts_->BlockMulticast());
  RunAndCheck({"--peers", hosts_->Address(1) + "," + hosts_->Address(2) + "," + hosts_->Address(3)},
              "unicast peers");
}

TEST_F(MultiHostTest, FivePercentUdpLoss) {
  ASSERT_TRUE(hosts_->AddLoss(5));
  RunAndCheck({}, "5 % UDP loss");
  // The rule dropped packets on every host.
  const std::string counters = hosts_->Counters("airdrop_loss");
  EXPECT_EQ(counters.find("counter packets 0 "), std::string::npos) << counters;
}

}  // namespace
}  // namespace airdrop::cluster_test
