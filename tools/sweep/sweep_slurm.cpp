#include "tools/sweep/sweep_slurm.hpp"

#include <cctype>
#include <filesystem>

#include <fmt/format.h>

#include "core/base/atomic_file.hpp"
#include "core/base/error.hpp"

namespace navcal::tools {

std::string ShellQuote(const std::string& text) {
  bool plain = !text.empty();
  for (const char c : text) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && std::string("_./-+:=@%,").find(c) == std::string::npos)
      plain = false;
  }
  if (plain) return text;
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string EmitSlurm(const SweepSpec& spec, const SlurmEmitConfig& c) {
  namespace fs = std::filesystem;
  // #SBATCH lines take no shell quoting: the paths they hold must be plain words.
  for (const char ch : c.out_dir) {
    if (std::isspace(static_cast<unsigned char>(ch)) || ch == '\'' || ch == '"' || ch == '%') {
      throw core::InputError(c.out_dir + ": --out for --emit slurm must not contain spaces, quotes or '%'");
    }
  }
  const std::size_t n = spec.JobCount();
  std::string jobs;
  for (std::size_t i = 0; i < n; ++i) {
    jobs += ShellQuote(c.navcal) + " sweep-job " + ShellQuote(c.sweep_file) + " --index " + std::to_string(i) +
            " --out " + ShellQuote(c.out_dir) + "\n";
  }
  const fs::path dir(c.out_dir);
  fs::create_directories(dir / "logs");
  const std::string jobs_file = (dir / "jobs.txt").string();
  const std::string sbatch_file = (dir / "sweep.sbatch").string();
  std::string name = "navcal-sweep-";
  for (const char ch : spec.name) name += std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' ? ch : '_';
  std::string script = fmt::format(
      "#!/bin/bash\n"
      "# navcal sweep '{}': {} jobs as a Slurm job array; task T runs line T+1 of jobs.txt and writes\n"
      "# jobs/ID.json. Submit with `sbatch {}`, then collect with `navcal sweep-merge {}`.\n"
      "#SBATCH --job-name={}\n"
      "#SBATCH --array=0-{}{}\n"
      "#SBATCH --ntasks=1\n"
      "#SBATCH --cpus-per-task=1\n"
      "#SBATCH --output={}/logs/%A_%a.log\n",
      spec.name, n, sbatch_file, c.out_dir, name, n - 1,
      c.array_throttle > 0 ? fmt::format("%{}", c.array_throttle) : "", c.out_dir);
  if (!c.partition.empty()) script += "#SBATCH --partition=" + c.partition + "\n";
  script += fmt::format(
      "set -eu\n"
      "line=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" {})\n"
      "if [ -z \"$line\" ]; then echo \"no line $((SLURM_ARRAY_TASK_ID + 1)) in {}\" >&2; exit 1; fi\n"
      "eval \"exec $line\"\n",
      ShellQuote(jobs_file), jobs_file);
  core::WriteFileAtomic(jobs_file, jobs);
  core::WriteFileAtomic(sbatch_file, script);
  fs::permissions(sbatch_file, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                  fs::perm_options::add);
  return "sbatch " + ShellQuote(sbatch_file);
}

}  // namespace navcal::tools
