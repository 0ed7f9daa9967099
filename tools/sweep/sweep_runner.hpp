#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "tools/sweep/sweep_spec.hpp"

namespace navcal::tools {

/// How the local worker pool runs a sweep.
struct SweepPoolConfig {
  std::string sweep_file;  ///< the frozen DIR/sweep.yaml the workers read (absolute)
  std::string out_dir;     ///< DIR (absolute)
  int workers = 1;         ///< processes at a time; each is pinned to one CPU of this process's set
  bool progress = true;    ///< a progress bar with ETA when stderr is a terminal
};

/// What the pool did.
struct SweepPoolOutcome {
  std::size_t ran = 0;              ///< jobs run now (successful or not)
  std::size_t skipped = 0;          ///< jobs whose result was already there
  std::vector<std::string> failed;  ///< ids of jobs whose process failed; their log is DIR/logs/ID.log
};

/// Runs every job without a result in DIR/jobs/ as its own process (this binary's `sweep-job`,
/// single-threaded), `workers` at a time. Results are written by the jobs themselves, atomically,
/// so a killed sweep loses no finished job and a rerun repeats none. A worker's output goes to
/// DIR/logs/ID.log, removed when the job succeeds. Workers die with the pool.
SweepPoolOutcome RunSweepPool(const SweepSpec& spec, const SweepPoolConfig& config);

/// CPUs this process may run on (the default number of workers).
int AvailableCpus();

}  // namespace navcal::tools
