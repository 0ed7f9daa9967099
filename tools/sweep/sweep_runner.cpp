#include "tools/sweep/sweep_runner.hpp"

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <stdexcept>
#include <thread>

#include <fcntl.h>
#include <sched.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include "tools/sweep/sweep_results.hpp"

namespace navcal::tools {
namespace {

using Clock = std::chrono::steady_clock;

std::vector<int> AllowedCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (::sched_getaffinity(0, sizeof set, &set) == 0) {
    for (int c = 0; c < CPU_SETSIZE; ++c) {
      if (CPU_ISSET(c, &set)) cpus.push_back(c);
    }
  }
  if (cpus.empty()) cpus.push_back(-1);  // unknown: do not pin
  return cpus;
}

std::string Duration(double s) {
  const long t = std::lround(s);
  return t >= 3600 ? fmt::format("{}:{:02}:{:02}", t / 3600, t / 60 % 60, t % 60)
                   : fmt::format("{}:{:02}", t / 60, t % 60);
}

std::string LastLine(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last;
}

class ProgressBar {
 public:
  ProgressBar(bool enabled, std::size_t total, std::size_t skipped)
      : enabled_(enabled && ::isatty(STDERR_FILENO)), total_(total), skipped_(skipped), start_(Clock::now()) {}
  ~ProgressBar() { Clear(); }
  void Show(std::size_t done_now, std::size_t running, std::size_t failed) {
    if (!enabled_) return;
    const std::size_t done = skipped_ + done_now;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    const std::size_t left = total_ - done;
    const std::string eta = done_now > 0 ? Duration(elapsed / static_cast<double>(done_now) * static_cast<double>(left))
                                         : std::string("--:--");
    constexpr int kWidth = 30;
    const int filled = total_ > 0 ? static_cast<int>(kWidth * done / total_) : kWidth;
    std::cerr << "\r\033[K[" << std::string(static_cast<std::size_t>(filled), '#')
              << std::string(static_cast<std::size_t>(kWidth - filled), '.') << "] "
              << fmt::format("{}/{} jobs, {} running{}, {} elapsed, ETA {}", done, total_, running,
                             failed ? fmt::format(", {} failed", failed) : "", Duration(elapsed), eta)
              << std::flush;
  }
  void Clear() {
    if (enabled_) std::cerr << "\r\033[K" << std::flush;
  }

 private:
  bool enabled_;
  std::size_t total_, skipped_;
  Clock::time_point start_;
};

// fork + exec of this very binary; only async-signal-safe calls between the two.
pid_t StartWorker(const SweepPoolConfig& c, const SweepJob& job, int cpu, const std::string& log) {
  std::vector<std::string> args = {"navcal", "sweep-job", c.sweep_file, "--index", std::to_string(job.index),
                                   "--out",  c.out_dir};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("sweep: fork: ") + std::strerror(errno));
  if (pid > 0) return pid;
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (::getppid() != parent) ::_exit(1);
  if (cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    ::sched_setaffinity(0, sizeof set, &set);
  }
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int null = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (fd >= 0) {
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
  }
  if (null >= 0) ::dup2(null, STDIN_FILENO);
  ::execv("/proc/self/exe", argv.data());
  ::_exit(127);
}

}  // namespace

int AvailableCpus() {
  const std::vector<int> cpus = AllowedCpus();
  return cpus.front() < 0 ? static_cast<int>(std::max(1u, std::thread::hardware_concurrency()))
                          : static_cast<int>(cpus.size());
}

SweepPoolOutcome RunSweepPool(const SweepSpec& spec, const SweepPoolConfig& c) {
  namespace fs = std::filesystem;
  SweepPoolOutcome outcome;
  std::vector<SweepJob> todo;
  for (std::size_t i = 0; i < spec.JobCount(); ++i) {
    SweepJob job = SweepJobAt(spec, i);
    if (ReadJobResult(c.out_dir, job)) {
      ++outcome.skipped;
    } else {
      todo.push_back(std::move(job));
    }
  }
  const fs::path logs = fs::path(c.out_dir) / "logs";
  fs::create_directories(logs);
  fs::create_directories(fs::path(c.out_dir) / "jobs");
  const std::vector<int> cpus = AllowedCpus();
  struct Running {
    const SweepJob* job;
    std::size_t slot;
  };
  std::map<pid_t, Running> running;
  std::vector<bool> busy(static_cast<std::size_t>(std::max(1, c.workers)), false);
  ProgressBar bar(c.progress, spec.JobCount(), outcome.skipped);
  std::size_t next = 0;
  bar.Show(0, 0, 0);
  while (next < todo.size() || !running.empty()) {
    while (running.size() < busy.size() && next < todo.size()) {
      const std::size_t slot = static_cast<std::size_t>(std::find(busy.begin(), busy.end(), false) - busy.begin());
      const SweepJob& job = todo[next++];
      const pid_t pid = StartWorker(c, job, cpus[slot % cpus.size()], (logs / (job.id + ".log")).string());
      busy[slot] = true;
      running[pid] = {&job, slot};
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid == 0 || (pid < 0 && errno == EINTR)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      bar.Show(outcome.ran, running.size(), outcome.failed.size());
      continue;
    }
    if (pid < 0) throw std::runtime_error(std::string("sweep: waitpid: ") + std::strerror(errno));
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const SweepJob& job = *it->second.job;
    busy[it->second.slot] = false;
    running.erase(it);
    ++outcome.ran;
    const std::string log = (logs / (job.id + ".log")).string();
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0 && ReadJobResult(c.out_dir, job);
    if (ok) {
      std::error_code ec;
      fs::remove(log, ec);
    } else {
      outcome.failed.push_back(job.id);
      const std::string how = WIFEXITED(status) ? fmt::format("exit status {}", WEXITSTATUS(status))
                                                : fmt::format("signal {}", WTERMSIG(status));
      bar.Clear();
      std::cerr << "navcal: sweep: job " << job.id << " failed (" << how << "): " << LastLine(log) << " (log: " << log
                << ")\n";
    }
    bar.Show(outcome.ran, running.size(), outcome.failed.size());
  }
  return outcome;
}

}  // namespace navcal::tools
