// End-to-end tests of `navcal track` and `navcal capture-points`: they run the navcal binary on a
// small recording made once per test binary by `navcal run scenarios/quick.yaml`, and on a
// synthetic calibration video built here.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <pty.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "core/base/csv.hpp"
#include "core/calibration/floor_to_pixel.hpp"
#include "core/io/recording.hpp"
#include "tests/tools/navcal_process.hpp"
#include "tests/tools/quick_run.hpp"
#include "tests/tools/temp_root.hpp"
#include "tools/io/calibration_file.hpp"
#include "tools/io/telemetry_sources.hpp"
#include "tools/pipeline/live_tracking.hpp"
#include "tools/synthetic/synthetic_led.hpp"

namespace navcal::tools {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kNavcal = std::string(NAVCAL_BINARY_DIR) + "/tools/navcal";

fs::path TestRoot() { return test::TestProcessDir("navcal_track_test"); }

std::string Quote(const std::string& s) { return "'" + s + "'"; }

/// Runs a shell command line; returns its exit status.
int Shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// Starts navcal with `args`, stdout and stderr into `log`; returns the child's pid.
pid_t Spawn(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(kNavcal.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(kNavcal.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

int Wait(pid_t pid, bool* signalled = nullptr) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (signalled) *signalled = WIFSIGNALED(status);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

nlohmann::json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

std::string Tail(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  const std::string text = s.str();
  return text.size() > 2000 ? text.substr(text.size() - 2000) : text;
}

/// The quick scenario's run with its video, shared by the build's tests (tests/tools/quick_run.hpp).
using QuickRun = test::CachedRun;

const QuickRun& Quick() {
  const QuickRun& run = test::CachedQuickRun(test::QuickVideo::kKept);
  if (!run.ok) ADD_FAILURE() << "navcal run failed:\n" << Tail(run.log);
  return run;
}

std::vector<std::string> TrackArgs(const QuickRun& q, const fs::path& out, bool realtime) {
  std::vector<std::string> args = {"track",
                                   "--video",
                                   q.video().string(),
                                   "--telemetry",
                                   "file:" + (q.recording() / "telemetry.log").string(),
                                   "--calib",
                                   q.calib().string(),
                                   "--out",
                                   out.string()};
  if (realtime) args.push_back("--realtime");
  return args;
}

double RelativeDifference(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-9); }

/// `track --video V --telemetry file:LOG` (the live code path, at full speed): the run's figures,
/// the overlay image written with --view-out, and a recording `evaluate` reads the same way.
class TrackVideoTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const QuickRun& q = Quick();
    if (!q.ok) return;
    const bool ok = test::CachedOutput(
        "track_test_cache", "track_video",
        [&q](const fs::path& dir) {
          auto args = TrackArgs(q, dir, false);
          args.push_back("--view-out");
          args.push_back((dir / "view.png").string());
          const fs::path log = TestRoot() / "track.log";
          const int status = Wait(Spawn(args, log));
          if (status != 0) ADD_FAILURE() << "navcal track failed:\n" << Tail(log);
          return status == 0;
        },
        &out_);
    status_ = ok ? 0 : 1;
  }
  static fs::path out_;
  static int status_;
};
fs::path TrackVideoTest::out_;
int TrackVideoTest::status_ = -1;

TEST_F(TrackVideoTest, ReproducesTheRunsDriftWithinTwoPercent) {
  ASSERT_TRUE(Quick().ok);
  ASSERT_EQ(status_, 0);
  const auto run = ReadJson(Quick().dir / "report.json")["drift"];
  const auto track = ReadJson(out_ / "report.json");
  // 2%: the bound. The path is the same code on the same frames and lines, so the
  // difference should be 0; any drift here means track and evaluate diverged.
  for (const char* key : {"rate_mm_per_m", "max_error_mm", "final_error_mm"}) {
    ASSERT_TRUE(track["drift"][key].is_number()) << key;
    EXPECT_LE(RelativeDifference(track["drift"][key].get<double>(), run[key].get<double>()), 0.02)
        << key << ": track " << track["drift"][key] << ", run " << run[key];
  }
  EXPECT_EQ(track["live"]["stopped_by"], "end");
  EXPECT_EQ(track["telemetry"]["bad_lines"], ReadJson(Quick().dir / "report.json")["telemetry"]["bad_lines"]);
  EXPECT_TRUE(fs::is_regular_file(out_ / "report.html"));
}

TEST_F(TrackVideoTest, ItsRecordingEvaluatesToTheSameReport) {
  ASSERT_TRUE(Quick().ok);
  ASSERT_EQ(status_, 0);
  const fs::path out = TestRoot() / "track_eval";
  ASSERT_EQ(Shell(Quote(kNavcal) + " evaluate --recording " + Quote(out_ / "recording") + " --calib " +
                  Quote(Quick().calib()) + " --out " + Quote(out) + " > /dev/null 2>&1"),
            0);
  auto a = ReadJson(out_ / "report.json");
  auto e = ReadJson(out / "report.json");
  // The same frames (lossless FFV1), times (microseconds) and lines: identical figures.
  EXPECT_EQ(a["camera"]["source"], "live");
  EXPECT_EQ(e["camera"]["source"], "video");
  a["camera"].erase("source");
  e["camera"].erase("source");
  EXPECT_EQ(a["drift"], e["drift"]);
  EXPECT_EQ(a["telemetry"], e["telemetry"]);
  EXPECT_EQ(a["camera"], e["camera"]);
  // A capture keeps its tracker's output beside the video: the same figures without re-detecting.
  const fs::path from_detections = TestRoot() / "track_eval_detections";
  ASSERT_EQ(Shell(Quote(kNavcal) + " evaluate --recording " + Quote(out_ / "recording") + " --calib " +
                  Quote(Quick().calib()) + " --camera-source detections --out " + Quote(from_detections) +
                  " > /dev/null 2>&1"),
            0);
  auto d = ReadJson(from_detections / "report.json");
  EXPECT_EQ(d["camera"]["source"], "detections");
  d["camera"].erase("source");
  EXPECT_EQ(a["drift"], d["drift"]);
  EXPECT_EQ(a["camera"], d["camera"]);
}

bool IsColour(const cv::Vec3b& p, int b, int g, int r) {
  // Pure overlay colours (lines are drawn without anti-aliasing): each channel within 40 levels.
  return std::abs(p[0] - b) <= 40 && std::abs(p[1] - g) <= 40 && std::abs(p[2] - r) <= 40;
}

/// Fraction of `expected` points with a pixel of the colour within `radius` px.
double Covered(const cv::Mat& image, const std::vector<Eigen::Vector2d>& expected, int radius, int b, int g, int r) {
  int hits = 0;
  for (const auto& e : expected) {
    bool hit = false;
    for (int dy = -radius; dy <= radius && !hit; ++dy) {
      for (int dx = -radius; dx <= radius && !hit; ++dx) {
        const int x = static_cast<int>(std::lround(e.x())) + dx, y = static_cast<int>(std::lround(e.y())) + dy;
        if (x >= 0 && y >= 0 && x < image.cols && y < image.rows && IsColour(image.at<cv::Vec3b>(y, x), b, g, r))
          hit = true;
      }
    }
    hits += hit ? 1 : 0;
  }
  return expected.empty() ? 0.0 : static_cast<double>(hits) / static_cast<double>(expected.size());
}

double SegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double u = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + u * ab - p).norm();
}

/// Fraction of the pixels of a colour that lie within `radius` px of the polyline `expected`.
double Explained(const cv::Mat& image, const std::vector<Eigen::Vector2d>& expected, double radius, int b, int g, int r,
                 int* count) {
  int total = 0, near = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      if (!IsColour(image.at<cv::Vec3b>(y, x), b, g, r)) continue;
      ++total;
      const Eigen::Vector2d p(x, y);
      for (std::size_t i = 0; i + 1 < expected.size(); ++i) {
        if (SegmentDistance(p, expected[i], expected[i + 1]) <= radius) {
          ++near;
          break;
        }
      }
    }
  }
  *count = total;
  return total == 0 ? 0.0 : static_cast<double>(near) / static_cast<double>(total);
}

TEST_F(TrackVideoTest, ViewOutShowsMarkerAndTrailsWhereTheDataSays) {
  ASSERT_TRUE(Quick().ok);
  ASSERT_EQ(status_, 0);
  const cv::Mat view = cv::imread((out_ / "view.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(view.empty());
  // Camera trail: the exact LED pixels of the simulation (truth.csv); detection is within
  // ~0.1 px of them and the trail is 3 px wide, so each lies within 2 px of a blue pixel.
  const core::RecordingReader recording(Quick().recording().string());
  std::vector<Eigen::Vector2d> led_px;
  for (const auto& row : recording.truth()) {
    if (row.led_px) led_px.emplace_back(*row.led_px, *row.led_py);
  }
  ASSERT_GT(led_px.size(), 100u);
  // 0.9: the trail starts at the first lock and the last frames may be covered by the marker ring.
  EXPECT_GE(Covered(view, led_px, 2, 255, 0, 0), 0.9);
  int blue = 0;
  // 3 px: half the trail width plus the detection error; text and outline are other colours.
  EXPECT_GE(Explained(view, led_px, 3.0, 255, 0, 0, &blue), 0.99);
  EXPECT_GT(blue, 300);

  // Odometry trail: the report's aligned odometry mapped back to pixels. The live alignment
  // (no latency correction) differs from the report's by a few mm along the path and about a
  // millimetre across it (~0.3 px at ~3 mm/px), so 3 px.
  const CalibrationFile calib = ReadCalibrationFile(Quick().calib().string());
  const auto odom = core::CsvTable::Read((out_ / "trajectory_odometry.csv").string());
  std::vector<Eigen::Vector2d> odom_px;
  Eigen::Vector2d guess = led_px.front();
  for (std::size_t row = 0; row < odom.rows(); ++row) {
    const Eigen::Vector2d floor(odom.Number(row, odom.RequireColumn("x_mm")) / 1000.0,
                                odom.Number(row, odom.RequireColumn("y_mm")) / 1000.0);
    const auto px = core::FloorToPixel(calib.model, floor, guess);
    ASSERT_TRUE(px) << "row " << row;
    odom_px.push_back(*px);
    guess = *px;
  }
  ASSERT_GT(odom_px.size(), 20u);
  EXPECT_GE(Covered(view, odom_px, 3, 0, 0, 255), 0.9);
  int red = 0;
  EXPECT_GE(Explained(view, odom_px, 4.0, 0, 0, 255, &red), 0.95);
  EXPECT_GT(red, 100);

  // The marker ring (radius 8 px) around the LED of the last frame.
  const Eigen::Vector2d last = led_px.back();
  int ring = 0, elsewhere = 0;
  for (int y = 0; y < view.rows; ++y) {
    for (int x = 0; x < view.cols; ++x) {
      if (!IsColour(view.at<cv::Vec3b>(y, x), 0, 255, 0)) continue;
      const double d = (Eigen::Vector2d(x, y) - last).norm();
      (d >= 6.0 && d <= 10.5 ? ring : elsewhere)++;
    }
  }
  EXPECT_GT(ring, 40);  // a 2 px ring of radius 8 has ~100 pixels; trails cover part of it
  EXPECT_EQ(elsewhere, 0);
}

TEST(LiveComparison, RecoversTheAlignmentAndTheDriftSlope) {
  // A straight drive at 0.3 m/s along floor x; the odometry frame sits at floor_from_odom and is
  // exact for the first 4 s (1.2 m: the alignment segment is 3 s), then drifts sideways by
  // k = 20 mm per metre. The camera is noise-free at 25 Hz, the odometry at 50 Hz between frames.
  const core::Pose2 floor_from_odom{0.5, 0.4, 0.3};
  const double speed = 0.3, k = 0.02, s_free = 1.2;
  LiveComparison live;
  double sum_se = 0, sum_ss = 0, last_e = 0;
  for (int i = 0; i <= 250; ++i) {
    const double t = 0.04 * i;
    live.AddCamera(t, Eigen::Vector2d(0.5 + speed * t, 0.5));
    for (const double to : {t + 0.01, t + 0.03}) {
      const double s = speed * to, e = k * std::max(0.0, s - s_free);
      const core::Pose2 in_floor{0.5 + s, 0.5 + e, 0.0};
      live.AddOdometry(to, floor_from_odom.Inverse() * in_floor);
      if (to <= 10.0) {                           // paired once a later frame exists: all but the last two
        const double path = speed * (to - 0.01);  // path length counts from the first paired sample
        sum_se += path * e;
        sum_ss += path * path;
        last_e = e;
      }
    }
  }
  ASSERT_TRUE(live.floor_from_odom());
  // Exact data: the fit recovers the pose to rounding (1e-9 m, 1e-9 rad).
  EXPECT_NEAR(live.floor_from_odom()->x_m, floor_from_odom.x_m, 1e-9);
  EXPECT_NEAR(live.floor_from_odom()->y_m, floor_from_odom.y_m, 1e-9);
  EXPECT_NEAR(live.floor_from_odom()->theta_rad, floor_from_odom.theta_rad, 1e-9);
  const LiveFigures& f = live.figures();
  ASSERT_TRUE(f.rate_m_per_m && f.error_m);
  // The same sums over the same pairs: equal to rounding.
  EXPECT_NEAR(*f.rate_m_per_m, sum_se / sum_ss, 1e-9);
  EXPECT_NEAR(*f.error_m, last_e, 1e-9);
  EXPECT_NEAR(f.distance_m, speed * (9.99 - 0.01), 1e-9);
  EXPECT_EQ(live.odometry_in_floor().size(), 500u);  // every odometry sample inside the camera's span
}

TEST(Track, SigintProducesACompleteReport) {
  const QuickRun& q = Quick();
  ASSERT_TRUE(q.ok);
  const fs::path out = TestRoot() / "sigint";
  const fs::path log = TestRoot() / "sigint.log";
  const pid_t pid = Spawn(TrackArgs(q, out, true), log);
  // 7 s of the ~10 s drive at its recorded pace: enough path for a drift rate (0.5 m) and a
  // latency estimate (5 s of overlap), and the run is still going when the signal comes.
  std::this_thread::sleep_for(7500ms);
  ::kill(pid, SIGINT);
  ASSERT_EQ(Wait(pid), 0) << Tail(log);
  const auto report = ReadJson(out / "report.json");
  EXPECT_EQ(report["live"]["stopped_by"], "signal");
  EXPECT_TRUE(report["drift"]["rate_mm_per_m"].is_number()) << report["drift"];
  // 0.5 m: the least path a drift rate needs; a sanitizer build tracks fewer frames in 7 s.
  EXPECT_GT(report["drift"]["distance_m"].get<double>(), 0.5);
  EXPECT_TRUE(fs::is_regular_file(out / "report.html"));
  EXPECT_TRUE(fs::is_regular_file(out / "recording" / "meta.yaml"));
  const std::string meta = Tail(out / "recording" / "meta.yaml");
  EXPECT_NE(meta.find("finished: true"), std::string::npos);
}

TEST(Track, SigkilledRunLeavesARecordingThatEvaluates) {
  const QuickRun& q = Quick();
  ASSERT_TRUE(q.ok);
  const fs::path out = TestRoot() / "sigkill";
  const fs::path log = TestRoot() / "sigkill.log";
  const pid_t pid = Spawn(TrackArgs(q, out, true), log);
  // Killed once frames.csv lists 5 s of frames (125 at 25 Hz), not at a moment of wall time: under
  // the sanitizers on a busy machine the start alone can take seconds, and evaluate needs 3 s of
  // track after the last ~1.5 s the video may hold back.
  const auto listed_lines = [&out] {
    std::ifstream in(out / "recording" / "frames.csv");
    return std::count(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>(), '\n');
  };
  const auto deadline = std::chrono::steady_clock::now() + 120s;
  while (listed_lines() < 1 + 125 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(20ms);
  ::kill(pid, SIGKILL);
  bool signalled = false;
  Wait(pid, &signalled);
  ASSERT_TRUE(signalled) << "track ended before it was killed:\n" << Tail(log);
  EXPECT_FALSE(fs::exists(out / "report.json"));
  const fs::path eval = TestRoot() / "sigkill_eval";
  const fs::path eval_log = TestRoot() / "sigkill_eval.log";
  ASSERT_EQ(Shell(Quote(kNavcal) + " evaluate --recording " + Quote(out / "recording") + " --calib " +
                  Quote(q.calib()) + " --out " + Quote(eval) + " > " + Quote(eval_log) + " 2>&1"),
            0)
      << Tail(eval_log);
  const auto report = ReadJson(eval / "report.json");
  // "Up to its last second": frames.csv and telemetry.log are flushed at least once a second;
  // the video container may hold back its last cluster (a few frames). So the evaluation must
  // see all but about 1.5 s (40 frames at 25 Hz) of the frames that frames.csv lists.
  const core::RecordingReader killed((out / "recording").string());
  const auto listed = static_cast<int>(killed.frames().size());
  EXPECT_GT(listed, 2 * 25);
  EXPECT_GE(report["camera"]["frames"].get<int>(), listed - 40) << report["camera"] << ", frames.csv " << listed;
  EXPECT_GT(report["telemetry"]["samples"].get<int>(), 2 * 50) << report["telemetry"];
}

TEST(Track, RealtimeVideoWithASerialLinkMatchesTheRun) {
  const QuickRun& q = Quick();
  ASSERT_TRUE(q.ok);
  // A pseudo-terminal pair opened here: the master plays the radio modem, track reads the slave.
  int master = -1, slave = -1;
  char name[256] = {};
  ASSERT_EQ(::openpty(&master, &slave, name, nullptr, nullptr), 0);
  termios tio{};
  ::tcgetattr(slave, &tio);
  ::cfmakeraw(&tio);
  ::tcsetattr(slave, TCSANOW, &tio);
  const fs::path out = TestRoot() / "serial";
  const fs::path log = TestRoot() / "serial.log";
  const pid_t pid =
      Spawn({"track", "--realtime", "--video", q.video().string(), "--telemetry",
             std::string("serial:") + name + ":115200", "--calib", q.calib().string(), "--out", out.string()},
            log);
  // Lines written before track has opened the port would wait in the pty and arrive in one
  // burst, late by however long the start took: start once it says it is waiting.
  for (int i = 0; i < 600 && Tail(log).find("waiting for telemetry") == std::string::npos; ++i)
    std::this_thread::sleep_for(50ms);
  ASSERT_NE(Tail(log).find("waiting for telemetry"), std::string::npos) << Tail(log);
  // The recorded lines at their recorded pace, as replay-telemetry sends them.
  TelemetrySourceConfig pace;
  pace.file_realtime = true;
  FileTelemetrySource replay(ParseTelemetryUri("file:" + (q.recording() / "telemetry.log").string()), pace);
  while (!replay.finished()) {
    const auto line = replay.Next(1000ms);
    if (!line || line->text.empty()) continue;
    const std::string bytes = line->text + "\n";
    ASSERT_EQ(::write(master, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  }
  const int status = Wait(pid);
  ::close(master);
  ::close(slave);
  ASSERT_EQ(status, 0) << Tail(log);
  const auto run = ReadJson(q.dir / "report.json");
  const auto track = ReadJson(out / "report.json");
  // 5%: the acceptance bound of the live serial check. Frames and lines are stamped with the
  // host clock as they come, so the clock fit and the latency differ slightly from the run's.
  EXPECT_LE(
      RelativeDifference(track["drift"]["rate_mm_per_m"].get<double>(), run["drift"]["rate_mm_per_m"].get<double>()),
      0.05)
      << track["drift"] << " vs " << run["drift"];
  // Every line crossed the link: the same count and the same bad lines as the recording.
  EXPECT_EQ(track["telemetry"]["lines"], run["telemetry"]["lines"]);
  EXPECT_EQ(track["telemetry"]["bad_lines"], run["telemetry"]["bad_lines"]);
  EXPECT_EQ(track["live"]["stopped_by"], "end");
}

// ---------------------------------------------------------------------------------------------
// capture-points on a synthetic calibration video: a marker holding still at known pixels.

struct CalibrationVideo {
  fs::path video;
  fs::path floor;
  std::vector<Eigen::Vector2d> still_px;
};

const CalibrationVideo& MakeCalibrationVideo() {
  static const CalibrationVideo v = [] {
    CalibrationVideo c;
    fs::create_directories(TestRoot() / "capture");  // the tests' outputs
    // Sub-pixel positions, 5 still periods of 1 s (25 frames) joined by 0.5 s moves (12 frames).
    c.still_px = {{100.3, 80.7}, {520.25, 90.4}, {310.6, 240.15}, {110.45, 400.8}, {530.7, 390.35}};
    fs::path dir;
    const bool ok = test::CachedOutput(
        "track_test_cache", "calibration_video",
        [&c](const fs::path& d) {
          fs::create_directories(d);
          cv::VideoWriter writer((d / "calibration.mkv").string(), cv::CAP_FFMPEG,
                                 cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 25.0, cv::Size(640, 480), false);
          if (!writer.isOpened()) return false;
          std::uint64_t seed = 1;
          auto frame = [&](const Eigen::Vector2d& p) {
            testing::SyntheticScene scene;
            scene.leds.push_back({p.x(), p.y(), 4.0, 200.0, testing::LedProfile::kGaussian});
            scene.seed = seed++;
            writer.write(testing::RenderScene(scene));
          };
          for (std::size_t i = 0; i < c.still_px.size(); ++i) {
            for (int k = 0; k < 25; ++k) frame(c.still_px[i]);
            if (i + 1 < c.still_px.size()) {
              for (int k = 1; k <= 12; ++k) frame(c.still_px[i] + (c.still_px[i + 1] - c.still_px[i]) * (k / 13.0));
            }
          }
          writer.release();
          std::ofstream(d / "floor.csv") << "x_mm,y_mm,id\n0,0,A\n1000,0,B\n500,500,C\n0,1000,D\n1000,1000,E\n";
          return true;
        },
        &dir);
    if (!ok) ADD_FAILURE() << "cannot write the calibration video (FFV1)";
    c.video = dir / "calibration.mkv";
    c.floor = dir / "floor.csv";
    return c;
  }();
  return v;
}

TEST(CapturePoints, AutoAfterReproducesTheStillPixels) {
  const CalibrationVideo& v = MakeCalibrationVideo();
  const fs::path out = TestRoot() / "capture" / "table_auto.csv";
  const fs::path log = TestRoot() / "capture" / "auto.log";
  ASSERT_EQ(Shell(Quote(kNavcal) + " capture-points --video " + Quote(v.video) + " --floor " + Quote(v.floor) +
                  " --out " + Quote(out) + " --frames 50 --auto-after 0.8 > " + Quote(log) + " 2>&1"),
            0)
      << Tail(log);
  const auto table = core::CsvTable::Read(out.string());
  ASSERT_EQ(table.header(), (std::vector<std::string>{"px", "py", "x_mm", "y_mm", "id", "pixel_sd_px"}));
  ASSERT_EQ(table.rows(), v.still_px.size());
  const std::vector<std::string> ids = {"A", "B", "C", "D", "E"};
  for (std::size_t i = 0; i < table.rows(); ++i) {
    // 0.1 px: the bound. A 4 px Gaussian LED with noise sigma 2 has a per-frame centroid
    // error of a few hundredths of a pixel, averaged over ~20 frames.
    EXPECT_NEAR(table.Number(i, 0), v.still_px[i].x(), 0.1) << ids[i];
    EXPECT_NEAR(table.Number(i, 1), v.still_px[i].y(), 0.1) << ids[i];
    EXPECT_EQ(table.Field(i, 4), ids[i]);
    EXPECT_LT(table.Number(i, 5), 0.2) << ids[i];  // a still marker: sd of a few hundredths
  }
  EXPECT_EQ(table.Number(2, 2), 500.0);
  EXPECT_EQ(table.Number(3, 3), 1000.0);
}

TEST(CapturePoints, InteractiveRefusesAMovingMarkerAndAsksAgain) {
  const CalibrationVideo& v = MakeCalibrationVideo();
  const fs::path dir = TestRoot() / "capture";
  std::ofstream(dir / "floor2.csv") << "x_mm,y_mm\n0,0\n1000,0\n";
  std::ofstream(dir / "enter.txt") << "\n\n\n";
  const fs::path out = dir / "table_interactive.csv";
  const fs::path log = dir / "interactive.log";
  // --frames 20: Enter 1 takes frames 0-19 (still at point 1), Enter 2 frames 20-39 (the move:
  // refused), Enter 3 frames 40-59 (still at point 2).
  ASSERT_EQ(
      Shell(Quote(kNavcal) + " capture-points --video " + Quote(v.video) + " --floor " + Quote(dir / "floor2.csv") +
            " --out " + Quote(out) + " --frames 20 < " + Quote(dir / "enter.txt") + " > " + Quote(log) + " 2>&1"),
      0)
      << Tail(log);
  EXPECT_NE(Tail(log).find("refused: marker moving"), std::string::npos) << Tail(log);
  const auto table = core::CsvTable::Read(out.string());
  ASSERT_EQ(table.rows(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(table.Number(i, 0), v.still_px[i].x(), 0.1);
    EXPECT_NEAR(table.Number(i, 1), v.still_px[i].y(), 0.1);
    EXPECT_EQ(table.Field(i, 4), std::to_string(i + 1));  // no id column: the row number
  }
}

TEST(CapturePoints, InteractiveRefusesAMissingMarker) {
  const fs::path dir = TestRoot() / "capture_missing";
  fs::create_directories(dir);
  // 10 frames with the marker, 10 without (covered), 10 with it again at the same place.
  const Eigen::Vector2d led(200.4, 150.6);
  {
    cv::VideoWriter writer((dir / "covered.mkv").string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'),
                           25.0, cv::Size(320, 240), false);
    ASSERT_TRUE(writer.isOpened());
    for (int i = 0; i < 30; ++i) {
      testing::SyntheticScene scene;
      scene.width = 320;
      scene.height = 240;
      if (i < 10 || i >= 20) scene.leds.push_back({led.x(), led.y(), 4.0, 200.0, testing::LedProfile::kGaussian});
      scene.seed = static_cast<std::uint64_t>(i + 1);
      writer.write(testing::RenderScene(scene));
    }
  }
  std::ofstream(dir / "floor.csv") << "x_mm,y_mm,id\n0,0,P\n100,0,Q\n";
  std::ofstream(dir / "enter.txt") << "\n\n\n";
  const fs::path log = dir / "log.txt";
  ASSERT_EQ(Shell(Quote(kNavcal) + " capture-points --video " + Quote(dir / "covered.mkv") + " --floor " +
                  Quote(dir / "floor.csv") + " --out " + Quote(dir / "table.csv") + " --frames 10 < " +
                  Quote(dir / "enter.txt") + " > " + Quote(log) + " 2>&1"),
            0)
      << Tail(log);
  EXPECT_NE(Tail(log).find("refused: marker missing in 10 of 10 frames"), std::string::npos) << Tail(log);
  const auto table = core::CsvTable::Read((dir / "table.csv").string());
  ASSERT_EQ(table.rows(), 2u);
  EXPECT_EQ(table.Field(1, 4), "Q");
  EXPECT_NEAR(table.Number(1, 0), led.x(), 0.1);  // frames 20-29, after the refusal
  EXPECT_NEAR(table.Number(1, 1), led.y(), 0.1);
}

TEST(CapturePoints, TooFewStillPeriodsIsBadInputAndWritesNothing) {
  const CalibrationVideo& v = MakeCalibrationVideo();
  const fs::path dir = TestRoot() / "capture";
  std::ofstream(dir / "floor7.csv") << "x_mm,y_mm\n0,0\n1,0\n2,0\n3,0\n4,0\n5,0\n6,0\n";
  const fs::path out = dir / "table_seven.csv";
  EXPECT_EQ(Shell(Quote(kNavcal) + " capture-points --video " + Quote(v.video) + " --floor " +
                  Quote(dir / "floor7.csv") + " --out " + Quote(out) + " --auto-after 0.8 > /dev/null 2>&1"),
            2);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace navcal::tools
