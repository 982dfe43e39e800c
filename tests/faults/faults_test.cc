// Fault-tolerance integration tests (CTest label "faults"): "a run survives
// the loss of any process and resumes after a crash". Every test drives
// `deploy/run_local.sh --no-build` (AIRDROP_BIN = this build) on a guidance
// cluster of replay + learner + 2 actors, injects one fault into the real
// processes, and asserts the recovery. Against the code before this issue
// each of them fails: run_local.sh exited 1 on the first dead process (no
// report.json), peers waited forever for a frozen one, nothing resumed.
//
//  1. ActorKilledMidRunIsRestarted: SIGKILL of actor-1 half-way. run_local.sh
//     restarts it once (new incarnation) and exits 0; report.json: the full
//     episode budget, MC win rate >= 95 %, restarts {actor-1: 1, others 0},
//     one killed incarnation among 3, transitions accounted.
//  2. ReplayKilledMidRunResumes: SIGKILL of the replay half-way (after its
//     first checkpoint). Exit 0, win rate >= 95 %, restarts.replay == 1,
//     replay_resumes >= 1, budget done, learner updates >= 80 % of one per
//     K env steps, transitions accounted (drops only with a named reason).
//  3. LearnerKilledResumesFromCheckpoint: SIGKILL of the learner half-way
//     (after DIR/checkpoint.pb exists). Exit 0, restarts.learner == 1,
//     resumes == 1, metrics.csv has each episode 0..M-1 exactly once, win
//     rate >= 95 %, transitions accounted.
//  4. LearnerFrozenActorsPause: SIGSTOP of the learner for 25 s, then
//     SIGCONT. Both actors log "waiting for learner" within 3 s of the SIGSTOP
//     (spdlog timestamp) and barely use the CPU meanwhile (they pause), then
//     "learner is back" (each of them); the run finishes with exit 0, win
//     rate >= 95 %, no restarts, no resume, and no process had to be stopped
//     by run_local.sh at the end (1-5 check that too).
//  5. ReplayFrozenActorsPause: the same with the replay ("waiting for
//     replay"); transitions accounted.
//  6. ResumeAfterKillingEverything: SIGKILL of the whole process group
//     (run_local.sh and every process) at >= 65 % of the budget, after a
//     checkpoint; `run_local.sh --resume DIR` exits 0, resumes >= 1, the
//     budget is met, metrics.csv holds each index once (M rows), the resumed
//     learner starts from the checkpoint, and the resumed part takes less
//     wall time than a full unfaulted run measured in the same test.
//  7. CorruptCheckpointFallsBackToPrevious: a run killed as in 6, copied
//     twice; in one copy checkpoint.pb is truncated to half, in the other one
//     byte in its middle is flipped. Each `--resume` logs a clear error naming
//     checkpoint.pb ("truncated" / "checksum"), uses checkpoint.pb.prev, and
//     finishes with exit 0 and each metrics index once.
//  8. DiskFullLeavesNoBrokenCheckpoint (root only: it mounts a tmpfs): --out
//     on a tmpfs filled up after the first checkpoints. run_local.sh exits
//     non-zero, a log names a file of the run and "No space left on device",
//     every checkpoint / policy file left is complete (envelope and CRC-32C
//     check, airdrop-eval loads the policy), no empty file (e.g. a summary)
//     and no temporary is left, and after freeing space `--resume` finishes
//     with exit 0.
//  9. NoStaleSharedMemoryAfterKills: an actor and the replay are SIGKILLed in
//     a run that then finishes with exit 0; afterwards /dev/shm holds no
//     fastrtps file that no live process uses (none the run's processes used,
//     none of its domain's ports, and a planted stale segment is gone), while
//     a planted segment that a live process maps is left alone.
//
// Each test has its own DDS domain (DomainLease) and temporary folder (kept
// and printed when it fails); every process is stopped on every exit path
// (Child kills its process group); a frozen process is always SIGCONTed; the
// tmpfs is always unmounted.
#include <dirent.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/proto/model.pb.h"
#include "common/runtime/checkpoint_file.h"
#include "tests/cluster/cluster_util.h"

namespace airdrop::cluster_test {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;
using Clock = std::chrono::steady_clock;
using SysClock = std::chrono::system_clock;

// Guidance episode budget of these tests (the task default is 6000). The
// default configuration reaches 98.7 % on the 1000-episode MC test with 6000
// episodes; with 3000 it still tests well above 95 % (keep_best_policy), so
// kMinWinRate leaves a margin of about 3.7 points for the faults' effect
// (lost transitions, a re-explored stretch of the budget) and seed noise
// (the 95 % Wilson interval at 98.7 % is [97.8, 99.2]).
constexpr int kEpisodes = 3000;
constexpr double kMinWinRate = 0.95;
// One learner update per K = 64 env steps (guidance's replay.learn_every).
constexpr double kDefaultLearnEvery = 64;
// Budget of the tests that do not assert the win rate (6-9).
constexpr int kShortEpisodes = 1500;

// ---------------------------------------------------------------------------
// Helpers

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

bool Contains(const std::string& s, const std::string& needle) {
  return s.find(needle) != std::string::npos;
}

// The last `lines` lines of every file in DIR/logs (and DIR), for failure
// messages.
std::string LogTails(const std::string& dir, int lines = 10) {
  std::ostringstream o;
  std::error_code ec;
  for (const std::string& sub : {dir + "/logs", dir}) {
    for (const auto& entry : std::filesystem::directory_iterator(sub, ec)) {
      if (!entry.is_regular_file()) continue;
      const std::string name = entry.path().filename().string();
      if (name.ends_with(".csv") || name.ends_with(".pb") || name.ends_with(".prev") ||
          name == "filler") {
        continue;
      }
      std::vector<std::string> all = Lines(ReadFile(entry.path().string()));
      o << "---- " << entry.path().string() << "\n";
      for (size_t i = all.size() > static_cast<size_t>(lines) ? all.size() - lines : 0;
           i < all.size(); ++i) {
        o << all[i] << "\n";
      }
    }
  }
  return o.str();
}

// Pids of the live processes of the run in `out` (their command line holds
// "--out OUT ") whose executable is `exe` (argv[0] ends with "/exe") and
// whose command line also holds `also`. run_local.sh itself (argv[0] bash)
// and the learner's `tee` never match.
std::vector<pid_t> RunProcesses(const std::string& out, const std::string& exe,
                                const std::string& also = "") {
  std::vector<pid_t> pids;
  for (const std::string& entry : ProcessesMentioning("--out " + out + " ")) {
    const size_t colon = entry.find(": ");
    if (colon == std::string::npos) continue;
    const std::string cmdline = entry.substr(colon + 2);
    const std::string argv0 = cmdline.substr(0, cmdline.find(' '));
    if (!argv0.ends_with("/" + exe)) continue;
    if (!also.empty() && !Contains(cmdline, also)) continue;
    pids.push_back(static_cast<pid_t>(std::stol(entry.substr(0, colon))));
  }
  return pids;
}

// Every live process whose command line mentions `out`, one per line.
std::string Listing(const std::vector<std::string>& processes) {
  std::string text;
  for (const std::string& p : processes) text += "  " + p + "\n";
  return text;
}

bool WaitUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout,
               std::chrono::milliseconds poll = milliseconds(100)) {
  const auto deadline = Clock::now() + timeout;
  while (true) {
    if (done()) return true;
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(poll);
  }
}

// The episode count of the last learner progress line ("[train] episodes
// N/M ..." or "[done] episodes N/M ...") in `text`; -1 if none.
long LastProgress(const std::string& text) {
  long last = -1;
  for (const std::string& line : Lines(text)) {
    for (const char* tag : {"[train] episodes ", "[done] episodes "}) {
      const size_t at = line.find(tag);
      if (at == std::string::npos) continue;
      long n = -1;
      if (std::sscanf(line.c_str() + at + std::strlen(tag), "%ld/", &n) == 1) last = n;
    }
  }
  return last;
}

// The episode count of the first progress line in `text`; -1 if none.
long FirstProgress(const std::string& text) {
  for (const std::string& line : Lines(text)) {
    for (const char* tag : {"[train] episodes ", "[done] episodes "}) {
      const size_t at = line.find(tag);
      long n = -1;
      if (at != std::string::npos &&
          std::sscanf(line.c_str() + at + std::strlen(tag), "%ld/", &n) == 1) {
        return n;
      }
    }
  }
  return -1;
}

std::string LearnerLog(const std::string& out) { return out + "/logs/learner.log"; }

// Waits until the run's learner reports at least `episodes` episodes and
// `also()` holds. False if run_local.sh ended first or `timeout` passed.
bool WaitForProgress(
    Child& run, const std::string& out, long episodes, std::chrono::seconds timeout,
    const std::function<bool()>& also = [] { return true; }) {
  bool ended = false;
  const bool reached = WaitUntil(
      [&] {
        if (!run.Running()) {
          ended = true;
          return true;
        }
        return LastProgress(ReadFile(LearnerLog(out))) >= episodes && also();
      },
      timeout, milliseconds(50));
  return reached && !ended;
}

// metrics.csv must hold one row per training episode, column `episode` =
// 0..M-1, each exactly once. Returns what is wrong, or "".
std::string MetricsProblems(const std::string& path, int budget) {
  if (!FileExists(path)) return path + " does not exist";
  const std::vector<std::string> lines = Lines(ReadFile(path));
  if (lines.empty() || !lines[0].starts_with("episode,")) {
    return path + ": no header starting with \"episode,\"";
  }
  std::map<long, int> seen;
  std::string problems;
  for (size_t i = 1; i < lines.size(); ++i) {
    char* end = nullptr;
    const long episode = std::strtol(lines[i].c_str(), &end, 10);
    if (end == lines[i].c_str() || *end != ',') {
      problems += "row " + std::to_string(i) + " is malformed: \"" + lines[i] + "\"\n";
      continue;
    }
    ++seen[episode];
  }
  int duplicates = 0, missing = 0, outside = 0;
  std::string examples;
  for (const auto& [episode, count] : seen) {
    if (episode < 0 || episode >= budget) {
      ++outside;
      if (outside <= 3) examples += " outside: " + std::to_string(episode) + ";";
    } else if (count > 1) {
      ++duplicates;
      if (duplicates <= 3) {
        examples += " episode " + std::to_string(episode) + " x" + std::to_string(count) + ";";
      }
    }
  }
  for (long e = 0; e < budget; ++e) {
    if (!seen.count(e)) {
      ++missing;
      if (missing <= 3) examples += " missing " + std::to_string(e) + ";";
    }
  }
  if (lines.size() - 1 != static_cast<size_t>(budget) || duplicates || missing || outside) {
    problems += path + ": " + std::to_string(lines.size() - 1) + " rows for a budget of " +
                std::to_string(budget) + ", " + std::to_string(duplicates) + " duplicated, " +
                std::to_string(missing) + " missing, " + std::to_string(outside) +
                " out of range:" + examples;
  }
  return problems;
}

std::string Text(const google::protobuf::Struct& s, const std::string& dotted) {
  const google::protobuf::Value* v = Find(s, dotted);
  if (v == nullptr) return "(absent)";
  std::string json;
  if (v->has_number_value()) {
    char number[32];
    std::snprintf(number, sizeof(number), "%.6g", v->number_value());
    return number;
  }
  if (v->has_bool_value()) return v->bool_value() ? "true" : "false";
  if (v->has_string_value()) return v->string_value();
  if (v->has_struct_value()) {
    for (const auto& [key, value] : v->struct_value().fields()) {
      json += (json.empty() ? "" : ", ") + key + "=" + Text(v->struct_value(), key);
    }
    return "{" + json + "}";
  }
  return "(?)";
}

// The report's main fault-tolerance fields, for messages.
std::string Describe(const google::protobuf::Struct& r) {
  std::string o;
  for (const char* key : {"episodes", "env_steps", "learner_updates", "eval.win_rate", "restarts",
                          "resumes", "replay_resumes", "transitions", "transitions_accounted",
                          "dropped_by_reason", "transitions_unaccounted", "actor_incarnations",
                          "killed_actor_incarnations", "wall_seconds"}) {
    o += std::string("  ") + key + ": " + Text(r, key) + "\n";
  }
  return o;
}

// sent == received + dropped, transitions_accounted, and every dropped
// transition has a reason.
void ExpectAccounted(const google::protobuf::Struct& report, const std::string& context) {
  const double sent = Number(report, "transitions.sent");
  const double received = Number(report, "transitions.received");
  const double dropped = Number(report, "transitions.dropped");
  EXPECT_GT(sent, 0) << context;
  EXPECT_EQ(sent, received + dropped) << context;
  const google::protobuf::Value* accounted = Find(report, "transitions_accounted");
  ASSERT_NE(accounted, nullptr) << "no transitions_accounted\n" << context;
  EXPECT_TRUE(accounted->has_bool_value() && accounted->bool_value()) << context;
  double by_reason = 0;
  if (const google::protobuf::Value* reasons = Find(report, "dropped_by_reason");
      reasons != nullptr && reasons->has_struct_value()) {
    for (const auto& [reason, count] : reasons->struct_value().fields()) {
      by_reason += count.number_value();
    }
  }
  EXPECT_EQ(by_reason, dropped) << "dropped transitions without a reason\n" << context;
}

void ExpectRestarts(const google::protobuf::Struct& report,
                    const std::map<std::string, int>& expected, const std::string& context) {
  for (const auto& [name, count] : expected) {
    EXPECT_EQ(Number(report, "restarts." + name), count) << "restarts." << name << "\n" << context;
  }
}

// The time of an spdlog line with the default pattern
// "[YYYY-MM-DD HH:MM:SS.mmm] ...", local time.
std::optional<SysClock::time_point> SpdlogTime(const std::string& line) {
  int year, month, day, hour, minute, second, millis;
  if (std::sscanf(line.c_str(), "[%d-%d-%d %d:%d:%d.%d]", &year, &month, &day, &hour, &minute,
                  &second, &millis) != 7) {
    return std::nullopt;
  }
  std::tm tm{};
  tm.tm_year = year - 1900;
  tm.tm_mon = month - 1;
  tm.tm_mday = day;
  tm.tm_hour = hour;
  tm.tm_min = minute;
  tm.tm_sec = second;
  tm.tm_isdst = -1;
  const std::time_t t = std::mktime(&tm);
  if (t == static_cast<std::time_t>(-1)) return std::nullopt;
  return SysClock::from_time_t(t) + milliseconds(millis);
}

// Seconds from `since` to the first line of `path` containing `needle`
// stamped at or after `since`; nullopt if there is none.
std::optional<double> FirstLineAfter(const std::string& path, const std::string& needle,
                                     SysClock::time_point since) {
  for (const std::string& line : Lines(ReadFile(path))) {
    if (!Contains(line, needle)) continue;
    const auto t = SpdlogTime(line);
    // spdlog's stamp has millisecond resolution: allow one.
    if (t && *t >= since - milliseconds(1)) {
      return std::chrono::duration<double>(*t - since).count();
    }
  }
  return std::nullopt;
}

// CPU time (user + system) of a process so far, in seconds; -1 if gone.
double CpuSeconds(pid_t pid) {
  const std::string stat = ReadFile("/proc/" + std::to_string(pid) + "/stat");
  const size_t paren = stat.rfind(')');
  if (paren == std::string::npos) return -1;
  std::istringstream fields(stat.substr(paren + 2));
  std::string field;
  unsigned long long utime = 0, stime = 0;
  // Fields after the command: state (3) ... utime (14), stime (15).
  for (int i = 3; i <= 15 && fields >> field; ++i) {
    if (i == 14) utime = std::stoull(field);
    if (i == 15) stime = std::stoull(field);
  }
  return static_cast<double>(utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

// The /dev/shm names a process maps or holds open.
std::set<std::string> ShmUsedBy(const std::string& pid) {
  std::set<std::string> names;
  const std::string prefix = "/dev/shm/";
  for (const std::string& line : Lines(ReadFile("/proc/" + pid + "/maps"))) {
    const size_t at = line.find(prefix);
    if (at == std::string::npos) continue;
    const std::string rest = line.substr(at + prefix.size());
    names.insert(rest.substr(0, rest.find(' ')));
  }
  const std::string fd_dir = "/proc/" + pid + "/fd";
  if (DIR* d = ::opendir(fd_dir.c_str())) {
    while (dirent* e = ::readdir(d)) {
      char target[4096];
      const std::string link = fd_dir + "/" + e->d_name;
      const ssize_t n = ::readlink(link.c_str(), target, sizeof(target) - 1);
      if (n <= 0) continue;
      const std::string t(target, static_cast<size_t>(n));
      if (t.starts_with(prefix)) {
        names.insert(t.substr(prefix.size(), t.find(' ', prefix.size()) - prefix.size()));
      }
    }
    ::closedir(d);
  }
  return names;
}

// The /dev/shm names any live process maps or holds open.
std::set<std::string> ShmInUse() {
  std::set<std::string> names;
  if (DIR* proc = ::opendir("/proc")) {
    while (dirent* e = ::readdir(proc)) {
      const std::string pid = e->d_name;
      if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
      for (const std::string& n : ShmUsedBy(pid)) names.insert(n);
    }
    ::closedir(proc);
  }
  return names;
}

// Whether a /dev/shm entry is a shared-memory port of `domain`
// (fastrtps_port<N>, its _el lock, sem.fastrtps_port<N>_mutex with N in
// 7400 + 250 * domain + [0, 250)).
bool IsPortOfDomain(const std::string& name, int domain) {
  const size_t at = name.find("fastrtps_port");
  if (at == std::string::npos) return false;
  const int port = std::atoi(name.c_str() + at + 13);
  return port >= 7400 + 250 * domain && port < 7400 + 250 * (domain + 1);
}

// Checks a checkpoint file's envelope (common/proto/model.proto
// CheckpointFile): parses, magic, a version, a payload whose CRC-32C matches.
// Returns what is wrong, or "".
std::string CheckpointProblems(const std::string& path) {
  const std::string bytes = ReadFile(path);
  if (bytes.empty()) return path + " is empty";
  model::CheckpointFile envelope;
  if (!envelope.ParseFromString(bytes)) {
    return path + " does not parse (" + std::to_string(bytes.size()) + " bytes)";
  }
  if (envelope.magic() != kCheckpointMagic) return path + " has a wrong magic";
  if (envelope.format_version() == 0) return path + " has no format version";
  if (!envelope.has_payload() || envelope.payload().empty()) return path + " has no payload";
  if (Crc32c(envelope.payload()) != envelope.payload_crc32c()) {
    return path + ": payload checksum mismatch";
  }
  return "";
}

// Copies `from` into a new folder `to` (a run folder "after a reboot").
void CopyTree(const std::string& from, const std::string& to) {
  std::filesystem::copy(from, to, std::filesystem::copy_options::recursive);
}

// SIGCONTs a frozen process whatever happens to the test.
struct ContinueOnExit {
  pid_t pid;
  ~ContinueOnExit() {
    if (pid > 0) ::kill(pid, SIGCONT);
  }
};

// A file in /dev/shm made by the test, optionally mapped (in use) for as
// long as the object lives; removed by the destructor.
struct PlantedShm {
  std::string path;
  int fd = -1;
  void* map = nullptr;
  PlantedShm(std::string p, bool mapped) : path(std::move(p)) {
    fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    if (fd < 0 || ::ftruncate(fd, 4096) != 0) return;
    if (mapped) {
      map = ::mmap(nullptr, 4096, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
      if (map == MAP_FAILED) map = nullptr;
    } else {
      ::close(fd);
      fd = -1;
    }
  }
  bool ok() const { return FileExists(path); }
  ~PlantedShm() {
    if (map != nullptr) ::munmap(map, 4096);
    if (fd >= 0) ::close(fd);
    ::unlink(path.c_str());
  }
  PlantedShm(const PlantedShm&) = delete;
  PlantedShm& operator=(const PlantedShm&) = delete;
};

// At the end of a run every process stops by itself on the learner's stop;
// run_local.sh having to stop stragglers means one was lost (e.g. deaf).
void ExpectNoForcedStop(const std::string& run_local_errors) {
  EXPECT_FALSE(Contains(run_local_errors, "did not stop within"))
      << "run_local.sh had to stop processes that ignored the end of the run:\n"
      << run_local_errors;
}

// ---------------------------------------------------------------------------
// Fixture

class FaultsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info->name();
    std::replace(name.begin(), name.end(), '/', '_');
    dir_ = std::make_unique<TempDir>("faults-" + name);
  }

  void TearDown() override {
    if (!mount_point_.empty()) {
      if (::umount2(mount_point_.c_str(), 0) != 0) ::umount2(mount_point_.c_str(), MNT_DETACH);
      mount_point_.clear();
    }
    if (HasFailure()) dir_->keep();
    CleanSharedMemory();
  }

  std::string Path(const std::string& child) const { return *dir_ / child; }

  // run_local.sh into this test's folder, without figures (cluster_util.h
  // RunLocal).
  SpawnOptions RunLocal(const std::vector<std::string>& args, const std::string& tag) const {
    return cluster_test::RunLocal(args, *dir_, tag, Figures::kSkipped);
  }

  // A guidance run with 2 actors on `domain` into `out`, plus `sets`
  // (each "FIELD=VALUE") and `extra` flags.
  static std::vector<std::string> Guidance(const DomainLease& domain, const std::string& out,
                                           int episodes, const std::vector<std::string>& sets,
                                           const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = {
        "--task",   "guidance",   "--actors", "2", "--episodes", std::to_string(episodes),
        "--domain", domain.str(), "--out",    out};
    for (const std::string& s : sets) args.insert(args.end(), {"--set", s});
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }

  // Waits for run_local.sh, asserting nothing; prints the time. Gives up
  // (nullopt, with wait_problem_ saying why) after `timeout`, or once the
  // learner's progress line has not moved for `stall` (a hung cluster).
  std::optional<int> Finish(Child& run, const std::string& out, const std::string& what,
                            std::chrono::seconds timeout = seconds(240),
                            std::chrono::seconds stall = seconds(90)) {
    const auto start = Clock::now();
    long last = LastProgress(ReadFile(LearnerLog(out)));
    auto moved = Clock::now();
    std::optional<int> code;
    wait_problem_.clear();
    while (!(code = run.Wait(milliseconds(500)))) {
      const long now = LastProgress(ReadFile(LearnerLog(out)));
      if (now != last) {
        last = now;
        moved = Clock::now();
      }
      if (Clock::now() - moved > stall) {
        wait_problem_ = "the run is stalled: the learner's progress has stayed at episode " +
                        std::to_string(last) + " for " + std::to_string(stall.count()) + " s";
        break;
      }
      if (Clock::now() - start > timeout) {
        wait_problem_ =
            "run_local.sh still running " + std::to_string(timeout.count()) + " s after the fault";
        break;
      }
    }
    std::printf(
        "[faults] %s: %s %.1f s later\n", what.c_str(),
        code ? ("run_local.sh exited " + std::to_string(*code)).c_str() : wait_problem_.c_str(),
        std::chrono::duration<double>(Clock::now() - start).count());
    return code;
  }

  // `run_local.sh --no-build --resume OUT --domain D` to its end (Finish).
  RunResult Resume(const std::string& out, const DomainLease& domain, const std::string& tag) {
    RunResult r;
    const auto start = Clock::now();
    {
      Child run(RunLocal({"--resume", out, "--domain", domain.str()}, tag));
      r.exit_code = Finish(run, out, tag);
      if (!r.exit_code) run.Stop(seconds(3));
      r.output = run.Output();
      r.errors = run.Errors();
    }
    r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return r;
  }

  // Kills the whole process group of a run (run_local.sh and everything it
  // started, as a power cut would) and waits until nothing of it is left.
  ::testing::AssertionResult KillEverything(Child& run, const std::string& out) {
    run.SignalGroup(SIGKILL);
    if (!run.Wait(seconds(10))) {
      return ::testing::AssertionFailure() << "run_local.sh survived SIGKILL";
    }
    if (!WaitUntil([&] { return ProcessesMentioning(out).empty(); }, seconds(10))) {
      return ::testing::AssertionFailure() << "processes of the run survived the group SIGKILL:\n"
                                           << Listing(ProcessesMentioning(out));
    }
    return ::testing::AssertionSuccess();
  }

  // Test 4 and 5: freezes the run's `exe` (role `role`) for 25 s.
  void FreezePeer(const std::string& exe, const std::string& role);

  std::unique_ptr<TempDir> dir_;
  std::string mount_point_;   // unmounted by TearDown
  std::string wait_problem_;  // why Finish gave up
};

// ---------------------------------------------------------------------------
// 1. An actor killed half-way is restarted as a new incarnation.

TEST_F(FaultsTest, ActorKilledMidRunIsRestarted) {
  DomainLease domain;
  const std::string out = Path("run");
  const auto start = Clock::now();
  Child run(RunLocal(Guidance(domain, out, kEpisodes, {}), "run_local"));
  ASSERT_TRUE(WaitForProgress(run, out, kEpisodes / 2, seconds(180)))
      << "the run never got half-way\n"
      << run.Output() << run.Errors() << LogTails(out);
  const std::vector<pid_t> victims = RunProcesses(out, "airdrop-actor", "--index 1 ");
  ASSERT_EQ(victims.size(), 1u) << Listing(ProcessesMentioning(out));
  const long at = LastProgress(ReadFile(LearnerLog(out)));
  ASSERT_EQ(::kill(victims[0], SIGKILL), 0);
  std::printf("[faults] killed actor-1 (pid %d) at episode %ld, %.1f s into the run\n", victims[0],
              at, std::chrono::duration<double>(Clock::now() - start).count());

  const auto code = Finish(run, out, "actor killed");
  ASSERT_TRUE(code.has_value()) << wait_problem_ << "\n" << LogTails(out);
  ASSERT_EQ(*code, 0) << run.Output() << run.Errors() << LogTails(out);
  EXPECT_TRUE(Contains(run.Errors(), "actor-1 exited with code 137")) << run.Errors();
  ASSERT_TRUE(FileExists(out + "/report.json")) << run.Output();
  const google::protobuf::Struct report = ReadJson(out + "/report.json");
  const std::string context = Describe(report) + LogTails(out);
  EXPECT_EQ(Number(report, "episodes"), kEpisodes) << context;
  EXPECT_GE(Number(report, "eval.win_rate"), kMinWinRate) << context;
  ExpectRestarts(report, {{"actor-1", 1}, {"actor-0", 0}, {"replay", 0}, {"learner", 0}}, context);
  ExpectAccounted(report, context);
  ExpectNoForcedStop(run.Errors());
  // The killed incarnation wrote no summary; the replay saw its stream.
  EXPECT_EQ(Number(report, "killed_actor_incarnations"), 1) << context;
  EXPECT_EQ(Number(report, "actor_incarnations"), 3) << context;
  int summaries_1 = 0, summaries_0 = 0;
  for (const auto& entry : std::filesystem::directory_iterator(out)) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with("actor-1.") && name.ends_with(".json")) ++summaries_1;
    if (name.starts_with("actor-0.") && name.ends_with(".json")) ++summaries_0;
  }
  EXPECT_EQ(summaries_1, 1) << "expected one summary of actor-1 (its second incarnation)";
  EXPECT_EQ(summaries_0, 1);
  std::printf("[faults] actor killed: win rate %.3f, whole run %.1f s\n",
              Number(report, "eval.win_rate"),
              std::chrono::duration<double>(Clock::now() - start).count());
}

// ---------------------------------------------------------------------------
// 2. The replay killed half-way resumes from its checkpoint.

TEST_F(FaultsTest, ReplayKilledMidRunResumes) {
  DomainLease domain;
  const std::string out = Path("run");
  const auto start = Clock::now();
  // A replay checkpoint every 3 s: one surely exists half-way.
  Child run(
      RunLocal(Guidance(domain, out, kEpisodes, {"schedule.checkpoint_period_s=3"}), "run_local"));
  ASSERT_TRUE(WaitForProgress(run, out, kEpisodes / 2, seconds(180),
                              [&] { return FileExists(out + "/replay-checkpoint.pb"); }))
      << "the run never got half-way with a replay checkpoint (DIR/replay-checkpoint.pb)\n"
      << run.Output() << run.Errors() << LogTails(out);
  const std::vector<pid_t> victims = RunProcesses(out, "airdrop-replay");
  ASSERT_EQ(victims.size(), 1u) << Listing(ProcessesMentioning(out));
  const long at = LastProgress(ReadFile(LearnerLog(out)));
  ASSERT_EQ(::kill(victims[0], SIGKILL), 0);
  std::printf("[faults] killed the replay (pid %d) at episode %ld\n", victims[0], at);

  const auto code = Finish(run, out, "replay killed");
  ASSERT_TRUE(code.has_value()) << wait_problem_ << "\n" << LogTails(out);
  ASSERT_EQ(*code, 0) << run.Output() << run.Errors() << LogTails(out);
  ASSERT_TRUE(FileExists(out + "/report.json")) << run.Output();
  const google::protobuf::Struct report = ReadJson(out + "/report.json");
  const std::string context = Describe(report) + LogTails(out);
  EXPECT_EQ(Number(report, "episodes"), kEpisodes) << context;
  EXPECT_GE(Number(report, "eval.win_rate"), kMinWinRate) << context;
  ExpectRestarts(report, {{"replay", 1}, {"learner", 0}, {"actor-0", 0}, {"actor-1", 0}}, context);
  EXPECT_GE(Number(report, "replay_resumes"), 1) << context;
  // The rate limiter allows one update per K env steps; an unfaulted run
  // makes about 0.98 of that. A resumed replay (its table and limiter from
  // the checkpoint) must keep the learner close to it.
  double learn_every = Number(report, "config.replay.learn_every");
  if (!(learn_every > 0)) learn_every = kDefaultLearnEvery;
  EXPECT_GE(Number(report, "learner_updates"), 0.8 * Number(report, "env_steps") / learn_every)
      << context;
  ExpectAccounted(report, context);
  ExpectNoForcedStop(run.Errors());
  std::printf(
      "[faults] replay killed: dropped %s by reason %s, updates %.0f for %.0f env steps, whole run "
      "%.1f s\n",
      Text(report, "transitions.dropped").c_str(), Text(report, "dropped_by_reason").c_str(),
      Number(report, "learner_updates"), Number(report, "env_steps"),
      std::chrono::duration<double>(Clock::now() - start).count());
}

// ---------------------------------------------------------------------------
// 3. The learner killed half-way resumes from its periodic checkpoint.

TEST_F(FaultsTest, LearnerKilledResumesFromCheckpoint) {
  DomainLease domain;
  const std::string out = Path("run");
  const auto start = Clock::now();
  Child run(
      RunLocal(Guidance(domain, out, kEpisodes, {"schedule.checkpoint_period_s=2"}), "run_local"));
  ASSERT_TRUE(WaitForProgress(run, out, kEpisodes / 2, seconds(180),
                              [&] { return FileExists(out + "/checkpoint.pb"); }))
      << "the run never got half-way with a learner checkpoint (DIR/checkpoint.pb)\n"
      << run.Output() << run.Errors() << LogTails(out);
  const std::vector<pid_t> victims = RunProcesses(out, "airdrop-learner");
  ASSERT_EQ(victims.size(), 1u) << Listing(ProcessesMentioning(out));
  const long at = LastProgress(ReadFile(LearnerLog(out)));
  ASSERT_EQ(::kill(victims[0], SIGKILL), 0);
  std::printf("[faults] killed the learner (pid %d) at episode %ld\n", victims[0], at);

  const auto code = Finish(run, out, "learner killed");
  ASSERT_TRUE(code.has_value()) << wait_problem_ << "\n" << LogTails(out);
  ASSERT_EQ(*code, 0) << run.Output() << run.Errors() << LogTails(out);
  EXPECT_TRUE(Contains(run.Errors(), "learner exited with code 137")) << run.Errors();
  ASSERT_TRUE(FileExists(out + "/report.json")) << run.Output();
  const google::protobuf::Struct report = ReadJson(out + "/report.json");
  const std::string context = Describe(report) + LogTails(out);
  EXPECT_EQ(Number(report, "episodes"), kEpisodes) << context;
  ExpectRestarts(report, {{"learner", 1}, {"replay", 0}, {"actor-0", 0}, {"actor-1", 0}}, context);
  EXPECT_EQ(Number(report, "resumes"), 1) << context;
  EXPECT_EQ(MetricsProblems(out + "/metrics.csv", kEpisodes), "");
  EXPECT_GE(Number(report, "eval.win_rate"), kMinWinRate) << context;
  ExpectAccounted(report, context);
  ExpectNoForcedStop(run.Errors());
  std::printf("[faults] learner killed: win rate %.3f, whole run %.1f s\n",
              Number(report, "eval.win_rate"),
              std::chrono::duration<double>(Clock::now() - start).count());
}

// ---------------------------------------------------------------------------
// 4 and 5. A frozen learner / replay: the actors notice within 3 s and pause;
// when it thaws it finds it was paused longer than the DDS lease, saves its
// state and exits 75, and run_local.sh starts it again at once as a new
// incarnation (resuming from that state): the run goes on.

void FaultsTest::FreezePeer(const std::string& exe, const std::string& role) {
  DomainLease domain;
  const std::string out = Path("run");
  const auto start = Clock::now();
  Child run(RunLocal(Guidance(domain, out, kEpisodes, {}), "run_local"));
  ASSERT_TRUE(WaitForProgress(run, out, kEpisodes / 3, seconds(180)))
      << "the run never got a third of the way\n"
      << run.Output() << run.Errors() << LogTails(out);
  const std::vector<pid_t> victims = RunProcesses(out, exe);
  ASSERT_EQ(victims.size(), 1u) << Listing(ProcessesMentioning(out));
  std::vector<pid_t> actors;
  for (int i = 0; i < 2; ++i) {
    const std::vector<pid_t> a =
        RunProcesses(out, "airdrop-actor", "--index " + std::to_string(i) + " ");
    ASSERT_EQ(a.size(), 1u) << Listing(ProcessesMentioning(out));
    actors.push_back(a[0]);
  }
  const long at = LastProgress(ReadFile(LearnerLog(out)));

  const auto stopped_at = SysClock::now();
  const auto stopped_steady = Clock::now();
  ContinueOnExit thaw{victims[0]};
  ASSERT_EQ(::kill(victims[0], SIGSTOP), 0);
  std::printf("[faults] SIGSTOP %s (pid %d) at episode %ld\n", role.c_str(), victims[0], at);

  // Within 3 s both actors log that they wait (the first such line after the
  // SIGSTOP, by its own timestamp).
  const std::string waiting = "waiting for " + role;
  std::vector<std::string> logs = {out + "/logs/actor-0.log", out + "/logs/actor-1.log"};
  WaitUntil(
      [&] {
        return FirstLineAfter(logs[0], waiting, stopped_at).has_value() &&
               FirstLineAfter(logs[1], waiting, stopped_at).has_value();
      },
      seconds(6));
  for (const std::string& log : logs) {
    const auto delay = FirstLineAfter(log, waiting, stopped_at);
    ASSERT_TRUE(delay.has_value())
        << log << " has no \"" << waiting << "\" line 6 s after the SIGSTOP\n"
        << LogTails(out, 20);
    EXPECT_LE(*delay, 3.0) << log << ": \"" << waiting << "\" logged " << *delay
                           << " s after the SIGSTOP";
    std::printf("[faults] %s: \"%s\" %.2f s after the SIGSTOP\n", log.c_str(), waiting.c_str(),
                *delay);
  }

  // Paused: from 4 s to 20 s after the SIGSTOP the actors are nearly idle
  // (a rolling actor uses a whole core).
  std::this_thread::sleep_until(stopped_steady + seconds(4));
  std::vector<double> cpu_before;
  for (pid_t a : actors) cpu_before.push_back(CpuSeconds(a));
  const auto window_start = Clock::now();
  std::this_thread::sleep_until(stopped_steady + seconds(20));
  const double window = std::chrono::duration<double>(Clock::now() - window_start).count();
  for (size_t i = 0; i < actors.size(); ++i) {
    const double after = CpuSeconds(actors[i]);
    ASSERT_GE(after, 0) << "actor-" << i << " (pid " << actors[i] << ") died while the " << role
                        << " was frozen\n"
                        << LogTails(out, 20);
    const double share = (after - cpu_before[i]) / window;
    EXPECT_LT(share, 0.3) << "actor-" << i << " used " << 100 * share << " % of a core while the "
                          << role << " was frozen: it did not pause";
    std::printf("[faults] actor-%zu CPU while paused: %.1f %% of a core\n", i, 100 * share);
  }
  EXPECT_TRUE(run.Running()) << "run_local.sh ended while the " << role << " was frozen\n"
                             << run.Errors() << LogTails(out);

  std::this_thread::sleep_until(stopped_steady + seconds(25));
  const auto continued_at = SysClock::now();
  ASSERT_EQ(::kill(victims[0], SIGCONT), 0);
  thaw.pid = -1;

  const auto code = Finish(run, out, "frozen " + role);
  ASSERT_TRUE(code.has_value()) << wait_problem_ << " (after the " << role << " was thawed)\n"
                                << LogTails(out, 20);
  ASSERT_EQ(*code, 0) << run.Output() << run.Errors() << LogTails(out);
  for (const std::string& log : logs) {
    EXPECT_TRUE(FirstLineAfter(log, role + " restarted", continued_at).has_value())
        << log << " never logged \"" << role << " restarted\" after the SIGCONT\n"
        << LogTails(out, 20);
  }
  const std::string own_log = out + "/logs/" + role + ".log";
  EXPECT_TRUE(FirstLineAfter(own_log, "exiting (code 75) to rejoin", continued_at).has_value())
      << own_log << " does not say it left to rejoin\n"
      << LogTails(out, 20);
  ASSERT_TRUE(FileExists(out + "/report.json")) << run.Output();
  const google::protobuf::Struct report = ReadJson(out + "/report.json");
  const std::string context = Describe(report) + LogTails(out);
  EXPECT_EQ(Number(report, "episodes"), kEpisodes) << context;
  EXPECT_GE(Number(report, "eval.win_rate"), kMinWinRate) << context;
  ExpectRestarts(report,
                 {{"replay", role == "replay" ? 1 : 0},
                  {"learner", role == "learner" ? 1 : 0},
                  {"actor-0", 0},
                  {"actor-1", 0}},
                 context);
  EXPECT_EQ(Number(report, "resumes"), role == "learner" ? 1 : 0) << context;
  EXPECT_EQ(Number(report, "replay_resumes"), role == "replay" ? 1 : 0) << context;
  ExpectAccounted(report, context);
  ExpectNoForcedStop(run.Errors());
  std::printf("[faults] frozen %s: win rate %.3f, whole run %.1f s\n", role.c_str(),
              Number(report, "eval.win_rate"),
              std::chrono::duration<double>(Clock::now() - start).count());
}

TEST_F(FaultsTest, LearnerFrozenActorsPause) { FreezePeer("airdrop-learner", "learner"); }

TEST_F(FaultsTest, ReplayFrozenActorsPause) { FreezePeer("airdrop-replay", "replay"); }

// ---------------------------------------------------------------------------
// 6. Everything killed (run_local.sh too): --resume DIR finishes the run.

TEST_F(FaultsTest, ResumeAfterKillingEverything) {
  DomainLease domain;
  // Win rate is not the point here: a short MC test.
  const std::vector<std::string> sets = {"schedule.checkpoint_period_s=1", "eval.episodes=100"};

  // A full unfaulted run, for the wall-time comparison.
  const std::string full = Path("full");
  const RunResult reference =
      RunToCompletion(RunLocal(Guidance(domain, full, kShortEpisodes, sets), "full"), seconds(240));
  ASSERT_TRUE(reference.exit_code.has_value() && *reference.exit_code == 0)
      << "the unfaulted reference run failed\n"
      << reference.output << reference.errors << LogTails(full);
  std::printf("[faults] full unfaulted run: %.1f s\n", reference.seconds);

  const std::string out = Path("run");
  {
    Child run(RunLocal(Guidance(domain, out, kShortEpisodes, sets), "run_local"));
    ASSERT_TRUE(WaitForProgress(run, out, kShortEpisodes * 65 / 100, seconds(180),
                                [&] { return FileExists(out + "/checkpoint.pb"); }))
        << "the run never got to 65 % with a checkpoint\n"
        << run.Output() << run.Errors() << LogTails(out);
    const long at = LastProgress(ReadFile(LearnerLog(out)));
    ASSERT_TRUE(KillEverything(run, out));
    std::printf("[faults] killed the whole run at episode %ld\n", at);
  }
  ASSERT_FALSE(FileExists(out + "/report.json"));
  const size_t log_offset = ReadFile(LearnerLog(out)).size();
  const long killed_at = LastProgress(ReadFile(LearnerLog(out)));

  const RunResult resumed = Resume(out, domain, "resume");
  ASSERT_TRUE(resumed.exit_code.has_value()) << "--resume: " << wait_problem_ << "\n"
                                             << LogTails(out);
  ASSERT_EQ(*resumed.exit_code, 0) << resumed.output << resumed.errors << LogTails(out);
  std::printf("[faults] resumed part: %.1f s (full run %.1f s)\n", resumed.seconds,
              reference.seconds);
  ASSERT_TRUE(FileExists(out + "/report.json")) << resumed.output;
  const google::protobuf::Struct report = ReadJson(out + "/report.json");
  const std::string context = Describe(report) + LogTails(out);
  EXPECT_EQ(Number(report, "episodes"), kShortEpisodes) << context;
  EXPECT_GE(Number(report, "resumes"), 1) << context;
  EXPECT_EQ(MetricsProblems(out + "/metrics.csv", kShortEpisodes), "");
  // The resumed learner continued from the checkpoint (at most a second of
  // training before the kill is lost), not from episode 0.
  const std::string resumed_log = ReadFile(LearnerLog(out)).substr(log_offset);
  const long first = FirstProgress(resumed_log);
  EXPECT_GE(first, killed_at / 2) << "the resumed learner's first progress line; killed at episode "
                                  << killed_at << "\n"
                                  << resumed_log.substr(0, 2000);
  EXPECT_LT(resumed.seconds, reference.seconds)
      << "the resumed part (the last <= 35 % of the budget) took longer than a whole run";
}

// ---------------------------------------------------------------------------
// 7. A corrupt checkpoint.pb: --resume says so and uses checkpoint.pb.prev.

TEST_F(FaultsTest, CorruptCheckpointFallsBackToPrevious) {
  DomainLease domain;
  const std::vector<std::string> sets = {"schedule.checkpoint_period_s=1", "eval.episodes=100"};
  const std::string killed = Path("killed");
  {
    Child run(RunLocal(Guidance(domain, killed, kShortEpisodes, sets), "run_local"));
    ASSERT_TRUE(WaitForProgress(run, killed, kShortEpisodes * 2 / 5, seconds(180),
                                [&] { return FileExists(killed + "/checkpoint.pb.prev"); }))
        << "the run never got to 40 % with two checkpoints (checkpoint.pb.prev)\n"
        << run.Output() << run.Errors() << LogTails(killed);
    const long at = LastProgress(ReadFile(LearnerLog(killed)));
    ASSERT_TRUE(KillEverything(run, killed));
    std::printf("[faults] killed the whole run at episode %ld\n", at);
  }
  ASSERT_TRUE(FileExists(killed + "/checkpoint.pb"));
  ASSERT_TRUE(FileExists(killed + "/checkpoint.pb.prev"));
  ASSERT_EQ(CheckpointProblems(killed + "/checkpoint.pb.prev"), "");

  struct Case {
    std::string name;
    std::function<void(const std::string&)> corrupt;
    std::string wording;  // the reason the error names (common/runtime/checkpoint_file.cc)
  };
  const std::vector<Case> cases = {
      {"truncated",
       [](const std::string& path) { std::filesystem::resize_file(path, FileSize(path) / 2); },
       "truncated"},
      {"flipped",
       [](const std::string& path) {
         std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
         const std::streamoff middle = static_cast<std::streamoff>(FileSize(path) / 2);
         f.seekg(middle);
         char c = 0;
         f.get(c);
         f.seekp(middle);
         f.put(static_cast<char>(c ^ 0x5A));
       },
       "checksum"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string out = Path(c.name);
    CopyTree(killed, out);
    const std::string checkpoint = out + "/checkpoint.pb";
    c.corrupt(checkpoint);
    ASSERT_NE(CheckpointProblems(checkpoint), "") << "the corruption did not break " << checkpoint;
    const size_t log_offset = FileSize(LearnerLog(out));
    const size_t err_offset = FileSize(out + "/logs/learner.err");

    const RunResult r = Resume(out, domain, "resume-" + c.name);
    const std::string learner_text =
        ReadFile(LearnerLog(out)).substr(std::min(log_offset, FileSize(LearnerLog(out)))) +
        ReadFile(out + "/logs/learner.err")
            .substr(std::min(err_offset, FileSize(out + "/logs/learner.err")));
    ASSERT_TRUE(r.exit_code.has_value()) << "--resume: " << wait_problem_ << "\n" << LogTails(out);
    // The error names the file and why, and the fallback names .prev.
    bool named = false, fell_back = false;
    for (const std::string& line : Lines(learner_text)) {
      if (!named && Contains(line, "checkpoint.pb") && !Contains(line, "replay-checkpoint") &&
          Contains(line, c.wording)) {
        named = true;
        std::printf("[faults] %s: %s\n", c.name.c_str(), line.c_str());
      }
      if (!fell_back && Contains(line, "checkpoint.pb.prev") &&
          !Contains(line, "replay-checkpoint")) {
        fell_back = true;
        std::printf("[faults] %s: %s\n", c.name.c_str(), line.c_str());
      }
    }
    EXPECT_TRUE(named) << "no learner log line names checkpoint.pb and \"" << c.wording << "\":\n"
                       << learner_text.substr(0, 4000);
    EXPECT_TRUE(fell_back) << "no learner log line names checkpoint.pb.prev:\n"
                           << learner_text.substr(0, 4000);
    ASSERT_EQ(*r.exit_code, 0) << r.output << r.errors << LogTails(out);
    ASSERT_TRUE(FileExists(out + "/report.json")) << r.output;
    const google::protobuf::Struct report = ReadJson(out + "/report.json");
    const std::string context = Describe(report) + LogTails(out);
    EXPECT_EQ(Number(report, "episodes"), kShortEpisodes) << context;
    EXPECT_GE(Number(report, "resumes"), 1) << context;
    EXPECT_EQ(MetricsProblems(out + "/metrics.csv", kShortEpisodes), "");
    std::printf("[faults] %s checkpoint.pb: resumed run %.1f s\n", c.name.c_str(), r.seconds);
  }
}

// ---------------------------------------------------------------------------
// 8. A full disk: a clear error, and no broken checkpoint left behind.

TEST_F(FaultsTest, DiskFullLeavesNoBrokenCheckpoint) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to mount a tmpfs";
  DomainLease domain;
  const std::string out = Path("disk");
  std::filesystem::create_directories(out);
  // 64 MiB holds the run's files (checkpoints, CSVs) many times over; the
  // test fills what is left once the first checkpoints exist.
  if (::mount("tmpfs", out.c_str(), "tmpfs", 0, "size=65536k") != 0) {
    GTEST_SKIP() << "cannot mount a tmpfs on " << out << ": " << std::strerror(errno);
  }
  mount_point_ = out;
  // The logs live outside the small disk, so that the errors can be read.
  const std::string logs = Path("logs");
  std::filesystem::create_directories(logs);
  std::filesystem::create_directory_symlink(logs, out + "/logs");

  const std::vector<std::string> sets = {"schedule.checkpoint_period_s=1", "eval.episodes=100"};
  Child run(
      RunLocal(Guidance(domain, out, kShortEpisodes, sets, {"--max-restarts", "1"}), "run_local"));
  ASSERT_TRUE(WaitUntil(
      [&] {
        return !run.Running() ||
               (FileExists(out + "/checkpoint.pb") && FileExists(out + "/replay-checkpoint.pb"));
      },
      seconds(120), milliseconds(50)));
  ASSERT_TRUE(run.Running()) << "the run ended before its first checkpoints\n"
                             << run.Errors() << LogTails(out);

  // Fill the disk.
  {
    const std::string filler = out + "/filler";
    const int fd = ::open(filler.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    ASSERT_GE(fd, 0) << std::strerror(errno);
    const std::string block(1 << 20, 'x');
    for (size_t chunk : {size_t{1} << 20, size_t{4096}, size_t{512}}) {
      while (::write(fd, block.data(), chunk) == static_cast<ssize_t>(chunk)) {
      }
    }
    ::close(fd);
    struct statvfs st {};
    ::statvfs(out.c_str(), &st);
    std::printf("[faults] disk filled: %.1f MiB filler, %llu bytes free\n",
                static_cast<double>(FileSize(filler)) / (1 << 20),
                static_cast<unsigned long long>(st.f_bavail) * st.f_frsize);
  }

  const auto code = Finish(run, out, "disk full");
  ASSERT_TRUE(code.has_value()) << wait_problem_ << " (full disk)\n" << LogTails(out, 20);
  EXPECT_NE(*code, 0) << "a run whose files could not be written must not look successful\n"
                      << run.Output() << run.Errors();

  // A log line names a file of the run and the OS error.
  std::string found;
  std::vector<std::string> sources = {Path("run_local.err"), Path("run_local.out")};
  for (const auto& entry : std::filesystem::directory_iterator(logs)) {
    sources.push_back(entry.path().string());
  }
  for (const std::string& source : sources) {
    for (const std::string& line : Lines(ReadFile(source))) {
      if (found.empty() && Contains(line, "No space left on device") && Contains(line, out + "/")) {
        found = source + ": " + line;
      }
    }
  }
  EXPECT_FALSE(found.empty()) << "no log line names a file in " << out
                              << " and \"No space left on device\"\n"
                              << LogTails(out, 20);
  std::printf("[faults] %s\n", found.c_str());

  // Whatever checkpoint is there is complete; no empty file, no temporary.
  for (const std::string name : {"checkpoint.pb", "checkpoint.pb.prev", "replay-checkpoint.pb",
                                 "replay-checkpoint.pb.prev"}) {
    const std::string path = out + "/" + name;
    if (FileExists(path)) {
      EXPECT_EQ(CheckpointProblems(path), "");
    }
  }
  EXPECT_TRUE(FileExists(out + "/checkpoint.pb"))
      << "the checkpoint written before the disk filled is gone";
  for (const auto& entry : std::filesystem::directory_iterator(out)) {
    const std::string name = entry.path().filename().string();
    if (name == "logs" || name == "filler") continue;
    EXPECT_FALSE(Contains(name, ".tmp")) << "temporary left behind: " << name;
    if (entry.is_regular_file()) {
      EXPECT_GT(entry.file_size(), 0u) << "empty file left behind: " << name;
    }
  }
  if (FileExists(out + "/policy.pb")) {
    const RunResult eval = RunToCompletion(
        SpawnOptions{{Paths::Eval(), "--policy", out + "/policy.pb", "--eval-episodes", "5"},
                     {},
                     Path("eval.out"),
                     ""},
        seconds(60));
    EXPECT_TRUE(eval.exit_code.has_value() && *eval.exit_code == 0) << "policy.pb does not load:\n"
                                                                    << eval.output;
  }

  // Space again: the run resumes from what it left.
  std::filesystem::remove(out + "/filler");
  const RunResult resumed = Resume(out, domain, "resume");
  ASSERT_TRUE(resumed.exit_code.has_value()) << "--resume: " << wait_problem_ << "\n"
                                             << LogTails(out);
  EXPECT_EQ(*resumed.exit_code, 0) << resumed.output << resumed.errors << LogTails(out);
  EXPECT_TRUE(FileExists(out + "/report.json"));
  std::printf("[faults] resumed after freeing space: %.1f s\n", resumed.seconds);
}

// ---------------------------------------------------------------------------
// 9. kill -9 leaves no stale shared memory once run_local.sh has finished.

TEST_F(FaultsTest, NoStaleSharedMemoryAfterKills) {
  DomainLease domain;
  const std::string out = Path("run");
  const int budget = kShortEpisodes;
  // Two planted files: a stale segment (as a kill -9 leaves; nobody maps it),
  // which run_local.sh's cleanup must remove, and a live one (mapped by this
  // test), which it must leave alone. The default QoS uses UDP only, so the
  // run itself may leave none of its own.
  PlantedShm stale("/dev/shm/fastrtps_faults_stale_" + std::to_string(::getpid()), false);
  PlantedShm live("/dev/shm/fastrtps_faults_live_" + std::to_string(::getpid()), true);
  ASSERT_TRUE(stale.ok() && live.ok())
      << "cannot create files in /dev/shm: " << std::strerror(errno);

  Child run(RunLocal(
      Guidance(domain, out, budget, {"schedule.checkpoint_period_s=1", "eval.episodes=100"}),
      "run_local"));
  // Every /dev/shm name any process of the run used, sampled until it ends.
  std::set<std::string> used;
  auto sample = [&] {
    for (const std::string& entry : ProcessesMentioning(out)) {
      for (const std::string& n : ShmUsedBy(entry.substr(0, entry.find(':')))) used.insert(n);
    }
  };
  bool actor_killed = false, replay_killed = false;
  const auto deadline = Clock::now() + seconds(240);
  while (run.Running() && Clock::now() < deadline) {
    sample();
    const long progress = LastProgress(ReadFile(LearnerLog(out)));
    if (!actor_killed && progress >= budget / 3) {
      const std::vector<pid_t> a = RunProcesses(out, "airdrop-actor", "--index 0 ");
      if (a.size() == 1 && ::kill(a[0], SIGKILL) == 0) actor_killed = true;
    }
    if (actor_killed && !replay_killed && progress >= budget * 2 / 3 &&
        FileExists(out + "/replay-checkpoint.pb")) {
      const std::vector<pid_t> r = RunProcesses(out, "airdrop-replay");
      if (r.size() == 1 && ::kill(r[0], SIGKILL) == 0) replay_killed = true;
    }
    std::this_thread::sleep_for(milliseconds(100));
  }
  const auto code = run.Wait(seconds(0));
  const auto ended = SysClock::now();
  ASSERT_TRUE(code.has_value()) << "run_local.sh did not finish\n" << LogTails(out);
  ASSERT_TRUE(actor_killed && replay_killed)
      << "the run ended before both kills (actor " << actor_killed << ", replay " << replay_killed
      << ")\n"
      << LogTails(out);
  ASSERT_EQ(*code, 0) << run.Output() << run.Errors() << LogTails(out);
  ASSERT_TRUE(ProcessesMentioning(out).empty()) << Listing(ProcessesMentioning(out));

  EXPECT_FALSE(FileExists(stale.path))
      << "run_local.sh left a stale Fast DDS file that no process uses: " << stale.path;
  EXPECT_TRUE(FileExists(live.path))
      << "run_local.sh removed a Fast DDS file that a live process maps: " << live.path;
  // No fastrtps file that no live process uses: none of the run's, none of
  // its domain, none at all older than run_local.sh's last cleanup (files
  // created since belong to somebody else's processes starting or dying).
  const std::set<std::string> in_use = ShmInUse();
  std::string left;
  size_t ours = 0;
  for (const std::string& name : ShmEntries()) {
    if (name.find("fastrtps") == std::string::npos || in_use.count(name)) continue;
    const bool of_run = used.count(name) || IsPortOfDomain(name, domain.id());
    struct stat st {};
    if (::stat(("/dev/shm/" + name).c_str(), &st) != 0) continue;
    const auto changed =
        SysClock::from_time_t(st.st_ctim.tv_sec) + std::chrono::nanoseconds(st.st_ctim.tv_nsec);
    if (!of_run && changed > ended - seconds(2)) continue;
    ours += of_run;
    left += "  /dev/shm/" + name + (of_run ? " (this run's)" : "") + "\n";
  }
  EXPECT_TRUE(left.empty()) << "stale shared memory (no live process uses it):\n" << left;
  std::printf(
      "[faults] the run's processes used %zu /dev/shm files; stale after the run: %zu (%zu of the "
      "run)\n",
      used.size(), static_cast<size_t>(std::count(left.begin(), left.end(), '\n')), ours);
  ExpectNoForcedStop(run.Errors());
}

}  // namespace
}  // namespace airdrop::cluster_test
