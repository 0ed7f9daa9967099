#include "core/io/recording.hpp"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "core/base/atomic_file.hpp"
#include "core/base/csv.hpp"
#include "core/base/error.hpp"

namespace navcal::core {
namespace {

constexpr double kFlushIntervalS = 0.5;

double NowS() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

std::FILE* OpenText(const std::string& path, const char* header) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot create " + path);
  std::fputs(header, f);
  return f;
}

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}

// Complete lines of a text file: a last line without its line end was cut by a kill and is
// dropped. The header line is returned first.
std::vector<std::string> CompleteLines(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) break;  // truncated last line
    std::string line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
    start = end + 1;
  }
  return lines;
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return fields;
}

double Number(const std::string& field, const std::string& path, std::size_t line) {
  const auto v = ParseFiniteDouble(field);
  if (!v) throw InputError(path + ":" + std::to_string(line) + ": '" + field + "' is not a finite number");
  return *v;
}

class RecordingFrames final : public FrameSource {
 public:
  RecordingFrames(const std::string& video, std::vector<FrameTiming> frames)
      : capture_(video, cv::CAP_FFMPEG), frames_(std::move(frames)), name_(video) {
    if (!capture_.isOpened()) throw InputError(video + ": cannot open the video");
  }
  std::optional<Frame> Next() override {
    if (next_ >= frames_.size()) return std::nullopt;
    cv::Mat image;
    if (!capture_.read(image) || image.empty()) return std::nullopt;  // video shorter: a killed run
    Frame frame;
    if (image.channels() == 3) {
      cv::cvtColor(image, frame.image, cv::COLOR_BGR2GRAY);
    } else {
      frame.image = image;
    }
    frame.t_s = frames_[next_].t_s;
    frame.index = frames_[next_].frame;
    ++next_;
    return frame;
  }
  std::string Describe() const override { return name_; }

 private:
  cv::VideoCapture capture_;
  std::vector<FrameTiming> frames_;
  std::size_t next_ = 0;
  std::string name_;
};

}  // namespace

RecordingWriter::RecordingWriter(const std::string& dir, const RecordingMeta& meta) : dir_(dir), meta_(meta) {
  std::filesystem::create_directories(dir);
  // Both codecs are lossless and keep GRAY8, so frames read back exactly.
  video_ = std::make_unique<LosslessVideoWriter>(dir + "/video.mkv", meta.width_px, meta.height_px, meta.fps,
                                                 meta.video_codec);
  frames_csv_ = OpenText(dir + "/frames.csv", "frame,t_s,exposure_s\n");
  if (meta.simulated) truth_csv_ = OpenText(dir + "/truth.csv", "frame,t_s,robot,x_mm,y_mm,theta_rad,led_px,led_py\n");
  TelemetryLogWriterConfig log_config;
  log_config.flush_interval_s = kFlushIntervalS;
  telemetry_ = std::make_unique<TelemetryLogWriter>(dir + "/telemetry.log", log_config);
  WriteMeta(false);
  last_flush_s_ = NowS();
}

RecordingWriter::~RecordingWriter() {
  try {
    Close();
  } catch (...) {
    // A destructor must not throw; Close() reports errors when called explicitly.
  }
}

void RecordingWriter::WriteMeta(bool finished) const {
  std::ostringstream out;
  out << "# navcal recording (docs/camera.md)\n";
  out << "navcal_version: " << Quote(meta_.navcal_version) << "\n";
  out << "camera: " << Quote(meta_.camera) << "\n";
  out << "scenario: " << Quote(meta_.scenario) << "\n";
  out << "simulated: " << (meta_.simulated ? "true" : "false") << "\n";
  out << "width_px: " << meta_.width_px << "\n";
  out << "height_px: " << meta_.height_px << "\n";
  out << "fps: " << meta_.fps << "\n";
  out << "video: \"video.mkv\"  # lossless, 8-bit grey\n";
  out << "video_codec: " << Quote(VideoCodecName(meta_.video_codec)) << "\n";
  for (const auto& [key, value] : meta_.extra) out << key << ": " << Quote(value) << "\n";
  out << "finished: " << (finished ? "true" : "false") << "\n";
  if (finished) out << "frames: " << frames_ << "\n";
  WriteFileAtomic(dir_ + "/meta.yaml", out.str());
}

std::int64_t RecordingWriter::AddFrame(const cv::Mat& image, double t_s, double exposure_s) {
  if (closed_) throw std::logic_error("RecordingWriter: frame after Close()");
  if (image.cols != meta_.width_px || image.rows != meta_.height_px) {
    throw std::runtime_error("RecordingWriter: frame size differs from the recording's");
  }
  cv::Mat grey = image;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  if (grey.type() != CV_8UC1) throw std::runtime_error("RecordingWriter: frames must be 8-bit");
  video_->Write(grey);
  std::fprintf(frames_csv_, "%lld,%.6f,%.6f\n", static_cast<long long>(frames_), t_s, exposure_s);
  FlushIfDue();
  return frames_++;
}

void RecordingWriter::AddTelemetry(const ReceivedLine& line) {
  telemetry_->Append(line);
  FlushIfDue();
}

void RecordingWriter::AddTruth(const TruthRow& r) {
  if (truth_csv_ == nullptr) throw std::logic_error("RecordingWriter: truth rows need a simulated recording");
  std::fprintf(truth_csv_, "%lld,%.6f,%d,%.4f,%.4f,%.6f,", static_cast<long long>(r.frame), r.t_s, r.robot, r.x_mm,
               r.y_mm, r.theta_rad);
  if (r.led_px && r.led_py) {
    std::fprintf(truth_csv_, "%.4f,%.4f\n", *r.led_px, *r.led_py);
  } else {
    std::fputs(",\n", truth_csv_);
  }
  FlushIfDue();
}

void RecordingWriter::FlushIfDue() {
  if (NowS() - last_flush_s_ >= kFlushIntervalS) Flush();
}

void RecordingWriter::Flush() {
  if (video_) video_->Flush();
  if (frames_csv_ != nullptr) std::fflush(frames_csv_);
  if (truth_csv_ != nullptr) std::fflush(truth_csv_);
  if (telemetry_) telemetry_->Flush();
  last_flush_s_ = NowS();
}

void RecordingWriter::Close() {
  if (closed_) return;
  closed_ = true;
  video_->Close();
  Flush();
  const bool ok = std::fclose(frames_csv_) == 0 && (truth_csv_ == nullptr || std::fclose(truth_csv_) == 0);
  frames_csv_ = truth_csv_ = nullptr;
  telemetry_.reset();
  WriteMeta(true);
  if (!ok) throw std::runtime_error(dir_ + ": error writing the recording");
}

RecordingReader::RecordingReader(const std::string& dir) : dir_(dir) {
  const std::string frames_path = dir + "/frames.csv";
  if (!std::filesystem::is_regular_file(frames_path)) throw InputError(dir + ": not a recording (no frames.csv)");
  if (!std::filesystem::is_regular_file(dir + "/video.mkv")) throw InputError(dir + ": not a recording (no video.mkv)");
  const std::vector<std::string> lines = CompleteLines(frames_path);
  if (lines.empty() || lines[0] != "frame,t_s,exposure_s")
    throw InputError(frames_path + ":1: expected the header frame,t_s,exposure_s");
  for (std::size_t i = 1; i < lines.size(); ++i) {
    if (lines[i].empty()) continue;
    const auto f = Split(lines[i]);
    if (f.size() != 3) throw InputError(frames_path + ":" + std::to_string(i + 1) + ": expected 3 fields");
    frames_.push_back({static_cast<std::int64_t>(Number(f[0], frames_path, i + 1)), Number(f[1], frames_path, i + 1),
                       Number(f[2], frames_path, i + 1)});
  }
  const std::string truth_path = dir + "/truth.csv";
  if (std::filesystem::is_regular_file(truth_path)) {
    const std::vector<std::string> tl = CompleteLines(truth_path);
    for (std::size_t i = 1; i < tl.size(); ++i) {
      if (tl[i].empty()) continue;
      const auto f = Split(tl[i]);
      if (f.size() != 8) throw InputError(truth_path + ":" + std::to_string(i + 1) + ": expected 8 fields");
      TruthRow r;
      r.frame = static_cast<std::int64_t>(Number(f[0], truth_path, i + 1));
      r.t_s = Number(f[1], truth_path, i + 1);
      r.robot = static_cast<int>(Number(f[2], truth_path, i + 1));
      r.x_mm = Number(f[3], truth_path, i + 1);
      r.y_mm = Number(f[4], truth_path, i + 1);
      r.theta_rad = Number(f[5], truth_path, i + 1);
      if (!f[6].empty()) r.led_px = Number(f[6], truth_path, i + 1);
      if (!f[7].empty()) r.led_py = Number(f[7], truth_path, i + 1);
      truth_.push_back(r);
    }
  }
  std::ifstream meta(dir + "/meta.yaml");
  if (meta) {
    std::stringstream buffer;
    buffer << meta.rdbuf();
    meta_text_ = buffer.str();
  }
}

TelemetryLog RecordingReader::ReadTelemetry(const TelemetryCheckerConfig& config) const {
  const std::string path = dir_ + "/telemetry.log";
  if (!std::filesystem::is_regular_file(path)) return {};
  return ReadTelemetryLog(path, config);
}

std::unique_ptr<FrameSource> RecordingReader::OpenFrames() const {
  return std::make_unique<RecordingFrames>(dir_ + "/video.mkv", frames_);
}

}  // namespace navcal::core
