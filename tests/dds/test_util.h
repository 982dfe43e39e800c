// Helpers for the DDS tests: a DDS domain id of the test's own, shared-memory
// cleanup, a child process whose output is captured and which is always
// killed when the test is done with it, and the lines of that output. Not
// thread-safe; test code only.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace airdrop::dds::testing {

// A DDS domain id held for as long as this object lives: tests that run in
// parallel (ctest -j runs every test in its own process) must not share a
// domain. Ids 100..199 (inside the 0..232 the default port mapping allows;
// tests/cluster leases the others), starting at one derived from the process
// id and `salt`, skipping ids that another test holds (an flock in
// /tmp/airdrop-dds-test-domains) or that some participant already uses (its
// discovery port 7400 + 250 * id is bound).
class TestDomain {
 public:
  explicit TestDomain(int salt = 0) {
    const std::string dir = "/tmp/airdrop-dds-test-domains";
    mkdir(dir.c_str(), 0777);
    const int start = static_cast<int>((static_cast<long>(getpid()) + 37L * salt) % 100);
    for (int i = 0; i < 100; ++i) {
      const int id = 100 + (start + i) % 100;
      const std::string lock = dir + "/" + std::to_string(id) + ".lock";
      const int fd = open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
      if (fd < 0) {
        continue;
      }
      if (flock(fd, LOCK_EX | LOCK_NB) != 0 || UdpPortBound(7400 + 250 * id)) {
        close(fd);
        continue;
      }
      id_ = id;
      fd_ = fd;
      return;
    }
    throw std::runtime_error("no free DDS domain id in 100..199 for the dds tests");
  }
  ~TestDomain() { close(fd_); }  // releases the flock

  TestDomain(const TestDomain&) = delete;
  TestDomain& operator=(const TestDomain&) = delete;

  int id() const { return id_; }
  std::string str() const { return std::to_string(id_); }

 private:
  static bool UdpPortBound(int port) {
    char suffix[8];
    std::snprintf(suffix, sizeof(suffix), ":%04X", port);
    for (const char* table : {"/proc/net/udp", "/proc/net/udp6"}) {
      std::ifstream file(table);
      std::string line;
      std::getline(file, line);  // header
      while (std::getline(file, line)) {
        std::istringstream fields(line);
        std::string slot;
        std::string local_address;
        fields >> slot >> local_address;
        if (local_address.size() > 5 &&
            local_address.compare(local_address.size() - 5, 5, suffix) == 0) {
          return true;
        }
      }
    }
    return false;
  }

  int id_ = -1;
  int fd_ = -1;
};

// The lines of `text` (a last line without '\n' is left out).
inline std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  for (std::size_t begin = 0, end; (end = text.find('\n', begin)) != std::string::npos;
       begin = end + 1) {
    lines.push_back(text.substr(begin, end - begin));
  }
  return lines;
}

// `fastdds shm clean`: removes shared-memory segments left in /dev/shm by
// killed Fast DDS processes (live ones are kept). Quiet; a missing tool is fine.
inline void CleanSharedMemory() {
  [[maybe_unused]] const int rc =
      std::system("command -v fastdds >/dev/null 2>&1 && fastdds shm clean >/dev/null 2>&1");
}

// A child process with stdout and stderr captured through pipes. The
// destructor kills (SIGKILL) and reaps it if it is still running, so no test
// failure path leaves it behind, and then cleans the shared memory the killed
// Fast DDS process could not.
class Subprocess {
 public:
  explicit Subprocess(const std::vector<std::string>& argv) {
    int out_pipe[2];
    int err_pipe[2];
    if (pipe2(out_pipe, O_CLOEXEC) != 0 || pipe2(err_pipe, O_CLOEXEC) != 0) {
      throw std::runtime_error("pipe2 failed");
    }
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, out_pipe[1], STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, err_pipe[1], STDERR_FILENO);
    std::vector<char*> args;
    for (const std::string& arg : argv) {
      args.push_back(const_cast<char*>(arg.c_str()));
    }
    args.push_back(nullptr);
    const int rc = posix_spawn(&pid_, args[0], &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    close(out_pipe[1]);
    close(err_pipe[1]);
    out_fd_ = out_pipe[0];
    err_fd_ = err_pipe[0];
    if (rc != 0) {
      pid_ = -1;
      CloseFds();
      throw std::runtime_error("posix_spawn " + argv[0] + " failed: " + std::to_string(rc));
    }
  }

  ~Subprocess() {
    CloseFds();
    if (pid_ > 0 && !exit_status_) {
      kill(pid_, SIGKILL);
      int status = 0;
      waitpid(pid_, &status, 0);
      CleanSharedMemory();
    }
  }

  Subprocess(const Subprocess&) = delete;
  Subprocess& operator=(const Subprocess&) = delete;

  pid_t pid() const { return pid_; }

  // Reads stdout and stderr until the child closes both (normally: exits) or
  // `timeout` passes, then waits for it to exit within what remains. Returns
  // its exit code (128 + signal if killed), or nullopt on timeout (the child
  // is then still running; the destructor kills it).
  std::optional<int> Finish(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (out_fd_ >= 0 || err_fd_ >= 0) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) {
        return std::nullopt;
      }
      pollfd fds[2] = {{out_fd_, POLLIN, 0}, {err_fd_, POLLIN, 0}};
      const int ready = poll(fds, 2, static_cast<int>(left.count()));
      if (ready < 0 && errno != EINTR) {
        return std::nullopt;
      }
      Drain(fds[0], out_fd_, stdout_);
      Drain(fds[1], err_fd_, stderr_);
    }
    while (!exit_status_) {
      int status = 0;
      const pid_t done = waitpid(pid_, &status, WNOHANG);
      if (done == pid_) {
        exit_status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        break;
      }
      if (std::chrono::steady_clock::now() >= deadline) {
        return std::nullopt;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return exit_status_;
  }

  // Sends `signal_number` unless the child was already reaped.
  void Signal(int signal_number) const {
    if (pid_ > 0 && !exit_status_) {
      kill(pid_, signal_number);
    }
  }

  const std::string& stdout_text() const { return stdout_; }
  const std::string& stderr_text() const { return stderr_; }

 private:
  static void Drain(const pollfd& fd, int& owned_fd, std::string& sink) {
    if (owned_fd < 0 || (fd.revents & (POLLIN | POLLHUP | POLLERR)) == 0) {
      return;
    }
    char buffer[65536];
    const ssize_t n = read(owned_fd, buffer, sizeof(buffer));
    if (n > 0) {
      sink.append(buffer, static_cast<std::size_t>(n));
    } else if (n == 0 || (errno != EINTR && errno != EAGAIN)) {
      close(owned_fd);
      owned_fd = -1;
    }
  }

  void CloseFds() {
    if (out_fd_ >= 0) {
      close(out_fd_);
      out_fd_ = -1;
    }
    if (err_fd_ >= 0) {
      close(err_fd_);
      err_fd_ = -1;
    }
  }

  pid_t pid_ = -1;
  int out_fd_ = -1;
  int err_fd_ = -1;
  std::optional<int> exit_status_;
  std::string stdout_;
  std::string stderr_;
};

}  // namespace airdrop::dds::testing
