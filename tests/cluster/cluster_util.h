// Helpers for the multi-process cluster tests (tests/cluster/cluster_test.cc):
//  - DomainLease: a DDS domain id used by no other test (or anything else
//    visible on this host) for as long as the lease lives;
//  - TempDir: a fresh folder per test, removed when the test passed;
//  - Child: a spawned process in its own process group, output captured to
//    files, and always stopped (SIGTERM, then SIGKILL, to the whole group) when
//    the object dies, so no assertion failure leaves a process behind;
//  - RunLocal: deploy/run_local.sh's command line for this build;
//  - small readers: files, report.json (as a google.protobuf.Struct), the
//    processes' exit summaries, /proc and /dev/shm listings.
// Test code only; not thread-safe.
#pragma once

#include <google/protobuf/struct.pb.h>
#include <sys/types.h>

#include <chrono>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/proto/model.pb.h"

namespace airdrop::cluster_test {

// Paths baked in by tests/cluster/CMakeLists.txt.
struct Paths {
  static std::string Actor() { return AIRDROP_ACTOR_PATH; }
  static std::string Replay() { return AIRDROP_REPLAY_PATH; }
  static std::string Learner() { return AIRDROP_LEARNER_PATH; }
  static std::string Eval() { return AIRDROP_EVAL_PATH; }
  static std::string Spy() { return AIRDROP_SPY_PATH; }
  static std::string SourceDir() { return AIRDROP_SOURCE_DIR; }
  static std::string BinaryDir() { return AIRDROP_BINARY_DIR; }
  static std::string RunLocal() { return SourceDir() + "/deploy/run_local.sh"; }
  static std::string QosFile() { return SourceDir() + "/deploy/qos/airdrop_qos.xml"; }
};

// A DDS domain id reserved for this test. Ids come from 1..99 and 200..232
// (tests/dds uses 100..199; 0 and 7 are what people type by hand), starting
// at a point derived from the process id. An id is taken only if an flock on
// /tmp/airdrop-cluster-test-domains/<id>.lock succeeds (so two cluster tests
// never share one) and no UDP socket on this host is bound to the domain's
// discovery multicast port 7400 + 250 * id (so no live participant of
// somebody else's is on it). Throws std::runtime_error when none is free.
class DomainLease {
 public:
  explicit DomainLease(int salt = 0);
  ~DomainLease();
  DomainLease(const DomainLease&) = delete;
  DomainLease& operator=(const DomainLease&) = delete;
  int id() const { return id_; }
  std::string str() const { return std::to_string(id_); }

 private:
  int id_ = -1;
  int fd_ = -1;
};

// mkdtemp("/tmp/airdrop-cluster-<name>-XXXXXX"). Removed by the destructor
// unless keep() was called (the tests keep it when they failed, and print it).
class TempDir {
 public:
  explicit TempDir(const std::string& name);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& child) const { return path_ + "/" + child; }
  void keep() { keep_ = true; }

 private:
  std::string path_;
  bool keep_ = false;
};

struct SpawnOptions {
  std::vector<std::string> argv;           // argv[0] is the executable path
  std::map<std::string, std::string> env;  // added to (or replacing in) this environment
  std::string stdout_path;                 // required
  std::string stderr_path;                 // empty: same file as stdout
};

// A child process leading its own process group (so its own children, e.g.
// run_local.sh's cluster, can be stopped with it).
class Child {
 public:
  explicit Child(const SpawnOptions& options);
  ~Child();  // Stop(3 s) if anything of the group may still run.
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  // Waits up to `timeout` for the child to exit. Returns its exit code
  // (128 + signal when killed), or nullopt if it is still running.
  std::optional<int> Wait(std::chrono::milliseconds timeout);
  bool Running();
  // Signals the child alone / its whole process group.
  void Signal(int signal_number);
  void SignalGroup(int signal_number);
  // SIGTERM to the group, up to `grace` for the child to exit, then SIGKILL
  // to the group. Returns the child's exit code.
  int Stop(std::chrono::milliseconds grace);
  std::string Output() const;  // the stdout file's contents so far
  std::string Errors() const;  // the stderr file's (= stdout's if shared)
  const std::vector<std::string>& argv() const { return options_.argv; }

 private:
  SpawnOptions options_;
  pid_t pid_ = -1;
  std::optional<int> exit_code_;
};

// Runs to completion (or kills after `timeout`, returning nullopt).
struct RunResult {
  std::optional<int> exit_code;
  std::string output;  // stdout
  std::string errors;  // stderr
  double seconds = 0;
};
RunResult RunToCompletion(const SpawnOptions& options, std::chrono::milliseconds timeout);

std::string ReadFile(const std::string& path);
bool FileExists(const std::string& path);
std::size_t FileSize(const std::string& path);
// Polls until `path` contains `needle` or `timeout` passes.
bool WaitForFileContaining(const std::string& path, const std::string& needle,
                           std::chrono::milliseconds timeout);

// A JSON file as a Struct; throws std::runtime_error naming the file if it
// is missing or not JSON.
google::protobuf::Struct ReadJson(const std::string& path);
// The value at a dotted key path ("transitions.sent"), or nullptr.
const google::protobuf::Value* Find(const google::protobuf::Struct& s, const std::string& dotted);
// Number at `dotted`; NaN if absent or not a number.
double Number(const google::protobuf::Struct& s, const std::string& dotted);

// A process's exit summary (DIR/<process>.json) through the project's reader;
// throws std::runtime_error if it cannot be read.
model::ProcessSummary ReadSummary(const std::string& path);

// Live (non-zombie) processes other than this one whose command line
// contains `needle`, as "pid: cmdline" strings.
std::vector<std::string> ProcessesMentioning(const std::string& needle);

// Names in /dev/shm.
std::set<std::string> ShmEntries();
// Whether any live process maps /dev/shm/<name> (scans /proc/*/maps).
bool ShmMappedByAnyProcess(const std::string& name);

// Puts a `gnuplot` that does nothing first in o->env's PATH (made in
// `shim_dir` once): run_local.sh's and run_node.sh's figures take seconds on
// a loaded machine and are not what the tests check.
void SkipFigures(SpawnOptions* o, const std::string& shim_dir);

// Whether run_local.sh draws its figures (gnuplot: seconds per run on a
// loaded machine, and not what most tests check).
enum class Figures { kDrawn, kSkipped };

// deploy/run_local.sh --no-build ARGS with AIRDROP_BIN = this build; its
// stdout and stderr go to DIR/TAG.out and DIR/TAG.err. kSkipped puts a
// `gnuplot` that does nothing first in PATH (SkipFigures, in DIR/no-figures).
SpawnOptions RunLocal(const std::vector<std::string>& args, const TempDir& dir,
                      const std::string& tag, Figures figures);

// `fastdds shm clean`, quiet; a missing tool is fine.
void CleanSharedMemory();

}  // namespace airdrop::cluster_test
