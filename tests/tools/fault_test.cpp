// Fault tests (docs/reliability.md, "Fault tests"): the navcal binary killed with SIGKILL at
// seeded random moments, run on a full disk (a small tmpfs), and fed a UDP flood on 127.0.0.1.
// Every child runs under a deadline: a hang fails the test instead of stalling it.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/socket.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "core/io/recording.hpp"
#include "core/telemetry/telemetry_log.hpp"
#include "core/telemetry/telemetry_protocol.hpp"
#include "tests/tools/navcal_process.hpp"
#include "tests/tools/quick_run.hpp"
#include "tests/tools/temp_root.hpp"
#include "tools/io/telemetry_sources.hpp"

namespace navcal::tools {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using test::ChildResult;
using test::ReadText;

using test::kSanitized;

fs::path Root() { return test::TestProcessDir("navcal_fault_test"); }

double SteadyNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

nlohmann::json ReadJson(const fs::path& path) { return nlohmann::json::parse(ReadText(path)); }

std::string Tail(const fs::path& path) {
  const std::string text = ReadText(path);
  return text.size() > 3000 ? text.substr(text.size() - 3000) : text;
}

/// `navcal run scenarios/quick.yaml --keep-video`, shared by the build's tests
/// (tests/tools/quick_run.hpp): the video and calibration that track replays, and the sizes of a
/// complete run's files for the disk-full tests.
const test::CachedRun& Quick() {
  const test::CachedRun& run = test::CachedQuickRun(test::QuickVideo::kKept);
  if (!run.ok) ADD_FAILURE() << "navcal run failed:\n" << Tail(run.log);
  return run;
}

/// Seeded random moments, one in each of `n` equal slices of [lo, hi] (so that they fall in every
/// phase of a run), to two decimals.
std::vector<double> Moments(std::uint32_t seed, int n, double lo, double hi) {
  std::mt19937 rng(seed);
  std::vector<double> out;
  const double slice = (hi - lo) / n;
  for (int i = 0; i < n; ++i)
    out.push_back(std::round((lo + slice * (i + std::generate_canonical<double, 32>(rng))) * 100.0) / 100.0);
  return out;
}

std::string MomentName(const ::testing::TestParamInfo<double>& info) {
  std::string s = fmt::format("At{:.2f}s", info.param);
  std::replace(s.begin(), s.end(), '.', 'p');
  return s;
}

std::string FractionName(const ::testing::TestParamInfo<double>& info) {
  return fmt::format("At{:.0f}PercentOfTheRun", 100.0 * info.param);
}

/// Every SVG under `dir`/plots is whole (ends with its closing tag).
void ExpectWholeSvgs(const fs::path& dir) {
  if (!fs::exists(dir / "plots")) return;
  for (const auto& entry : fs::directory_iterator(dir / "plots")) {
    if (entry.path().extension() != ".svg") continue;
    std::string text = ReadText(entry.path());
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
    EXPECT_TRUE(text.ends_with("</svg>")) << entry.path() << " is cut (" << text.size() << " bytes)";
  }
}

/// A report.json is there only for a run that wrote everything: the page, whole plots.
void ExpectReportOnlyWhenComplete(const fs::path& dir) {
  ExpectWholeSvgs(dir);
  if (!fs::exists(dir / "report.json")) return;
  EXPECT_NO_THROW(ReadJson(dir / "report.json")) << dir / "report.json";
  EXPECT_TRUE(fs::exists(dir / "report.html")) << "report.json without report.html in " << dir;
}

/// What a killed run left in its recording, and what `evaluate` made of it.
struct Leftover {
  bool recording = false;               ///< frames.csv and video.mkv exist
  int frames_listed = 0;                ///< rows of frames.csv (a cut last row dropped)
  int frames_decoded = 0;               ///< of those, frames the video gives back with their checksum
  double last_listed_t_s = NAN;         ///< frames.csv's last time
  double last_decoded_t_s = NAN;        ///< the last decodable frame's time
  double last_line_t_s = NAN;           ///< telemetry.log's last valid line, host time
  int evaluate_status = -1;             ///< 0 or 2
  std::string evaluate_message;         ///< its stderr
  std::optional<double> rate_mm_per_m;  ///< the evaluated drift
};

/// Reads the leftover recording and runs `navcal evaluate` on it: exit 0 with finite figures, or
/// exit 2 with one line; never a crash or a hang.
Leftover EvaluateLeftover(const fs::path& recording, const fs::path& calib, const fs::path& out, const fs::path& log) {
  Leftover l;
  l.recording = fs::exists(recording / "frames.csv") && fs::exists(recording / "video.mkv");
  if (l.recording) {
    try {
      const core::RecordingReader reader(recording.string());
      l.frames_listed = static_cast<int>(reader.frames().size());
      if (!reader.frames().empty()) l.last_listed_t_s = reader.frames().back().t_s;
      const auto frames = reader.OpenFrames();
      while (const auto frame = frames->Next()) {
        ++l.frames_decoded;
        l.last_decoded_t_s = frame->t_s;
      }
      const core::TelemetryLog telemetry = reader.ReadTelemetry();
      if (!telemetry.samples.empty()) l.last_line_t_s = telemetry.samples.back().host_time_s;
    } catch (const std::exception& e) {
      // What evaluate must refuse too; it is asked below.
      std::cout << "reading " << recording << ": " << e.what() << "\n";
    }
  }
  const ChildResult c = test::RunNavcal(
      {"evaluate", "--recording", recording.string(), "--calib", calib.string(), "--out", out.string()}, log, 120s);
  EXPECT_FALSE(c.timed_out) << "evaluate hung on " << recording;
  EXPECT_FALSE(c.signalled) << "evaluate died of signal " << c.signal << " on " << recording << ":\n" << Tail(log);
  l.evaluate_status = c.status;
  l.evaluate_message = ReadText(log);
  EXPECT_TRUE(c.status == 0 || c.status == 2) << "status " << c.status << ":\n" << l.evaluate_message;
  if (c.status == 0) {
    const auto report = ReadJson(out / "report.json");
    const auto& drift = report["drift"];
    EXPECT_TRUE(drift["rate_mm_per_m"].is_number()) << drift;
    for (const char* key : {"rate_mm_per_m", "distance_m", "max_error_mm"}) {
      if (drift[key].is_number()) {
        EXPECT_TRUE(std::isfinite(drift[key].get<double>())) << key;
      }
    }
    if (drift["rate_mm_per_m"].is_number()) l.rate_mm_per_m = drift["rate_mm_per_m"].get<double>();
    const std::string text = ReadText(out / "report.json");
    EXPECT_EQ(text.find("NaN"), std::string::npos);
    EXPECT_EQ(text.find("Infinity"), std::string::npos);
  } else if (c.status == 2) {
    // One line naming what is wrong (libavformat's own "File ended prematurely" on a video cut
    // inside a cluster is silenced by the video reader), and no report of the refused evaluation.
    const std::string& own = l.evaluate_message;
    EXPECT_EQ(std::count(own.begin(), own.end(), '\n'), 1) << own;
    EXPECT_EQ(own.rfind("navcal: ", 0), 0u) << own;
    EXPECT_FALSE(fs::exists(out / "report.json"));
  }
  return l;
}

std::string Seconds(double s) { return std::isfinite(s) ? fmt::format("{:.3f} s", s) : std::string("-"); }

// ---------------------------------------------------------------------------------------------
// kill -9 at seeded random moments

/// `navcal run scenarios/quick.yaml` (3-5 s here: the calibration, the drive at 4x real time, the
/// evaluation and the report) killed at moments between its start and its end, given as
/// fractions of the time the complete run took on this machine.
class RunKilled : public ::testing::TestWithParam<double> {};

TEST_P(RunKilled, LeavesARecordingThatEvaluatesOrIsRefused) {
  const test::CachedRun& q = Quick();
  ASSERT_TRUE(q.ok);
  const double moment = GetParam() * q.wall_s;
  const fs::path dir = Root() / fmt::format("run_killed_{:.2f}", moment);
  const fs::path log = Root() / fmt::format("run_killed_{:.2f}.log", moment);
  const pid_t pid = test::SpawnNavcal({"run", test::QuickScenario(), "--out", dir.string()}, log);
  std::this_thread::sleep_for(std::chrono::duration<double>(moment));
  ::kill(pid, SIGKILL);
  const ChildResult c = test::WaitChild(pid, 60s);
  ASSERT_FALSE(c.timed_out);
  if (!c.signalled) {  // it ended before the signal came: then it must have ended well
    EXPECT_EQ(c.status, 0) << Tail(log);
    EXPECT_TRUE(fs::exists(dir / "report.json"));
  }
  ExpectReportOnlyWhenComplete(dir);
  // The killed run's own calibration if it got that far (written whole or not at all), else the
  // complete run's: the same scenario and seed give the same one.
  const fs::path calib = fs::exists(dir / "calib.yaml") ? dir / "calib.yaml" : q.calib();
  const Leftover l = EvaluateLeftover(dir / "recording", calib, Root() / fmt::format("run_killed_{:.2f}_eval", moment),
                                      Root() / fmt::format("run_killed_{:.2f}_eval.log", moment));
  // The video holds back at most its open cluster (1 s of frames, 25) and the frame being written.
  if (l.recording) {
    EXPECT_GE(l.frames_decoded, l.frames_listed - 27) << l.frames_listed << " listed";
  }
  std::cout << fmt::format(
      "FAULT run killed at {:.2f} s ({}): recording {}, {} frames listed, {} decoded, last frame t {}, last line t {}; "
      "evaluate exit {}{}\n",
      moment, c.signalled ? "killed" : "had ended", l.recording ? "yes" : "no", l.frames_listed, l.frames_decoded,
      Seconds(l.last_listed_t_s), Seconds(l.last_line_t_s), l.evaluate_status,
      l.rate_mm_per_m ? fmt::format(", drift {:.3f} mm/m", *l.rate_mm_per_m)
                      : ": " + l.evaluate_message.substr(0, l.evaluate_message.find('\n')));
}

// Seed 16 (the number): five moments from 5 % of the run to a little past its end: in the
// calibration, the drive, the evaluation and the report, or after the end.
INSTANTIATE_TEST_SUITE_P(KillNine, RunKilled, ::testing::ValuesIn(Moments(16, 5, 0.05, 1.15)), FractionName);

/// `navcal track --realtime` on the quick run's video and telemetry (12.6 s at its recorded pace),
/// killed at moments inside it. Frames and lines are stamped with the host's steady clock, the
/// clock the kill moment is read from, so what is missing before the kill is measured directly.
class TrackKilled : public ::testing::TestWithParam<double> {};

/// A status line of track as the test saw it appear: the frame `frame_t_s` after the first had
/// been processed by `seen_s` (steady clock).
struct Progress {
  double seen_s = 0.0;
  double frame_t_s = 0.0;
};

/// Sleeps until `until_s` (steady clock), collecting the status lines as they appear in `log`.
std::vector<Progress> WatchStatus(const fs::path& log, double until_s) {
  std::vector<Progress> out;
  std::size_t done = 0;  // bytes of whole lines already read
  for (;;) {
    const std::string text = ReadText(log);
    const double now = SteadyNow();
    for (std::size_t end = text.find('\n', done); end != std::string::npos; end = text.find('\n', done)) {
      const std::string line = text.substr(done, end - done);
      if (line.rfind("track ", 0) == 0) out.push_back({now, std::atof(line.c_str() + 6)});
      done = end + 1;
    }
    if (now >= until_s) return out;
    std::this_thread::sleep_for(std::chrono::duration<double>(std::min(0.01, until_s - now)));
  }
}

TEST_P(TrackKilled, LosesAtMostHalfASecondAndEvaluatesOrIsRefused) {
  const test::CachedRun& q = Quick();
  ASSERT_TRUE(q.ok);
  const double moment = GetParam();
  const fs::path dir = Root() / fmt::format("track_killed_{:.2f}", moment);
  const fs::path log = Root() / fmt::format("track_killed_{:.2f}.log", moment);
  const double start_s = SteadyNow();
  const pid_t pid = test::SpawnNavcal(
      {"track", "--realtime", "--video", (q.recording() / "video.mkv").string(), "--telemetry",
       "file:" + (q.recording() / "telemetry.log").string(), "--calib", q.calib().string(), "--out", dir.string()},
      log);
  const std::vector<Progress> progress = WatchStatus(log, start_s + moment);
  const double kill_t_s = SteadyNow();
  ::kill(pid, SIGKILL);
  const ChildResult c = test::WaitChild(pid, 60s);
  ASSERT_FALSE(c.timed_out);
  ASSERT_TRUE(c.signalled) << "track ended before the kill:\n" << Tail(log);
  EXPECT_FALSE(fs::exists(dir / "report.json"));
  ExpectReportOnlyWhenComplete(dir);
  const Leftover l =
      EvaluateLeftover(dir / "recording", q.calib(), Root() / fmt::format("track_killed_{:.2f}_eval", moment),
                       Root() / fmt::format("track_killed_{:.2f}_eval.log", moment));
  double first_t_s = NAN;
  if (l.frames_listed > 0) first_t_s = core::RecordingReader((dir / "recording").string()).frames().front().t_s;
  // How far behind its frames' schedule the run was at its last status line (0 when it keeps up).
  const double lag_s = progress.empty() ? NAN : progress.back().seen_s - (first_t_s + progress.back().frame_t_s);
  std::cout << fmt::format(
      "FAULT track killed at {:.2f} s: {} frames listed, {} decoded; missing before the kill: frames.csv {}, video {}, "
      "telemetry.log {} (the run {} behind its schedule); evaluate exit {}{}\n",
      moment, l.frames_listed, l.frames_decoded, Seconds(kill_t_s - l.last_listed_t_s),
      Seconds(kill_t_s - l.last_decoded_t_s), Seconds(kill_t_s - l.last_line_t_s), Seconds(lag_s), l.evaluate_status,
      l.rate_mm_per_m ? fmt::format(", drift {:.3f} mm/m", *l.rate_mm_per_m)
                      : ": " + l.evaluate_message.substr(0, l.evaluate_message.find('\n')));
  // What the run had processed is on disk within half a second: the recording's text files and
  // video reach the kernel every 0.5 s (core::RecordingWriter), at the next frame after it is due.
  // So every frame a status line had reported processed 0.75 s before the kill is in frames.csv
  // and decodable from the video (whose last frame waits for the next: one frame period), and
  // telemetry.log holds the lines up to it (a line every 20 ms; 0.1 s allows a lost line or
  // four). 0.75 s: the 0.5 s, a frame period and the scheduling of a loaded 2-core machine; a
  // sanitizer build's frames take longer, so 1 s there. This holds however far the run lagged
  // behind its schedule: frames not processed yet are not lost by the kill.
  const double durable_s = kSanitized ? 1.0 : 0.75;
  for (const Progress& p : progress) {
    if (p.seen_s > kill_t_s - durable_s) continue;
    const double t = first_t_s + p.frame_t_s;
    EXPECT_LE(t, l.last_listed_t_s + 1e-6) << "a frame processed by " << kill_t_s - p.seen_s << " s before the kill";
    EXPECT_LE(t, l.last_decoded_t_s + 0.045) << "a frame processed by " << kill_t_s - p.seen_s << " s before the kill";
    EXPECT_GE(l.last_line_t_s, t - 0.1) << "lines up to a frame processed " << kill_t_s - p.seen_s << " s before";
  }
}

// Seed 16: five moments inside the 12.6 s replay.
INSTANTIATE_TEST_SUITE_P(KillNine, TrackKilled, ::testing::ValuesIn(Moments(16, 5, 0.5, 12.0)), MomentName);

// ---------------------------------------------------------------------------------------------
// disk full on a small tmpfs

/// A private mount namespace for this test process, so that its tmpfs mounts vanish with it and
/// nobody else sees them. Empty when mounting is not permitted: then the reason.
std::string PrivateMounts() {
  static const std::string reason = []() -> std::string {
    if (::unshare(CLONE_NEWNS) != 0) return std::string("unshare(CLONE_NEWNS): ") + std::strerror(errno);
    if (::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0)
      return std::string("mount --make-rprivate /: ") + std::strerror(errno);
    return {};
  }();
  return reason;
}

/// A tmpfs of `size_kb` at `dir` while it lives.
class SmallDisk {
 public:
  SmallDisk(const fs::path& dir, long size_kb) : dir_(dir) {
    fs::create_directories(dir);
    const std::string options = fmt::format("size={}k,mode=0755", size_kb);
    if (::mount("navcal_fault_test", dir.c_str(), "tmpfs", 0, options.c_str()) != 0)
      error_ = std::string("mount -t tmpfs: ") + std::strerror(errno);
  }
  ~SmallDisk() {
    if (error_.empty()) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  SmallDisk(const SmallDisk&) = delete;
  SmallDisk& operator=(const SmallDisk&) = delete;
  const std::string& error() const { return error_; }

 private:
  fs::path dir_;
  std::string error_;
};

constexpr long kPageKb = 4;  // tmpfs gives a file whole 4 KiB pages

long PagesKb(std::uintmax_t bytes) { return static_cast<long>((bytes + 4095) / 4096) * kPageKb; }

/// Where a full disk should stop a run: the file it should fill up, named as in the output folder.
/// "start": the first file of the recording, right after the calibration.
struct DiskStage {
  std::string name;
  std::string target;
};

void PrintTo(const DiskStage& stage, std::ostream* os) { *os << stage.name << " (" << stage.target << ")"; }

/// The files of `navcal run` in the order it writes them; "recording/" stands for the recording's
/// files, which grow together while the drive runs.
const std::vector<std::string> kWriteOrder = {"calib.yaml",
                                              "calibration/reference_points.csv",
                                              "calibration/control_points.csv",
                                              "recording/",
                                              "trajectory_camera.csv",
                                              "trajectory_camera.tum",
                                              "trajectory_odometry.csv",
                                              "trajectory_odometry.tum",
                                              "errors.csv",
                                              "plots/trajectories.gp",
                                              "plots/trajectories.svg",
                                              "plots/error_vs_distance.gp",
                                              "plots/error_vs_distance.svg",
                                              "plots/calibration_residuals.gp",
                                              "plots/calibration_residuals.svg",
                                              "plots/rms_by_order.gp",
                                              "plots/rms_by_order.svg",
                                              "plots/segments.gp",
                                              "plots/segments.svg",
                                              "report.html",
                                              "report.json"};

/// Whole pages of a file, or of every file of a folder.
long PagesKbOf(const fs::path& path) {
  if (!fs::is_directory(path)) return PagesKb(fs::file_size(path));
  long kb = 0;
  for (const auto& entry : fs::recursive_directory_iterator(path))
    if (entry.is_regular_file()) kb += PagesKb(entry.file_size());
  return kb;
}

/// The size a tmpfs needs so that a run fills it up in `target`, from the complete run's files:
/// whole pages of what is written before it, plus half of its own pages. "start": the first file
/// of the recording; "recording/video.mkv": halfway through the recording;
/// "recording/meta.yaml": its last rewrite, once the rest of the recording is whole.
long SizeToFillAt(const fs::path& complete, const std::string& target) {
  long before = 0;
  for (const std::string& name : kWriteOrder) {
    if (!fs::exists(complete / name)) {
      ADD_FAILURE() << complete / name << ": not written by the complete run (update kWriteOrder)";
      return -1;
    }
    const long pages = PagesKbOf(complete / name);
    if (name == "recording/") {
      if (target == "start") return before;
      if (target == "recording/video.mkv") return before + pages / 2 / kPageKb * kPageKb;
      if (target == "recording/meta.yaml") return before + pages;
    }
    if (name == target) return before + std::max(kPageKb, pages / 2 / kPageKb * kPageKb);
    before += pages;
  }
  return -1;
}

class RunOnAFullDisk : public ::testing::TestWithParam<DiskStage> {};

TEST_P(RunOnAFullDisk, FailsNamingTheFileAndLeavesNoCompleteLookingReport) {
  const test::CachedRun& q = Quick();
  ASSERT_TRUE(q.ok);
  const DiskStage& stage = GetParam();
  const long size_kb = SizeToFillAt(q.dir, stage.target);
  ASSERT_GT(size_kb, 0) << stage.target << " is not among the complete run's files";
  const std::string why = PrivateMounts();
  if (!why.empty()) GTEST_SKIP() << "no tmpfs can be mounted here (" << why << ")";
  const fs::path mount = Root() / ("disk_" + stage.name);
  const SmallDisk disk(mount, size_kb);
  if (!disk.error().empty()) GTEST_SKIP() << "no tmpfs can be mounted here (" << disk.error() << ")";
  const fs::path out = mount / "out";
  const fs::path log = Root() / ("disk_" + stage.name + ".log");
  const ChildResult c = test::RunNavcal({"run", test::QuickScenario(), "--out", out.string()}, log, 120s);
  ASSERT_FALSE(c.timed_out);
  ASSERT_FALSE(c.signalled) << "signal " << c.signal << ":\n" << Tail(log);
  // A full disk is not bad input: status 1, one error line naming the file with the reason.
  EXPECT_EQ(c.status, 1) << Tail(log);
  const auto errors = test::LinesStartingWith(ReadText(log), "navcal: error:");
  ASSERT_EQ(errors.size(), 1u) << ReadText(log);
  const std::string& message = errors.front();
  EXPECT_NE(message.find("No space left on device"), std::string::npos) << message;
  const std::size_t at = message.find(out.string() + "/");
  ASSERT_NE(at, std::string::npos) << "the message names no file of the output: " << message;
  const std::string rest = message.substr(at + out.string().size() + 1);
  const std::string file = rest.substr(0, rest.find(':'));
  int svgs = 0;
  if (fs::exists(out / "plots"))
    for (const auto& entry : fs::directory_iterator(out / "plots")) svgs += entry.path().extension() == ".svg";
  std::cout << fmt::format("FAULT disk full ({}, tmpfs of {} kB): exit {}, {}; left: {} whole SVGs, report.html {}\n",
                           stage.name, size_kb, c.status, message, svgs,
                           fs::exists(out / "report.html") ? "with its failure noted" : "none");
  // Nothing left looking complete: no report.json, no page without its failure noted, no cut SVG,
  // no temporary file; a recording the failure hit says it is not finished or that it failed.
  EXPECT_FALSE(fs::exists(out / "report.json")) << "report.json of a failed run (failed at " << file << ")";
  if (fs::exists(out / "report.html")) {
    EXPECT_NE(ReadText(out / "report.html").find("plot failed"), std::string::npos)
        << "report.html of a failed run without a word of its failure";
  }
  ExpectWholeSvgs(out);
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(out, ec); !ec && it != fs::recursive_directory_iterator(); ++it) {
    EXPECT_EQ(it->path().filename().string().find(".tmp."), std::string::npos) << it->path();
  }
  if (fs::exists(out / "recording/meta.yaml")) {
    const std::string meta = ReadText(out / "recording/meta.yaml");
    if (meta.find("finished: true") != std::string::npos && meta.find("failed: true") == std::string::npos) {
      // Closed whole before the disk filled: then the failure came after the recording.
      EXPECT_TRUE(file.rfind("recording/", 0) != 0 || file == "recording/meta.yaml") << file << "\n" << meta;
    }
  }
}

// From the first file of the recording to the last file of the report. Each size fills the disk
// halfway through its file in a complete run; the run's own order decides where it really stops.
INSTANTIATE_TEST_SUITE_P(DiskFull, RunOnAFullDisk,
                         ::testing::Values(DiskStage{"start", "start"}, DiskStage{"video", "recording/video.mkv"},
                                           DiskStage{"meta", "recording/meta.yaml"},
                                           DiskStage{"trajectory", "trajectory_odometry.tum"},
                                           DiskStage{"errors", "errors.csv"},
                                           DiskStage{"first_plot", "plots/trajectories.svg"},
                                           DiskStage{"later_plot", "plots/rms_by_order.svg"},
                                           DiskStage{"page", "report.html"}, DiskStage{"json", "report.json"}),
                         [](const ::testing::TestParamInfo<DiskStage>& p) { return p.param.name; });

// ---------------------------------------------------------------------------------------------
// a UDP flood on 127.0.0.1

/// A free UDP port on 127.0.0.1 (bound, read, released: track binds it a moment later).
std::uint16_t FreeUdpPort() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  ::close(fd);
  return ntohs(a.sin_port);
}

/// Datagrams the kernel dropped for the UDP socket bound to 127.0.0.1:`port` (its receive queue
/// was full), from /proc/net/udp; nullopt when no such socket is open.
std::optional<long> KernelDrops(std::uint16_t port) {
  std::istringstream table(ReadText("/proc/net/udp"));
  std::string line;
  std::getline(table, line);  // header
  const std::string local = fmt::format("0100007F:{:04X}", port);
  while (std::getline(table, line)) {
    std::istringstream fields(line);
    std::vector<std::string> f;
    for (std::string field; fields >> field;) f.push_back(field);
    if (f.size() >= 13 && f[1] == local) return std::stol(f.back());
  }
  return std::nullopt;
}

/// The telemetry rates ("telem N Hz") of track's status lines.
std::vector<double> StatusTelemetryHz(const std::string& log) {
  std::vector<double> out;
  for (const auto& line : test::LinesStartingWith(log, "track ")) {
    const std::size_t at = line.find("telem ");
    if (at != std::string::npos) out.push_back(std::atof(line.c_str() + at + 6));
  }
  return out;
}

TEST(UdpFlood, HostileDatagramsAreCountedNeverTakenAndMemoryStaysBounded) {
  const test::CachedRun& q = Quick();
  ASSERT_TRUE(q.ok);
  const std::uint16_t port = FreeUdpPort();
  const fs::path dir = Root() / "flood";
  const fs::path log = Root() / "flood.log";
  const pid_t pid =
      test::SpawnNavcal({"track", "--realtime", "--video", (q.recording() / "video.mkv").string(), "--telemetry",
                         fmt::format("udp:127.0.0.1:{}", port), "--calib", q.calib().string(), "--out", dir.string()},
                        log);
  for (int i = 0; i < 600 && ReadText(log).find("waiting for telemetry") == std::string::npos; ++i)
    std::this_thread::sleep_for(50ms);
  ASSERT_NE(ReadText(log).find("waiting for telemetry"), std::string::npos) << ReadText(log);

  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(port);
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const auto send = [&](const std::string& datagram) {
    ::sendto(fd, datagram.data(), datagram.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  };

  // One garbage datagram: it must not start the run (the video waits for a valid line).
  send("\x01\x02garbage$NAV,1,2,3*00");
  std::this_thread::sleep_for(1500ms);
  EXPECT_TRUE(test::LinesStartingWith(ReadText(log), "track ").empty()) << "a garbage datagram started the run:\n"
                                                                        << ReadText(log);

  // The recorded lines at their pace, and between them 50,000 hostile datagrams spread evenly:
  // garbage bytes (never a line end, so one bad line each), oversized datagrams (one "length"
  // error each), and lines that look valid with a wrong checksum.
  std::vector<core::ReceivedLine> valid;
  {
    FileTelemetrySource file(ParseTelemetryUri("file:" + (q.recording() / "telemetry.log").string()), {});
    while (!file.finished())
      if (auto line = file.Next(0ms)) valid.push_back(std::move(*line));
  }
  ASSERT_GT(valid.size(), 500u);
  const double span_s = valid.back().host_time_s - valid.front().host_time_s;
  constexpr int kHostile = 50000;
  std::mt19937 rng(16);
  int garbage = 0, garbage_long = 0, oversized = 0, bad_checksum = 0;
  const auto hostile = [&](const std::string& near_line) {
    const auto kind = rng() % 10;
    if (kind < 4) {  // garbage: 1..300 random bytes without CR or LF (beyond 200: too long a line)
      std::string g(1 + rng() % 300, '\0');
      garbage_long += g.size() > core::kMaxTelemetryLineLength;
      for (auto& ch : g) {
        ch = static_cast<char>(rng() % 256);
        if (ch == '\n' || ch == '\r') ch = '#';
      }
      ++garbage;
      send(g);
    } else if (kind < 6) {  // oversized: beyond the 4096-byte bound
      ++oversized;
      send(std::string(4097 + rng() % 5000, '$'));
    } else {  // a valid-looking line whose checksum does not match
      std::string line = near_line;
      const std::size_t star = line.rfind('*');
      const auto sum = std::stoul(line.substr(star + 1), nullptr, 16);
      line = line.substr(0, star + 1) + fmt::format("{:02X}", (sum ^ (1 + rng() % 255)) & 0xFF);
      ++bad_checksum;
      send(line);
    }
  };
  const double start = SteadyNow() + 0.05;
  const double first_valid_sent_s = start;
  std::size_t next_valid = 0;
  int sent_hostile = 0;
  while (next_valid < valid.size() || sent_hostile < kHostile) {
    const double valid_at =
        next_valid < valid.size() ? start + valid[next_valid].host_time_s - valid.front().host_time_s : INFINITY;
    const double hostile_at = sent_hostile < kHostile ? start + span_s * sent_hostile / kHostile : INFINITY;
    const double at = std::min(valid_at, hostile_at);
    while (SteadyNow() < at)
      std::this_thread::sleep_for(std::chrono::duration<double>(std::min(0.002, at - SteadyNow())));
    if (valid_at <= hostile_at) {
      send(valid[next_valid++].text);
    } else {
      hostile(valid[std::min(next_valid, valid.size() - 1)].text);
      ++sent_hostile;
    }
  }
  ::close(fd);
  std::this_thread::sleep_for(300ms);  // the reader empties the queue; track reads on until quiet 1 s
  const std::optional<long> dropped = KernelDrops(port);
  EXPECT_TRUE(dropped) << "no socket on 127.0.0.1:" << port;
  const long drops = dropped.value_or(0);
  const ChildResult c = test::WaitChild(pid, 90s);
  ASSERT_FALSE(c.timed_out);
  ASSERT_EQ(c.status, 0) << Tail(log);

  const auto report = ReadJson(dir / "report.json");
  const auto& t = report["telemetry"];
  std::cout << fmt::format(
      "FAULT udp flood: {} valid lines and {} hostile datagrams ({} garbage, {} oversized, {} bad checksums) plus 1 "
      "garbage before the start; report: samples {}, bad_lines {} {}; dropped by the kernel {}; max RSS {:.1f} MB; "
      "status telem Hz {}\n",
      valid.size(), kHostile, garbage, oversized, bad_checksum, t["samples"].get<int>(), t["bad_lines"].get<int>(),
      t["bad_by_kind"].dump(), drops, static_cast<double>(c.max_rss_kb) / 1024.0,
      fmt::join(StatusTelemetryHz(ReadText(log)), " "));
  // Every datagram is accounted for: a sample, a bad line, or one the kernel dropped because the
  // socket's queue was full (none on an idle machine; a few when the reader waits for the CPU).
  // A dropped datagram can be a valid line: then it is missing from the samples, never counted bad.
  const long samples = t["samples"].get<long>(), bad = t["bad_lines"].get<long>();
  const long n_valid = static_cast<long>(valid.size());
  EXPECT_EQ(samples + bad + drops, n_valid + kHostile + 1);
  EXPECT_GE(samples, n_valid - drops);
  EXPECT_LE(samples, n_valid);
  // 1 %: a few hundred datagrams while the reader waits for a loaded machine's CPU; a sanitizer
  // build's reader is several times slower, so 10 % there.
  EXPECT_LE(drops, (kHostile + 1) / (kSanitized ? 10 : 100)) << "too many datagrams dropped";
  const long checksum = t["bad_by_kind"]["checksum"].get<long>(), length = t["bad_by_kind"]["length"].get<long>();
  EXPECT_LE(checksum, bad_checksum);
  EXPECT_GE(checksum, bad_checksum - drops);
  EXPECT_LE(length, oversized + garbage_long);
  EXPECT_GE(length, oversized + garbage_long - drops);
  EXPECT_EQ(t["duplicates"].get<int>(), 0);
  // The drift of the flooded run is the run's (the same frames and valid lines).
  EXPECT_TRUE(report["drift"]["rate_mm_per_m"].is_number()) << report["drift"];
  // The run began with the first valid line, not with the garbage 1.5 s before it.
  const core::RecordingReader recording((dir / "recording").string());
  ASSERT_FALSE(recording.frames().empty());
  EXPECT_GE(recording.frames().front().t_s, first_valid_sent_s - 0.01);
  // The status line's rate is of samples (50 Hz from the robot), not of the ~4,000 datagrams a
  // second; 100: a second's window that catches a burst of late lines.
  const std::vector<double> hz = StatusTelemetryHz(ReadText(log));
  ASSERT_FALSE(hz.empty()) << ReadText(log);
  EXPECT_LE(*std::max_element(hz.begin(), hz.end()), 100.0) << fmt::format("{}", fmt::join(hz, " "));
  EXPECT_GE(*std::max_element(hz.begin(), hz.end()), 30.0) << fmt::format("{}", fmt::join(hz, " "));
  // Memory: the run without the flood peaks at about 200 MB (frames, tracker, the recording's
  // encoder); what the flood adds is the queue between two frames and the recording's buffer of
  // received lines, a few MB. 350 MB leaves room for the allocator and fails a leak of one copy
  // per datagram (50,000 x 4 KB = 200 MB). Sanitizer builds carry their shadow memory.
  if (!kSanitized) {
    EXPECT_LT(c.max_rss_kb, 350 * 1024);
  }
}

}  // namespace
}  // namespace navcal::tools
