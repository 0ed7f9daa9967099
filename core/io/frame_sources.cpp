#include "core/io/frame_sources.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

#include <glob.h>

#include <opencv2/imgcodecs.hpp>

extern "C" {
#include <libavutil/log.h>
}

#include "core/base/csv.hpp"
#include "core/base/error.hpp"

namespace navcal::core {
namespace {

bool IsIndex(const std::string& s) {
  return !s.empty() && s.size() < 6 && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

std::string Number(double v) {
  std::string s = std::to_string(v);
  s.erase(s.find_last_not_of('0') + 1);
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

}  // namespace

std::unordered_map<std::int64_t, double> ReadFrameTimes(const std::string& path) {
  const auto table = CsvTable::Read(path);
  const auto frame_col = table.RequireColumn("frame");
  const auto t_col = table.RequireColumn("t_s");
  std::unordered_map<std::int64_t, double> times;
  for (std::size_t row = 0; row < table.rows(); ++row) {
    const double frame = table.Number(row, frame_col);
    if (frame < 0 || frame != std::floor(frame)) {
      throw InputError(path + ":" + std::to_string(table.LineOf(row)) + ": column 'frame': '" +
                       table.Field(row, frame_col) + "' is not a frame index");
    }
    if (!times.emplace(static_cast<std::int64_t>(frame), table.Number(row, t_col)).second) {
      throw InputError(path + ":" + std::to_string(table.LineOf(row)) + ": frame " + table.Field(row, frame_col) +
                       " appears twice");
    }
  }
  return times;
}

bool OpenVideoCapture(cv::VideoCapture& capture, const std::string& path) {
  const bool opened = capture.open(path, cv::CAP_FFMPEG) && capture.isOpened();
  // After the open: OpenCV sets FFmpeg's log level (AV_LOG_ERROR) when its backend starts, and
  // its log callback honours the level.
  av_log_set_level(AV_LOG_QUIET);
  return opened;
}

VideoFileSource::VideoFileSource(VideoFileConfig config) : config_(std::move(config)) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(config_.path, ec)) throw InputError("video " + config_.path + ": no such file");
  // FFmpeg only: the same decoder everywhere (recordings are FFV1 or FFVHUFF).
  if (!OpenVideoCapture(capture_, config_.path)) {
    throw InputError("video " + config_.path + ": cannot open (not a video, or no decoder for it)");
  }
  const double file_fps = capture_.get(cv::CAP_PROP_FPS);
  fps_ = config_.fps > 0 ? config_.fps : (std::isfinite(file_fps) && file_fps > 0 ? file_fps : 25.0);
  const double count = capture_.get(cv::CAP_PROP_FRAME_COUNT);
  frame_count_ = std::isfinite(count) && count > 0 ? static_cast<std::int64_t>(count) : 0;
  std::string times = config_.frames_csv;
  if (times.empty()) {
    const auto beside = fs::path(config_.path).parent_path() / "frames.csv";
    if (fs::is_regular_file(beside, ec)) times = beside.string();
  }
  if (!times.empty()) {
    times_ = ReadFrameTimes(times);
    times_source_ = times;
  }
}

std::optional<Frame> VideoFileSource::Next() {
  int failures = 0;
  while (true) {
    Frame frame;
    const bool ok = capture_.read(frame.image) && !frame.image.empty();
    if (!ok) {
      // A failed read before the reported end is a corrupt frame: skip it, keep its index.
      if (frame_count_ > 0 && index_ < frame_count_ - 1 && ++failures <= config_.max_failed_reads) {
        ++corrupt_;
        ++index_;
        continue;
      }
      return std::nullopt;
    }
    frame.index = index_++;
    if (!times_.empty()) {
      const auto it = times_.find(frame.index);
      if (it == times_.end()) {
        throw InputError(times_source_ + ": no time for frame " + std::to_string(frame.index) + " of " + config_.path);
      }
      frame.t_s = it->second;
    } else {
      frame.t_s = static_cast<double>(frame.index) / fps_;
    }
    return frame;
  }
}

CameraSource::CameraSource(CameraConfig config) : config_(std::move(config)) {
  const std::string name = "camera " + config_.device;
  std::error_code ec;
  if (!IsIndex(config_.device) && !std::filesystem::exists(config_.device, ec)) {
    throw InputError(name + ": no such device");
  }
  const bool opened =
      IsIndex(config_.device) ? capture_.open(std::stoi(config_.device)) : capture_.open(config_.device);
  if (!opened || !capture_.isOpened()) throw InputError(name + ": cannot open (no such device, or it is busy)");
  auto request = [&](int prop, double value, const std::string& what, bool compare) {
    const bool taken = capture_.set(prop, value);
    const double got = capture_.get(prop);
    if (!taken || (compare && std::abs(got - value) > 1e-6 * std::max(1.0, std::abs(value)))) {
      warnings_.push_back(name + ": " + what + " " + Number(value) + " not supported by the backend (got " +
                          Number(got) + ")");
    }
  };
  if (config_.width_px > 0) request(cv::CAP_PROP_FRAME_WIDTH, config_.width_px, "width", true);
  if (config_.height_px > 0) request(cv::CAP_PROP_FRAME_HEIGHT, config_.height_px, "height", true);
  if (config_.fps > 0) request(cv::CAP_PROP_FPS, config_.fps, "fps", true);
  if (config_.exposure) {
    // V4L2: 1 = manual exposure; other backends ignore or reject it, which the exposure check shows.
    capture_.set(cv::CAP_PROP_AUTO_EXPOSURE, 1);
    request(cv::CAP_PROP_EXPOSURE, *config_.exposure, "exposure", false);
  }
  if (config_.gain) request(cv::CAP_PROP_GAIN, *config_.gain, "gain", false);
  start_ = std::chrono::steady_clock::now();
}

std::optional<Frame> CameraSource::Next() {
  if (config_.max_frames > 0 && index_ >= config_.max_frames) return std::nullopt;
  for (int failures = 0; failures <= config_.max_failed_reads; ++failures) {
    Frame frame;
    if (capture_.read(frame.image) && !frame.image.empty()) {
      frame.t_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
      frame.index = index_++;
      return frame;
    }
    ++corrupt_;
  }
  return std::nullopt;  // the device stopped delivering
}

ImageSequenceSource::ImageSequenceSource(ImageSequenceConfig config) : config_(std::move(config)) {
  if (!(config_.fps > 0)) throw InputError("images: fps must be > 0, got " + Number(config_.fps));
  glob_t found{};
  const int rc = ::glob(config_.pattern.c_str(), 0, nullptr, &found);
  if (rc == 0) {
    for (std::size_t i = 0; i < found.gl_pathc; ++i) files_.emplace_back(found.gl_pathv[i]);
  }
  ::globfree(&found);
  std::error_code ec;
  std::erase_if(files_, [&](const std::string& f) { return !std::filesystem::is_regular_file(f, ec); });
  std::sort(files_.begin(), files_.end());
  if (files_.empty()) throw InputError("images '" + config_.pattern + "': no files match");
}

std::optional<Frame> ImageSequenceSource::Next() {
  while (next_ < files_.size()) {
    const std::size_t i = next_++;
    Frame frame;
    frame.image = cv::imread(files_[i], cv::IMREAD_UNCHANGED);
    if (frame.image.empty()) {
      ++corrupt_;
      continue;
    }
    frame.index = static_cast<std::int64_t>(i);
    frame.t_s = static_cast<double>(i) / config_.fps;
    return frame;
  }
  return std::nullopt;
}

}  // namespace navcal::core
