#include "core/io/recording.hpp"

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "core/base/atomic_file.hpp"
#include "core/base/csv.hpp"
#include "core/base/error.hpp"
#include "core/base/input_limits.hpp"

namespace navcal::core {
namespace {

constexpr double kFlushIntervalS = 0.5;

double NowS() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

std::FILE* OpenText(const std::string& path, const char* header) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot create " + path + ": " + std::strerror(errno));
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

/// Frames whose decoded pixels differ from the checksum frames.csv stored for them.
class RecordingFrames final : public FrameSource {
 public:
  RecordingFrames(const std::string& video, std::vector<FrameTiming> frames)
      : capture_(video, cv::CAP_FFMPEG), frames_(std::move(frames)), name_(video) {
    if (!capture_.isOpened()) throw InputError(video + ": cannot open the video");
  }
  std::optional<Frame> Next() override {
    while (next_ < frames_.size()) {
      cv::Mat image;
      if (!capture_.read(image) || image.empty()) return std::nullopt;  // video shorter: a killed run
      const FrameTiming& timing = frames_[next_++];
      Frame frame;
      if (image.channels() == 3) {
        cv::cvtColor(image, frame.image, cv::COLOR_BGR2GRAY);
      } else {
        frame.image = image;
      }
      // A damaged video decodes to other pixels: such a frame is counted, never measured.
      if (timing.pixels_crc32 && PixelChecksum(frame.image) != *timing.pixels_crc32) {
        ++corrupt_;
        continue;
      }
      frame.t_s = timing.t_s;
      frame.index = timing.frame;
      return frame;
    }
    return std::nullopt;
  }
  std::int64_t corrupt_frames() const override { return corrupt_; }
  std::string Describe() const override { return name_; }

 private:
  cv::VideoCapture capture_;
  std::vector<FrameTiming> frames_;
  std::size_t next_ = 0;
  std::int64_t corrupt_ = 0;
  std::string name_;
};

// truth.csv rows (simulation only).
std::vector<TruthRow> TruthOf(const CsvTable& t) {
  const std::size_t c_frame = t.RequireColumn("frame"), c_t = t.RequireColumn("t_s"),
                    c_robot = t.RequireColumn("robot");
  const std::size_t c_x = t.RequireColumn("x_mm"), c_y = t.RequireColumn("y_mm"), c_th = t.RequireColumn("theta_rad");
  const std::size_t c_px = t.RequireColumn("led_px"), c_py = t.RequireColumn("led_py");
  constexpr double kTime = InputLimits::kTimeS, kMm = InputLimits::kFloorMm, kPx = InputLimits::kPixel;
  std::vector<TruthRow> rows;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    TruthRow r;
    r.frame = t.Integer(i, c_frame, 0, InputLimits::kCount);
    r.t_s = t.Number(i, c_t, -kTime, kTime);
    r.robot = static_cast<int>(t.Integer(i, c_robot, 0, 999));
    r.x_mm = t.Number(i, c_x, -kMm, kMm);
    r.y_mm = t.Number(i, c_y, -kMm, kMm);
    r.theta_rad = t.Number(i, c_th, -kTime, kTime);  // unwrapped: any number of turns
    if (!t.Field(i, c_px).empty()) r.led_px = t.Number(i, c_px, -kPx, kPx);
    if (!t.Field(i, c_py).empty()) r.led_py = t.Number(i, c_py, -kPx, kPx);
    rows.push_back(r);
  }
  return rows;
}

std::vector<FrameTiming> FramesOf(const CsvTable& t) {
  const std::size_t c_frame = t.RequireColumn("frame"), c_t = t.RequireColumn("t_s");
  const std::size_t c_exposure = t.RequireColumn("exposure_s");
  const auto c_crc = t.FindColumn("pixels_crc32");  // absent in recordings made before it existed
  constexpr double kTime = InputLimits::kTimeS;
  std::vector<FrameTiming> frames;
  frames.reserve(t.rows());
  for (std::size_t i = 0; i < t.rows(); ++i) {
    FrameTiming f;
    f.frame = t.Integer(i, c_frame, 0, InputLimits::kCount);
    f.t_s = t.Number(i, c_t, -kTime, kTime);
    f.exposure_s = t.Number(i, c_exposure, 0.0, 3600.0);
    if (c_crc && !t.Field(i, *c_crc).empty()) {
      const std::string& text = t.Field(i, *c_crc);
      std::uint32_t crc = 0;
      const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), crc, 16);
      if (ec != std::errc() || end != text.data() + text.size() || text.size() != 8) {
        throw InputError(t.source() + ":" + std::to_string(t.LineOf(i)) + ": column 'pixels_crc32': '" + text +
                         "' is not 8 hex digits");
      }
      f.pixels_crc32 = crc;
    }
    frames.push_back(f);
  }
  return frames;
}

}  // namespace

RecordingWriter::RecordingWriter(const std::string& dir, const RecordingMeta& meta) : dir_(dir), meta_(meta) {
  std::filesystem::create_directories(dir);
  // Both codecs are lossless and keep GRAY8, so frames read back exactly.
  video_ = std::make_unique<LosslessVideoWriter>(dir + "/video.mkv", meta.width_px, meta.height_px, meta.fps,
                                                 meta.video_codec);
  frames_csv_ = OpenText(dir + "/frames.csv", "frame,t_s,exposure_s,pixels_crc32\n");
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
  if (failed_) out << "failed: true  # the run that wrote it ended with an error\n";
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
  std::fprintf(frames_csv_, "%lld,%.6f,%.6f,%08x\n", static_cast<long long>(frames_), t_s, exposure_s,
               static_cast<unsigned>(PixelChecksum(grey)));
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
  // A full disk shows here first: say so with the reason rather than record on into nothing.
  for (std::FILE* file : {frames_csv_, truth_csv_}) {
    if (file != nullptr && (std::fflush(file) != 0 || std::ferror(file) != 0))
      throw std::runtime_error(dir_ + ": error writing the recording: " + std::strerror(errno));
  }
  if (telemetry_) telemetry_->Flush();
  last_flush_s_ = NowS();
}

void RecordingWriter::Close() {
  if (closed_) return;
  closed_ = true;
  // Closed while an exception unwinds (a drive that failed, a full disk), by the destructor or an
  // owner's: the files are closed whole, and meta.yaml says the run failed, so that nothing takes
  // them for a complete recording.
  failed_ = std::uncaught_exceptions() > uncaught_at_start_;
  video_->Close();
  Flush();
  const bool ok = std::fclose(frames_csv_) == 0 && (truth_csv_ == nullptr || std::fclose(truth_csv_) == 0);
  frames_csv_ = truth_csv_ = nullptr;
  telemetry_.reset();
  WriteMeta(true);
  if (!ok) throw std::runtime_error(dir_ + ": error writing the recording: " + std::strerror(errno));
}

RecordingReader::RecordingReader(const std::string& dir) : dir_(dir) {
  const std::string frames_path = dir + "/frames.csv";
  if (!std::filesystem::is_regular_file(frames_path)) throw InputError(dir + ": not a recording (no frames.csv)");
  if (!std::filesystem::is_regular_file(dir + "/video.mkv")) throw InputError(dir + ": not a recording (no video.mkv)");
  frames_ = FramesOf(CsvTable::Read(frames_path, CsvTail::kDropUnended));
  const std::string truth_path = dir + "/truth.csv";
  if (std::filesystem::is_regular_file(truth_path)) truth_ = TruthOf(CsvTable::Read(truth_path, CsvTail::kDropUnended));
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

std::vector<FrameTiming> ParseFramesCsv(const std::string& text, const std::string& source) {
  return FramesOf(CsvTable::Parse(text, source, CsvTail::kDropUnended));
}

std::unique_ptr<FrameSource> RecordingReader::OpenFrames() const {
  return std::make_unique<RecordingFrames>(dir_ + "/video.mkv", frames_);
}

}  // namespace navcal::core
