#include "tests/cluster/cluster_util.h"

#include <dirent.h>
#include <fcntl.h>
#include <google/protobuf/util/json_util.h>
#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "common/runtime/process_summary.h"

extern char** environ;

namespace airdrop::cluster_test {

namespace {

using Clock = std::chrono::steady_clock;

// Whether a UDP socket (IPv4 or IPv6) on this host is bound to `port`.
bool UdpPortBound(int port) {
  char hex[8];
  std::snprintf(hex, sizeof(hex), ":%04X", port);
  for (const char* table : {"/proc/net/udp", "/proc/net/udp6"}) {
    std::ifstream f(table);
    std::string line;
    std::getline(f, line);  // header
    while (std::getline(f, line)) {
      std::istringstream fields(line);
      std::string slot, local;
      fields >> slot >> local;
      if (local.size() > 5 && local.compare(local.size() - 5, 5, hex) == 0) return true;
    }
  }
  return false;
}

std::vector<int> DomainPool() {
  std::vector<int> pool;
  for (int d = 1; d <= 99; ++d) {
    if (d != 7) pool.push_back(d);
  }
  for (int d = 200; d <= 232; ++d) pool.push_back(d);
  return pool;
}

}  // namespace

DomainLease::DomainLease(int salt) {
  const std::string dir = "/tmp/airdrop-cluster-test-domains";
  ::mkdir(dir.c_str(), 0777);
  const std::vector<int> pool = DomainPool();
  const size_t start =
      (static_cast<size_t>(getpid()) * 7 + static_cast<size_t>(salt) * 13) % pool.size();
  for (size_t i = 0; i < pool.size(); ++i) {
    const int d = pool[(start + i) % pool.size()];
    const std::string lock = dir + "/" + std::to_string(d) + ".lock";
    const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd);
      continue;
    }
    if (UdpPortBound(7400 + 250 * d)) {  // a participant of someone else's is on it
      ::flock(fd, LOCK_UN);
      ::close(fd);
      continue;
    }
    id_ = d;
    fd_ = fd;
    return;
  }
  throw std::runtime_error("no free DDS domain id for the cluster tests");
}

DomainLease::~DomainLease() {
  if (fd_ >= 0) {
    ::flock(fd_, LOCK_UN);
    ::close(fd_);
  }
}

TempDir::TempDir(const std::string& name) {
  std::string templ = "/tmp/airdrop-cluster-" + name + "-XXXXXX";
  std::vector<char> buf(templ.begin(), templ.end());
  buf.push_back('\0');
  if (::mkdtemp(buf.data()) == nullptr) throw std::runtime_error("mkdtemp failed: " + templ);
  path_ = buf.data();
}

TempDir::~TempDir() {
  if (keep_) {
    std::fprintf(stderr, "[cluster_test] kept %s\n", path_.c_str());
    return;
  }
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

Child::Child(const SpawnOptions& options) : options_(options) {
  if (options_.argv.empty()) throw std::runtime_error("Child: empty argv");
  // Environment: ours, with options.env added or replacing.
  std::vector<std::string> env_strings;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry = *e;
    const std::string key = entry.substr(0, entry.find('='));
    if (options_.env.count(key) == 0) env_strings.push_back(entry);
  }
  for (const auto& [key, value] : options_.env) env_strings.push_back(key + "=" + value);
  std::vector<char*> envp;
  for (std::string& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::vector<char*> args;
  for (const std::string& a : options_.argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, options_.stdout_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (options_.stderr_path.empty()) {
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  } else {
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, options_.stderr_path.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
  }
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // Own process group (its id = the child's pid), default signal handling.
  sigset_t all, none;
  sigfillset(&all);
  sigemptyset(&none);
  posix_spawnattr_setflags(&attr,
                           POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  posix_spawnattr_setpgroup(&attr, 0);
  posix_spawnattr_setsigdefault(&attr, &all);
  posix_spawnattr_setsigmask(&attr, &none);
  const int rc = posix_spawn(&pid_, args[0], &actions, &attr, args.data(), envp.data());
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    pid_ = -1;
    throw std::runtime_error("posix_spawn " + options_.argv[0] + ": " + std::strerror(rc));
  }
}

Child::~Child() {
  if (pid_ <= 0) return;
  // The leader may be gone while members of its group (e.g. an orphaned
  // learner of run_local.sh) still run: always sweep the group.
  if (!exit_code_) {
    Stop(std::chrono::seconds(3));
  } else {
    ::kill(-pid_, SIGKILL);
  }
}

std::optional<int> Child::Wait(std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (!exit_code_) {
    int status = 0;
    const pid_t done = ::waitpid(pid_, &status, WNOHANG);
    if (done == pid_) {
      exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      break;
    }
    if (done < 0 && errno != EINTR) {
      exit_code_ = -1;
      break;
    }
    if (Clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return exit_code_;
}

bool Child::Running() { return !Wait(std::chrono::milliseconds(0)).has_value(); }

void Child::Signal(int signal_number) {
  if (pid_ > 0 && Running()) ::kill(pid_, signal_number);
}

void Child::SignalGroup(int signal_number) {
  if (pid_ > 0) ::kill(-pid_, signal_number);
}

int Child::Stop(std::chrono::milliseconds grace) {
  if (Running()) {
    SignalGroup(SIGTERM);
    Wait(grace);
  }
  SignalGroup(SIGKILL);
  const auto code = Wait(std::chrono::seconds(5));
  return code.value_or(-1);
}

std::string Child::Output() const { return ReadFile(options_.stdout_path); }

std::string Child::Errors() const {
  return ReadFile(options_.stderr_path.empty() ? options_.stdout_path : options_.stderr_path);
}

RunResult RunToCompletion(const SpawnOptions& options, std::chrono::milliseconds timeout) {
  RunResult result;
  const auto start = Clock::now();
  {
    Child child(options);
    result.exit_code = child.Wait(timeout);
    if (!result.exit_code) child.Stop(std::chrono::seconds(3));
    result.output = child.Output();
    result.errors = child.Errors();
  }
  result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

std::string ReadFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream text;
  text << f.rdbuf();
  return text.str();
}

bool FileExists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

std::size_t FileSize(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 ? static_cast<std::size_t>(st.st_size) : 0;
}

bool WaitForFileContaining(const std::string& path, const std::string& needle,
                           std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (true) {
    if (ReadFile(path).find(needle) != std::string::npos) return true;
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

google::protobuf::Struct ReadJson(const std::string& path) {
  if (!FileExists(path)) throw std::runtime_error(path + " does not exist");
  google::protobuf::Struct s;
  const auto status = google::protobuf::util::JsonStringToMessage(ReadFile(path), &s);
  if (!status.ok()) throw std::runtime_error(path + ": not JSON: " + std::string(status.message()));
  return s;
}

const google::protobuf::Value* Find(const google::protobuf::Struct& s, const std::string& dotted) {
  const google::protobuf::Struct* node = &s;
  size_t begin = 0;
  while (true) {
    const size_t dot = dotted.find('.', begin);
    const std::string key =
        dotted.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin);
    const auto it = node->fields().find(key);
    if (it == node->fields().end()) return nullptr;
    if (dot == std::string::npos) return &it->second;
    if (!it->second.has_struct_value()) return nullptr;
    node = &it->second.struct_value();
    begin = dot + 1;
  }
}

double Number(const google::protobuf::Struct& s, const std::string& dotted) {
  const google::protobuf::Value* v = Find(s, dotted);
  if (v == nullptr || !v->has_number_value()) return std::numeric_limits<double>::quiet_NaN();
  return v->number_value();
}

model::ProcessSummary ReadSummary(const std::string& path) {
  auto s = ReadSummaryJson(path);
  if (!s.ok()) throw std::runtime_error(s.status().message());
  return *s;
}

std::vector<std::string> ProcessesMentioning(const std::string& needle) {
  std::vector<std::string> found;
  DIR* proc = ::opendir("/proc");
  if (proc == nullptr) return found;
  const std::string self = std::to_string(getpid());
  while (dirent* entry = ::readdir(proc)) {
    const std::string pid = entry->d_name;
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos || pid == self) {
      continue;
    }
    // Zombies (state Z) have exited; only their parent's wait is missing.
    const std::string stat = ReadFile("/proc/" + pid + "/stat");
    const size_t paren = stat.rfind(')');
    if (paren == std::string::npos || paren + 2 >= stat.size() || stat[paren + 2] == 'Z') continue;
    std::string cmdline = ReadFile("/proc/" + pid + "/cmdline");
    for (char& c : cmdline) {
      if (c == '\0') c = ' ';
    }
    if (cmdline.find(needle) != std::string::npos) found.push_back(pid + ": " + cmdline);
  }
  ::closedir(proc);
  return found;
}

std::set<std::string> ShmEntries() {
  std::set<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/dev/shm", ec)) {
    names.insert(entry.path().filename().string());
  }
  return names;
}

bool ShmMappedByAnyProcess(const std::string& name) {
  const std::string target = "/dev/shm/" + name;
  DIR* proc = ::opendir("/proc");
  if (proc == nullptr) return false;
  bool mapped = false;
  while (dirent* entry = ::readdir(proc)) {
    const std::string pid = entry->d_name;
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream maps("/proc/" + pid + "/maps");
    std::string line;
    while (std::getline(maps, line)) {
      if (line.find(target) != std::string::npos) {
        const size_t at = line.find(target) + target.size();
        if (at == line.size() || line[at] == ' ') {
          mapped = true;
          break;
        }
      }
    }
    if (mapped) break;
  }
  ::closedir(proc);
  return mapped;
}

void SkipFigures(SpawnOptions* o, const std::string& shim_dir) {
  if (!FileExists(shim_dir + "/gnuplot")) {
    std::filesystem::create_directories(shim_dir);
    std::ofstream(shim_dir + "/gnuplot") << "#!/bin/sh\nexit 0\n";
    std::filesystem::permissions(shim_dir + "/gnuplot", std::filesystem::perms::owner_all);
  }
  const char* path = std::getenv("PATH");
  o->env["PATH"] = shim_dir + ":" + (path != nullptr ? path : "/usr/bin:/bin");
}

SpawnOptions RunLocal(const std::vector<std::string>& args, const TempDir& dir,
                      const std::string& tag, Figures figures) {
  SpawnOptions o;
  o.argv = {"/bin/bash", Paths::RunLocal(), "--no-build"};
  o.argv.insert(o.argv.end(), args.begin(), args.end());
  o.env["AIRDROP_BIN"] = Paths::BinaryDir();
  if (figures == Figures::kSkipped) SkipFigures(&o, dir / "no-figures");
  o.stdout_path = dir / (tag + ".out");
  o.stderr_path = dir / (tag + ".err");
  return o;
}

void CleanSharedMemory() {
  [[maybe_unused]] const int rc =
      std::system("command -v fastdds >/dev/null 2>&1 && fastdds shm clean >/dev/null 2>&1");
}

}  // namespace airdrop::cluster_test
