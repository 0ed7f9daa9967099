// End to end: `navcal sweep` with one and two workers, killed and resumed; `--emit slurm` run
// task by task and merged, partially and fully; bad sweep files. A tiny calibration-only sweep
// (a 320 x 240 camera, 6 reference points, 2 control points) keeps each job a fraction of a second.
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/tools/navcal_process.hpp"
#include "tests/tools/temp_root.hpp"

namespace navcal::tools {
namespace {

namespace fs = std::filesystem;

const std::string kNavcal = std::string(NAVCAL_BINARY_DIR) + "/tools/navcal";
constexpr int kJobs = 4;

fs::path Root() {
  static const fs::path root = test::FreshProcessDir("navcal_sweep_test");
  return root;
}

std::string Read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Result {
  int status = -1;
  std::string out, err;
};

Result Navcal(const std::string& args, const std::string& env = "") {
  static int n = 0;
  const fs::path out = Root() / ("cmd" + std::to_string(++n) + ".out"),
                 err = Root() / ("cmd" + std::to_string(n) + ".err");
  const int status =
      std::system((env + " " + kNavcal + " " + args + " >" + out.string() + " 2>" + err.string()).c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, Read(out), Read(err)};
}

int Lines(const std::string& text) {
  int n = 0;
  for (const char c : text) n += c == '\n';
  return n;
}

const char* kTinySweep =
    "name: tiny\n"
    "base:\n"
    "  seed: 3\n"
    "  camera: {width_px: 320, height_px: 240, fx_px: 380, fy_px: 380}\n"
    "  calibration: {reference_x_mm: [330, 1122, 1915], reference_y_mm: [472, 1259], control_points: 2, frames: 2}\n"
    "seed: 11\n"
    "seeds: 1\n"
    "axes:\n"
    "  detector.threshold: [auto, 200]\n"
    "  calibration.order: [1, auto]\n";

class Sweep : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::ofstream(Root() / "tiny.yaml") << kTinySweep;
    // The sweep on two workers, made once for every test process of the build (CachedOutput;
    // under the sanitizers it takes half a minute); the tests compare with it and never write in it.
    std::string err;
    const bool ok = test::CachedOutput(
        "sweep_test_cache", "two",
        [&err](const fs::path& dir) {
          const Result r = Navcal("sweep " + Sweep::File() + " --out " + dir.string() + " --jobs 2");
          err = r.err;
          return r.status == 0;
        },
        &Two());
    ASSERT_TRUE(ok) << err;
  }
  /// The folder of the sweep on two workers.
  static fs::path& Two() {
    static fs::path dir;
    return dir;
  }
  static void TearDownTestSuite() { fs::remove_all(Root()); }
  static std::string File() { return (Root() / "tiny.yaml").string(); }
  static std::string Csv(const std::string& dir) { return Read((dir == "two" ? Two() : Root() / dir) / "results.csv"); }
};

TEST_F(Sweep, WritesOneResultPerJobAndTheSummary) {
  const std::string csv = Csv("two");
  EXPECT_EQ(Lines(csv), kJobs + 1) << csv;
  EXPECT_TRUE(csv.starts_with("index,id,replicate,seed,detector.threshold,calibration.order,status,")) << csv;
  EXPECT_EQ(csv.find("wall"), std::string::npos) << "no wall-clock column";
  for (int i = 0; i < kJobs; ++i) EXPECT_TRUE(fs::exists(Two() / "jobs" / ("000" + std::to_string(i) + ".json")));
  const std::string html = Read(Two() / "summary.html");
  EXPECT_NE(html.find("Recommendation"), std::string::npos);
  EXPECT_NE(html.find("<svg"), std::string::npos) << "plots inline";
  EXPECT_NE(Read(Two() / "jobs/0000.json").find("\"wall_s\""), std::string::npos);
}

TEST_F(Sweep, OneWorkerGivesTheSameResultsAsTwo) {
  const Result r = Navcal("sweep " + File() + " --out " + (Root() / "one").string() + " --jobs 1");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(Csv("one"), Csv("two"));
}

TEST_F(Sweep, AKilledSweepResumesWithoutLosingOrRepeatingAJob) {
  const fs::path dir = Root() / "killed";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::setsid();  // its own process group: the pool and its workers die together
    const std::string log = (Root() / "killed.log").string();
    std::freopen(log.c_str(), "w", stdout);
    std::freopen(log.c_str(), "a", stderr);
    ::execl(kNavcal.c_str(), "navcal", "sweep", File().c_str(), "--out", dir.c_str(), "--jobs", "1", nullptr);
    ::_exit(127);
  }
  const auto count = [&dir] {
    int n = 0;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir / "jobs", ec)) n += e.path().extension() == ".json";
    return n;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (count() < 1 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ::kill(-pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the killed workers are gone
  std::map<std::string, std::pair<fs::file_time_type, std::string>> finished;
  for (const auto& e : fs::directory_iterator(dir / "jobs")) {
    if (e.path().extension() == ".json") finished[e.path().filename()] = {fs::last_write_time(e), Read(e.path())};
  }
  ASSERT_GE(finished.size(), 1u);
  ASSERT_LT(finished.size(), static_cast<std::size_t>(kJobs)) << "the sweep finished before it was killed";

  const Result r = Navcal("sweep " + File() + " --out " + dir.string() + " --jobs 2");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find(std::to_string(kJobs - finished.size()) + " run now, " + std::to_string(finished.size()) +
                       " already done"),
            std::string::npos)
      << r.out;
  for (const auto& [name, before] : finished) {
    EXPECT_EQ(fs::last_write_time(dir / "jobs" / name), before.first) << name << " was rewritten";
    EXPECT_EQ(Read(dir / "jobs" / name), before.second) << name;
  }
  EXPECT_EQ(Csv("killed"), Csv("two"));
}

TEST_F(Sweep, SlurmTasksRunOneByOneMergePartlyThenFully) {
  const fs::path dir = Root() / "slurm";
  const Result r =
      Navcal("sweep " + File() + " --out " + dir.string() + " --emit slurm --partition debug --array-throttle 2");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "sbatch " + (dir / "sweep.sbatch").string() + "\n");
  const std::string jobs = Read(dir / "jobs.txt");
  EXPECT_EQ(Lines(jobs), kJobs);
  EXPECT_TRUE(jobs.starts_with(kNavcal + " sweep-job " + (dir / "sweep.yaml").string() + " --index 0 --out " +
                               dir.string() + "\n"))
      << jobs;
  const std::string sbatch = Read(dir / "sweep.sbatch");
  EXPECT_NE(sbatch.find("#SBATCH --array=0-3%2\n"), std::string::npos) << sbatch;
  EXPECT_NE(sbatch.find("#SBATCH --partition=debug\n"), std::string::npos) << sbatch;
  EXPECT_NE(sbatch.find("#SBATCH --output=" + dir.string() + "/logs/"), std::string::npos) << sbatch;
  EXPECT_TRUE(fs::is_directory(dir / "logs"));
  EXPECT_FALSE(fs::exists(dir / "jobs")) << "emit runs nothing";

  // What the array's tasks do, here one after the other: tasks 0 and 2, later 1 and 3.
  for (const int task : {0, 2}) {
    const int status = std::system(("SLURM_ARRAY_TASK_ID=" + std::to_string(task) + " bash " +
                                    (dir / "sweep.sbatch").string() + " >/dev/null 2>&1")
                                       .c_str());
    ASSERT_EQ(status, 0) << "task " << task;
  }
  const Result partial = Navcal("sweep-merge " + dir.string());
  EXPECT_EQ(partial.status, 1) << partial.err;
  EXPECT_NE(partial.out.find("2 of 4 jobs finished"), std::string::npos) << partial.out;
  EXPECT_NE(partial.out.find("missing 2: 0001 0003"), std::string::npos) << partial.out;
  EXPECT_EQ(Lines(Csv("slurm")), 2 + 1);
  EXPECT_TRUE(fs::exists(dir / "summary.html"));

  for (const int task : {1, 3}) {
    ASSERT_EQ(std::system(("SLURM_ARRAY_TASK_ID=" + std::to_string(task) + " bash " + (dir / "sweep.sbatch").string() +
                           " >/dev/null 2>&1")
                              .c_str()),
              0);
  }
  const Result full = Navcal("sweep-merge " + dir.string());
  EXPECT_EQ(full.status, 0) << full.out << full.err;
  EXPECT_EQ(Csv("slurm"), Csv("two")) << "a merge gives the bytes of a local run";
}

TEST_F(Sweep, BadSweepFilesExitTwoWithOneLineAndWriteNothing) {
  const std::map<std::string, std::string> cases = {
      {"path", "base: {}\naxes:\n  camera.distortion.k1: [-0.1]\n"},
      {"range", "base: {}\naxes:\n  camera.k1: [-0.1, 7]\n"},
      {"syntax", "base: {}\naxes: {camera.k1: [-0.1]\n"},
      {"key", "base: {}\nseedz: 1\n"},
      {"scenario", "scenario: missing.yaml\n"},
      {"base", "base:\n  camera: {heigth_mm: 1}\n"},
  };
  for (const auto& [name, text] : cases) {
    const fs::path file = Root() / ("bad_" + name + ".yaml");
    std::ofstream(file) << text;
    const fs::path out = Root() / ("bad_" + name);
    const Result r = Navcal("sweep " + file.string() + " --out " + out.string());
    EXPECT_EQ(r.status, 2) << name << ": " << r.err;
    EXPECT_EQ(Lines(r.err), 1) << name << ": " << r.err;
    EXPECT_NE(r.err.find(name == "scenario" ? "missing.yaml" : file.filename().string()), std::string::npos)
        << name << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << name;
  }
  EXPECT_NE(Navcal("sweep " + (Root() / "bad_path.yaml").string() + " --out " + (Root() / "x").string())
                .err.find("camera.distortion"),
            std::string::npos);
  const fs::path two = Root() / "two_copy";  // a copy: a regression here must not damage the shared sweep
  fs::copy(Two(), two, fs::copy_options::recursive);
  const Result index = Navcal("sweep-job " + File() + " --index 4 --out " + two.string());
  EXPECT_EQ(index.status, 2);
  EXPECT_NE(index.err.find("--index 4"), std::string::npos) << index.err;
  EXPECT_EQ(Navcal("sweep-merge " + Root().string()).status, 2);
  EXPECT_EQ(Navcal("sweep " + File() + " --out " + (Root() / "x").string() + " --partition p").status, 2);
  std::string other_text = kTinySweep;
  other_text.replace(other_text.find("seed: 11"), 8, "seed: 12");
  std::ofstream(Root() / "other.yaml") << other_text;
  const Result other = Navcal("sweep " + (Root() / "other.yaml").string() + " --out " + two.string());
  EXPECT_EQ(other.status, 2) << "a folder of another sweep is refused";
}

}  // namespace
}  // namespace navcal::tools
