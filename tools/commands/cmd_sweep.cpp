// navcal sweep SWEEP.yaml --out DIR [--jobs N | --emit slurm [--partition P] [--array-throttle K]],
// navcal sweep-job SWEEP.yaml --index I --out DIR, navcal sweep-merge DIR: tuning sweeps
// (docs/sweeps.md).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <fmt/format.h>
#include <opencv2/core/utility.hpp>

#include "core/base/atomic_file.hpp"
#include "core/base/error.hpp"
#include "tools/commands/command.hpp"
#include "tools/report/run_report.hpp"
#include "tools/sweep/sweep_job.hpp"
#include "tools/sweep/sweep_results.hpp"
#include "tools/sweep/sweep_runner.hpp"
#include "tools/sweep/sweep_slurm.hpp"
#include "tools/sweep/sweep_spec.hpp"

namespace navcal::tools {
namespace {

namespace fs = std::filesystem;

struct SweepOptions {
  std::string sweep, out, emit, partition;
  int jobs = 0;
  int array_throttle = 0;
};

std::string Absolute(const std::string& path) { return fs::absolute(path).lexically_normal().string(); }

std::optional<std::string> ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// DIR/sweep.yaml: written when absent, and must be this sweep when present (results of two
// different sweeps never mix in one folder).
void FreezeInto(const SweepSpec& spec, const std::string& out) {
  if (fs::exists(out) && !fs::is_directory(out)) throw core::InputError(out + ": --out is a file, not a folder");
  const fs::path frozen = fs::path(out) / "sweep.yaml";
  const std::string text = FrozenSweepText(spec);
  if (const auto existing = ReadText(frozen)) {
    if (*existing == text) return;
    throw core::InputError(frozen.string() +
                           ": this folder holds another sweep (or the sweep or its base scenario changed); use another "
                           "--out");
  }
  core::WriteFileAtomic(frozen.string(), text);
}

std::string Missing(const SweepResults& results) {
  std::string ids;
  for (const std::string& id : results.missing_ids) ids += " " + id;
  return ids;
}

int RunSweep(const SweepOptions& o) {
  const SweepSpec original = LoadSweepSpec(o.sweep);
  const bool slurm = o.emit == "slurm";
  if (!slurm && (!o.partition.empty() || o.array_throttle > 0)) {
    throw core::InputError("--partition and --array-throttle need --emit slurm");
  }
  if (slurm && o.jobs > 0) throw core::InputError("--jobs runs the sweep here; --emit slurm runs nothing");
  for (const char c : o.partition) {
    if (std::isspace(static_cast<unsigned char>(c)) || c == '\'' || c == '"') {
      throw core::InputError("--partition '" + o.partition + "': not a partition name");
    }
  }
  const std::string out = Absolute(o.out);
  FreezeInto(original, out);
  const std::string frozen = (fs::path(out) / "sweep.yaml").string();
  const SweepSpec spec = LoadSweepSpec(frozen, false);
  if (slurm) {
    SlurmEmitConfig config;
    // The launcher's path when it started us (docs/architecture.md "Start-up"), else our own.
    const char* launcher = std::getenv("NAVCAL_LAUNCHER");
    config.navcal = launcher ? std::string(launcher) : fs::read_symlink("/proc/self/exe").string();
    config.sweep_file = frozen;
    config.out_dir = out;
    config.partition = o.partition;
    config.array_throttle = o.array_throttle;
    const std::string command = EmitSlurm(spec, config);
    std::cerr << fmt::format("navcal: {} jobs in {}/jobs.txt; after they ran: navcal sweep-merge {}\n", spec.JobCount(),
                             out, out);
    if (spec.JobCount() > 1000) std::cerr << "navcal: note: Slurm's default MaxArraySize is 1001 tasks\n";
    std::cout << command << "\n";
    return 0;
  }
  SweepPoolConfig config;
  config.sweep_file = frozen;
  config.out_dir = out;
  config.workers = o.jobs > 0 ? o.jobs : AvailableCpus();
  const SweepPoolOutcome outcome = RunSweepPool(spec, config);
  const SweepResults results = WriteSweepOutputs(spec, out);
  std::cout << fmt::format(
      "sweep {}: {} jobs, {} run now, {} already done, {} failed; {}/results.csv, {}/summary.html\n", spec.name,
      spec.JobCount(), outcome.ran, outcome.skipped, outcome.failed.size(), out, out);
  if (!results.missing_ids.empty()) {
    std::cout << fmt::format("missing {}:{}\n", results.missing_ids.size(), Missing(results));
    return 1;
  }
  return 0;
}

int RunSweepJobCommand(const std::string& sweep, std::size_t index, const std::string& out_arg) {
  const SweepSpec spec = LoadSweepSpec(sweep, false);
  if (index >= spec.JobCount()) {
    throw core::InputError(fmt::format("--index {}: the sweep {} has {} jobs (0..{})", index, sweep, spec.JobCount(),
                                       spec.JobCount() - 1));
  }
  const std::string out = Absolute(out_arg);
  FreezeInto(spec, out);
  // One job, one CPU: the pool and the Slurm array run as many jobs as there are cores.
  ::setenv("LP_NUM_THREADS", "1", 0);
  cv::setNumThreads(1);
  const SweepJob job = SweepJobAt(spec, index);
  const SweepJobResult result = RunSweepJob(spec, job, out);
  core::WriteFileAtomic(SweepJobFile(out, job.id), nlohmann::json(result).dump(2) + "\n");
  std::cout << fmt::format("job {}: {}, control RMS vs truth {} mm, detection rate {}, {:.2f} s\n", job.id,
                           result.status, FormatFigure(result.metrics.control_rms_truth_mm, "{:.3f}"),
                           FormatFigure(result.metrics.detection_rate, "{:.3f}"), result.timing.wall_s);
  return 0;
}

int RunSweepMerge(const std::string& dir_arg) {
  const std::string dir = Absolute(dir_arg);
  const fs::path frozen = fs::path(dir) / "sweep.yaml";
  if (!fs::is_regular_file(frozen))
    throw core::InputError(dir_arg + ": no sweep.yaml here (not a sweep's --out folder)");
  const SweepSpec spec = LoadSweepSpec(frozen.string(), false);
  const SweepResults results = WriteSweepOutputs(spec, dir);
  const std::size_t done = spec.JobCount() - results.missing_ids.size();
  std::cout << fmt::format("sweep {}: {} of {} jobs finished; {}/results.csv, {}/summary.html\n", spec.name, done,
                           spec.JobCount(), dir, dir);
  if (results.missing_ids.empty()) return 0;
  std::cout << fmt::format("missing {}:{}\n", results.missing_ids.size(), Missing(results));
  return 1;
}

}  // namespace

void AddSweepCommands(CLI::App& app, CommandRun* run) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* cmd = app.add_subcommand("sweep", Describe("sweep"));
  cmd->add_option("sweep", o->sweep, "sweep file (YAML, docs/sweeps.md)")->required();
  cmd->add_option("--out", o->out, "output folder: sweep.yaml, jobs/ID.json, results.csv, summary.html")->required();
  cmd->add_option("--jobs", o->jobs, "worker processes (default: the CPUs available)")->check(CLI::Range(1, 4096));
  cmd->add_option("--emit", o->emit, "run nothing; write DIR/jobs.txt and DIR/sweep.sbatch for")
      ->check(CLI::IsMember({"slurm"}));
  cmd->add_option("--partition", o->partition, "with --emit slurm: the Slurm partition");
  cmd->add_option("--array-throttle", o->array_throttle, "with --emit slurm: at most K array tasks at once")
      ->check(CLI::Range(1, 1000000));
  cmd->callback([o, run] { *run = [o] { return RunSweep(*o); }; });

  auto job = std::make_shared<std::tuple<std::string, std::size_t, std::string>>();
  CLI::App* jc = app.add_subcommand("sweep-job", Describe("sweep-job"));
  jc->add_option("sweep", std::get<0>(*job), "sweep file (YAML)")->required();
  jc->add_option("--index", std::get<1>(*job), "job index, 0..jobs-1")->required();
  jc->add_option("--out", std::get<2>(*job), "the sweep's output folder")->required();
  jc->callback([job, run] {
    *run = [job] { return RunSweepJobCommand(std::get<0>(*job), std::get<1>(*job), std::get<2>(*job)); };
  });

  auto dir = std::make_shared<std::string>();
  CLI::App* mc = app.add_subcommand("sweep-merge", Describe("sweep-merge"));
  mc->add_option("dir", *dir, "the sweep's output folder (holds sweep.yaml and jobs/)")->required();
  mc->callback([dir, run] { *run = [dir] { return RunSweepMerge(*dir); }; });
}

}  // namespace navcal::tools
