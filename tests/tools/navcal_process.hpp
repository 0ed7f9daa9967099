#pragma once
// The navcal binary as a child process for end-to-end fault tests: started with fork/exec, its
// output in a log, waited for with a deadline (a hang is a failure, never a stuck test), its
// resource use from wait4.

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include "tests/sanitized.hpp"

namespace navcal::test {

inline const std::string& NavcalBinary() {
  static const std::string path = std::string(NAVCAL_BINARY_DIR) + "/tools/navcal";
  return path;
}

inline std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// What a child did: its exit status (-1 if none), whether a signal ended it, its peak memory.
struct ChildResult {
  int status = -1;
  bool signalled = false;
  int signal = 0;
  bool timed_out = false;  ///< still running at the deadline: killed by the waiter
  long max_rss_kb = 0;     ///< getrusage's ru_maxrss of the child, kilobytes
};

/// Starts navcal with `args`, stdout and stderr into `log`. `before_exec` runs in the child (after
/// fork, before exec): resource limits, signal dispositions.
inline pid_t SpawnNavcal(const std::vector<std::string>& args, const std::filesystem::path& log,
                         const std::function<void()>& before_exec = {}) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    const int null = ::open("/dev/null", O_RDONLY);
    ::dup2(null, 0);
    if (before_exec) before_exec();
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(NavcalBinary().c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(NavcalBinary().c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

/// Waits for `pid` at most `limit`; past it the child is killed (SIGKILL) and timed_out is set.
inline ChildResult WaitChild(pid_t pid, std::chrono::duration<double> limit) {
  ChildResult r;
  const auto deadline = std::chrono::steady_clock::now() + limit;
  int status = 0;
  rusage usage{};
  for (;;) {
    const pid_t done = ::wait4(pid, &status, WNOHANG, &usage);
    if (done == pid) break;
    if (done < 0) return r;
    if (std::chrono::steady_clock::now() >= deadline) {
      ::kill(pid, SIGKILL);
      ::wait4(pid, &status, 0, &usage);
      r.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.signalled = WIFSIGNALED(status);
  r.signal = r.signalled ? WTERMSIG(status) : 0;
  r.max_rss_kb = usage.ru_maxrss;
  return r;
}

/// Runs navcal to its end (at most `limit`).
inline ChildResult RunNavcal(const std::vector<std::string>& args, const std::filesystem::path& log,
                             std::chrono::duration<double> limit = std::chrono::seconds(300)) {
  return WaitChild(SpawnNavcal(args, log), limit);
}

/// The lines of `text` that start with `prefix`.
inline std::vector<std::string> LinesStartingWith(const std::string& text, const std::string& prefix) {
  std::vector<std::string> out;
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t end = text.find('\n', at);
    const std::string line = text.substr(at, end == std::string::npos ? std::string::npos : end - at);
    if (line.rfind(prefix, 0) == 0) out.push_back(line);
    if (end == std::string::npos) break;
    at = end + 1;
  }
  return out;
}

/// Makes `dir` with `make(dir)` once for every test process of this build (CTest runs each test
/// in a process of its own): kept in the build tree under tests/`cache`/`name`, stamped with the
/// navcal binary's time and size, made under a file lock so that parallel tests wait for one
/// another. False if make failed.
inline bool CachedOutput(const std::string& cache, const std::string& name,
                         const std::function<bool(const std::filesystem::path&)>& make, std::filesystem::path* dir) {
  namespace fs = std::filesystem;
  const fs::path base = fs::path(NAVCAL_BINARY_DIR) / "tests" / cache;
  fs::create_directories(base);
  *dir = base / name;
  const int lock = ::open((base / (name + ".lock")).c_str(), O_RDWR | O_CREAT, 0644);
  ::flock(lock, LOCK_EX);
  const std::string stamp = std::to_string(fs::last_write_time(NavcalBinary()).time_since_epoch().count()) + " " +
                            std::to_string(fs::file_size(NavcalBinary()));
  std::string old;
  std::getline(std::ifstream(*dir / "cache.stamp"), old);
  bool ok = old == stamp;
  if (!ok) {
    fs::remove_all(*dir);
    ok = make(*dir);
    if (ok) std::ofstream(*dir / "cache.stamp") << stamp << "\n";
  }
  ::flock(lock, LOCK_UN);
  ::close(lock);
  return ok;
}

}  // namespace navcal::test
