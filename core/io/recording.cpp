#include "core/io/recording.hpp"

#include "core/io/frame_sources.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include <opencv2/imgproc.hpp>

#include "core/base/atomic_file.hpp"
#include "core/base/csv.hpp"
#include "core/base/error.hpp"
#include "core/base/input_limits.hpp"
#include "core/io/track_csv.hpp"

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
      : frames_(std::move(frames)), name_(video) {
    if (!OpenVideoCapture(capture_, video)) throw InputError(video + ": cannot open the video");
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

// Where each frame of frames.csv is, by its index (the writer numbers them 0, 1, 2, ...).
class FramePositions {
 public:
  explicit FramePositions(const std::vector<FrameTiming>& frames) {
    for (std::size_t i = 0; i < frames.size(); ++i) {
      if (frames[i].frame != static_cast<std::int64_t>(i)) consecutive_ = false;
      last_ = std::max(last_, frames[i].frame);
    }
    if (!consecutive_)
      for (std::size_t i = 0; i < frames.size(); ++i) positions_.emplace(frames[i].frame, i);
  }
  std::optional<std::size_t> Find(std::int64_t frame) const {
    if (consecutive_) return frame >= 0 && frame <= last_ ? std::optional<std::size_t>(frame) : std::nullopt;
    const auto it = positions_.find(frame);
    return it == positions_.end() ? std::nullopt : std::optional<std::size_t>(it->second);
  }
  std::int64_t last() const { return last_; }

 private:
  bool consecutive_ = true;
  std::int64_t last_ = -1;
  std::unordered_map<std::int64_t, std::size_t> positions_;
};

// frames.csv keeps 6 decimals of a time (half a microsecond off at most); detections.csv all its
// digits. More than a microsecond apart, the two files are not of the same frames.
constexpr double kFrameTimeToleranceS = 1e-6;

// The frame of a detections.csv or track_events.csv row, checked against frames.csv; nullopt for
// a row past frames.csv's end (dropped: a killed run flushes its files at different times).
std::optional<std::size_t> FrameOfRow(const CsvTable& t, std::size_t i, std::int64_t frame, double t_s,
                                      std::int64_t& previous, const FramePositions& positions,
                                      const std::vector<FrameTiming>& frames) {
  const std::string where = t.source() + ":" + std::to_string(t.LineOf(i)) + ": ";
  if (frame < previous)
    throw InputError(where + "frame " + std::to_string(frame) + " after frame " + std::to_string(previous) +
                     ": rows must be in frame order");
  previous = frame;
  if (frame > positions.last()) return std::nullopt;
  const auto position = positions.Find(frame);
  if (!position) throw InputError(where + "frame " + std::to_string(frame) + " is not in frames.csv");
  if (std::abs(t_s - frames[*position].t_s) > kFrameTimeToleranceS) {
    char expected[48];
    std::snprintf(expected, sizeof(expected), "%.6f", frames[*position].t_s);
    throw InputError(where + "column 't_s': " + t.Field(i, t.RequireColumn("t_s")) + " is not frame " +
                     std::to_string(frame) + "'s time in frames.csv (" + expected + ")");
  }
  return position;
}

}  // namespace

std::vector<TrackedFrame> ParseRecordingDetections(const std::vector<FrameTiming>& frames,
                                                   const std::string& detections_text,
                                                   const std::string& detections_source, const std::string& events_text,
                                                   const std::string& events_source) {
  std::vector<TrackedFrame> tracked(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    tracked[i].frame = frames[i].frame;
    tracked[i].t_s = frames[i].t_s;
  }
  const FramePositions positions(frames);
  const CsvTable detections = CsvTable::Parse(detections_text, detections_source, CsvTail::kDropUnended);
  const std::vector<TrackRow> rows = TrackRowsOf(detections);
  std::int64_t previous = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto at = FrameOfRow(detections, i, rows[i].frame, rows[i].t_s, previous, positions, frames);
    if (!at) break;
    tracked[*at].t_s = rows[i].t_s;  // to the last bit, as the tracker had it
    tracked[*at].tracked.markers.push_back(MarkerOfRow(rows[i]));
  }
  const CsvTable events_table = CsvTable::Parse(events_text, events_source, CsvTail::kDropUnended);
  const std::vector<TrackEvent> events = TrackEventsOf(events_table);
  previous = 0;
  for (std::size_t i = 0; i < events.size(); ++i) {
    const auto at = FrameOfRow(events_table, i, events[i].frame, events[i].t_s, previous, positions, frames);
    if (!at) break;
    tracked[*at].tracked.events.push_back(events[i]);
  }
  return tracked;
}

RecordingWriter::RecordingWriter(const std::string& dir, const RecordingMeta& meta) : dir_(dir), meta_(meta) {
  if (!meta.video && !meta.detections)
    throw std::logic_error("RecordingWriter: a recording needs its video, its detections or both");
  std::filesystem::create_directories(dir);
  // Both codecs are lossless and keep GRAY8, so frames read back exactly.
  if (meta.video)
    video_ = std::make_unique<LosslessVideoWriter>(dir + "/video.mkv", meta.width_px, meta.height_px, meta.fps,
                                                   meta.video_codec);
  frames_csv_ = OpenText(dir + "/frames.csv", "frame,t_s,exposure_s,pixels_crc32\n");
  if (meta.simulated) truth_csv_ = OpenText(dir + "/truth.csv", "frame,t_s,robot,x_mm,y_mm,theta_rad,led_px,led_py\n");
  if (meta.detections) {
    detections_csv_ = OpenText(dir + "/detections.csv", (std::string(kTrackCsvHeader) + "\n").c_str());
    events_csv_ = OpenText(dir + "/track_events.csv", (std::string(kTrackEventsCsvHeader) + "\n").c_str());
  }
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
  if (meta_.video) {
    out << "video: \"video.mkv\"  # lossless, 8-bit grey\n";
    out << "video_codec: " << Quote(VideoCodecName(meta_.video_codec)) << "\n";
  }
  if (meta_.detections)
    out << "detections: \"detections.csv\"  # the tracker's markers per frame; track_events.csv: its locks, losses\n";
  for (const auto& [key, value] : meta_.extra) out << key << ": " << Quote(value) << "\n";
  out << "finished: " << (finished ? "true" : "false") << "\n";
  if (failed_) out << "failed: true  # the run that wrote it ended with an error\n";
  if (finished) out << "frames: " << frames_ << "\n";
  WriteFileAtomic(dir_ + "/meta.yaml", out.str());
}

std::int64_t RecordingWriter::AddFrame(const cv::Mat& image, double t_s, double exposure_s) {
  if (closed_) throw std::logic_error("RecordingWriter: frame after Close()");
  if ((video_ || !image.empty()) && (image.cols != meta_.width_px || image.rows != meta_.height_px)) {
    throw std::runtime_error("RecordingWriter: frame size differs from the recording's");
  }
  if (!video_) {  // the time alone: what detections.csv's rows are checked against
    std::fprintf(frames_csv_, "%lld,%.6f,%.6f,\n", static_cast<long long>(frames_), t_s, exposure_s);
    FlushIfDue();
    return frames_++;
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

void RecordingWriter::AddTracking(std::int64_t frame, double t_s, const TrackingResult& tracked) {
  if (detections_csv_ == nullptr) throw std::logic_error("RecordingWriter: tracking needs a recording with detections");
  for (const auto& m : tracked.markers) {
    const std::string line = FormatTrackRow(MakeTrackRow(frame, t_s, m), TrackCsvPrecision::kExact);
    std::fputs(line.c_str(), detections_csv_);
  }
  for (const auto& e : tracked.events) std::fputs(FormatTrackEvent(e).c_str(), events_csv_);
  FlushIfDue();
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
  // Detections go before frames.csv, so that a kill rarely leaves a frame without its rows.
  for (std::FILE* file : {detections_csv_, events_csv_, truth_csv_, frames_csv_}) {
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
  if (video_) video_->Close();
  Flush();
  bool ok = true;
  for (std::FILE** file : {&frames_csv_, &truth_csv_, &detections_csv_, &events_csv_}) {
    if (*file != nullptr && std::fclose(*file) != 0) ok = false;
    *file = nullptr;
  }
  telemetry_.reset();
  WriteMeta(true);
  if (!ok) throw std::runtime_error(dir_ + ": error writing the recording: " + std::strerror(errno));
}

RecordingReader::RecordingReader(const std::string& dir) : dir_(dir) {
  const std::string frames_path = dir + "/frames.csv";
  if (!std::filesystem::is_regular_file(frames_path)) throw InputError(dir + ": not a recording (no frames.csv)");
  has_video_ = std::filesystem::is_regular_file(dir + "/video.mkv");
  has_detections_ = std::filesystem::is_regular_file(dir + "/detections.csv");
  if (!has_video_ && !has_detections_)
    throw InputError(dir + ": not a recording (neither video.mkv nor detections.csv)");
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
  if (!has_video_) throw InputError(dir_ + ": no video.mkv (this recording keeps the detections only)");
  return std::make_unique<RecordingFrames>(dir_ + "/video.mkv", frames_);
}

std::vector<TrackedFrame> RecordingReader::ReadTracking() const {
  const std::string detections = dir_ + "/detections.csv", events = dir_ + "/track_events.csv";
  if (!has_detections_) throw InputError(dir_ + ": no detections.csv (this recording keeps the video only)");
  if (!std::filesystem::is_regular_file(events)) throw InputError(dir_ + ": no track_events.csv beside detections.csv");
  return ParseRecordingDetections(frames_, ReadTextFile(detections), detections, ReadTextFile(events), events);
}

}  // namespace navcal::core
