#pragma once

#include <string>

#include "tools/sweep/sweep_spec.hpp"

namespace navcal::tools {

/// What the emitted Slurm job array asks for.
struct SlurmEmitConfig {
  std::string navcal;      ///< absolute path of the navcal binary the tasks run
  std::string sweep_file;  ///< the frozen DIR/sweep.yaml (absolute)
  std::string out_dir;     ///< DIR (absolute)
  std::string partition;   ///< `#SBATCH --partition`; empty: the cluster's default
  int array_throttle = 0;  ///< at most this many tasks at once (`--array=0-N%K`); 0: no limit
};

/// Writes DIR/jobs.txt (line I+1: the `navcal sweep-job` command of job I, absolute paths,
/// shell-quoted) and DIR/sweep.sbatch (a job array whose task T runs line T+1, one CPU each, logs
/// in DIR/logs/%A_%a.log), creates DIR/logs/, and returns the command that submits it.
std::string EmitSlurm(const SweepSpec& spec, const SlurmEmitConfig& config);

/// `text` as one word for a POSIX shell (single-quoted unless it needs no quoting).
std::string ShellQuote(const std::string& text);

}  // namespace navcal::tools
