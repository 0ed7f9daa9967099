#include "core/io/recording.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "core/base/error.hpp"
#include "core/io/lossless_video.hpp"
#include "core/io/track_csv.hpp"

namespace navcal::core {
namespace {

std::string TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("navcal_recording_test_" + name);
  std::filesystem::remove_all(dir);
  return dir.string();
}

// Frames with every grey level and fine noise: a lossy codec could never return them exactly.
cv::Mat TestFrame(int k) {
  cv::Mat image(48, 64, CV_8UC1);
  cv::RNG rng(static_cast<std::uint64_t>(k + 1));
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  return image;
}

RecordingMeta SmallMeta(bool simulated) {
  RecordingMeta meta;
  meta.camera = "test camera";
  meta.scenario = "unit";
  meta.width_px = 64;
  meta.height_px = 48;
  meta.simulated = simulated;
  return meta;
}

TEST(Recording, ReadsBackFrameExactly) {
  const std::string dir = TempDir("exact");
  const int n = 12;
  {
    RecordingWriter writer(dir, SmallMeta(true));
    for (int k = 0; k < n; ++k) {
      EXPECT_EQ(writer.AddFrame(TestFrame(k), 0.04 * k + 0.001, 0.008), k);
      writer.AddTelemetry({0.04 * k + 0.0123456, "hello " + std::to_string(k)});
      TruthRow row;
      row.frame = k;
      row.t_s = 0.04 * k + 0.005;
      row.x_mm = 1000.0 + k;
      row.y_mm = 800.5;
      row.theta_rad = 0.25;
      if (k % 2 == 0) {
        row.led_px = 320.125;
        row.led_py = 240.5;
      }
      writer.AddTruth(row);
    }
    writer.Close();
  }
  RecordingReader reader(dir);
  ASSERT_EQ(reader.frames().size(), static_cast<std::size_t>(n));
  EXPECT_NEAR(reader.frames()[3].t_s, 0.121, 1e-9);  // written with 6 decimals
  EXPECT_NEAR(reader.frames()[3].exposure_s, 0.008, 1e-9);
  const auto source = reader.OpenFrames();
  for (int k = 0; k < n; ++k) {
    const auto frame = source->Next();
    ASSERT_TRUE(frame.has_value()) << "frame " << k;
    ASSERT_EQ(frame->image.type(), CV_8UC1);
    EXPECT_EQ(frame->index, k);
    EXPECT_EQ(cv::norm(frame->image, TestFrame(k), cv::NORM_INF), 0.0) << "frame " << k << " is not lossless";
  }
  EXPECT_FALSE(source->Next().has_value());
  ASSERT_EQ(reader.truth().size(), static_cast<std::size_t>(n));
  EXPECT_EQ(reader.truth()[5].x_mm, 1005.0);
  EXPECT_FALSE(reader.truth()[5].led_px.has_value());
  ASSERT_TRUE(reader.truth()[4].led_px.has_value());
  EXPECT_EQ(*reader.truth()[4].led_px, 320.125);
  EXPECT_NE(reader.meta_text().find("scenario: \"unit\""), std::string::npos);
  EXPECT_NE(reader.meta_text().find("frames: 12"), std::string::npos);
  std::ifstream log(dir + "/telemetry.log");
  std::string first;
  std::getline(log, first);
  EXPECT_EQ(first, "0.012346 hello 0");
}

TEST(Recording, TruncatedLastLineIsDropped) {
  const std::string dir = TempDir("truncated");
  {
    RecordingWriter writer(dir, SmallMeta(false));
    for (int k = 0; k < 5; ++k) writer.AddFrame(TestFrame(k), 0.04 * k, 0.01);
  }
  // A kill in the middle of a line: cut frames.csv inside its last row.
  const std::string path = dir + "/frames.csv";
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size - 4);
  RecordingReader reader(dir);
  EXPECT_EQ(reader.frames().size(), 4u);
  EXPECT_TRUE(reader.truth().empty());
}

TEST(Recording, PrefixReadableWhileWriting) {
  const std::string dir = TempDir("prefix");
  RecordingWriter writer(dir, SmallMeta(false));
  for (int k = 0; k < 3; ++k) writer.AddFrame(TestFrame(k), 0.04 * k, 0.01);
  writer.Flush();  // what the writer does by itself at least every 0.5 s
  std::ifstream in(dir + "/frames.csv");
  int lines = 0;
  for (std::string line; std::getline(in, line);) ++lines;
  EXPECT_EQ(lines, 4);  // header + 3 frames, before Close()
}

TEST(Recording, FfvhuffReadsBackFrameExactly) {
  const std::string dir = TempDir("ffvhuff");
  RecordingMeta meta = SmallMeta(false);
  meta.video_codec = VideoCodec::kFfvhuff;
  {
    RecordingWriter writer(dir, meta);
    for (int k = 0; k < 6; ++k) writer.AddFrame(TestFrame(k), 0.04 * k, 0.01);
  }
  RecordingReader reader(dir);
  EXPECT_NE(reader.meta_text().find("video_codec: \"ffvhuff\""), std::string::npos);
  const auto source = reader.OpenFrames();
  for (int k = 0; k < 6; ++k) {
    const auto frame = source->Next();
    ASSERT_TRUE(frame.has_value()) << "frame " << k;
    EXPECT_EQ(cv::norm(frame->image, TestFrame(k), cv::NORM_INF), 0.0) << "frame " << k << " is not lossless";
  }
}

std::string FileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(LosslessVideo, SameFramesGiveTheSameFile) {
  const std::string dir = TempDir("bitexact");
  std::filesystem::create_directories(dir);
  for (const char* name : {"a.mkv", "b.mkv"}) {
    LosslessVideoWriter writer(dir + "/" + name, 64, 48, 25.0, VideoCodec::kFfv1);
    for (int k = 0; k < 4; ++k) writer.Write(TestFrame(k));
    writer.Close();
  }
  EXPECT_EQ(FileBytes(dir + "/a.mkv"), FileBytes(dir + "/b.mkv"));
}

TEST(LosslessVideo, KilledWriterLeavesAReadablePrefix) {
  const std::string dir = TempDir("killed");
  std::filesystem::create_directories(dir);
  const int n = 100;  // 4 s of video: clusters close every second of video time
  LosslessVideoWriter writer(dir + "/live.mkv", 64, 48, 25.0, VideoCodec::kFfvhuff);
  for (int k = 0; k < n; ++k) writer.Write(TestFrame(k));
  writer.Flush();
  // What a kill leaves on disk: the file as it is now, without the index Close() writes.
  std::filesystem::copy_file(dir + "/live.mkv", dir + "/killed.mkv");
  cv::VideoCapture capture(dir + "/killed.mkv", cv::CAP_FFMPEG);
  ASSERT_TRUE(capture.isOpened());
  int read = 0;
  for (cv::Mat image; capture.read(image);) ++read;
  EXPECT_GE(read, n - 25) << "more than the last second was lost";
  EXPECT_LE(read, n);
}

TEST(Recording, MissingDirectoryIsInputError) { EXPECT_THROW(RecordingReader(TempDir("missing")), InputError); }

TEST(LosslessVideo, PixelChecksumIsCrc32) {
  // The CRC-32 check value of "123456789" (zlib's crc32, IEEE 802.3): 0xCBF43926; a padded row
  // (a view into a wider image) is summed without its padding.
  const std::string digits = "123456789";
  cv::Mat wide(1, 12, CV_8UC1, cv::Scalar(0));
  std::copy(digits.begin(), digits.end(), wide.ptr<char>(0));
  EXPECT_EQ(PixelChecksum(wide.colRange(0, 9)), 0xCBF43926u);
  cv::Mat two_rows(2, 12, CV_8UC1, cv::Scalar(0));
  std::copy(digits.begin(), digits.begin() + 4, two_rows.ptr<char>(0));
  std::copy(digits.begin() + 4, digits.end(), two_rows.ptr<char>(1));
  EXPECT_NE(PixelChecksum(two_rows.colRange(0, 5)), 0xCBF43926u);  // "12340" "56789": other bytes
}

TEST(Recording, DamagedVideoFramesAreCountedNeverMeasured) {
  // Bytes flipped in the video (a bad disk, a copy cut short and patched): FFVHUFF has no CRC of
  // its own, so the damaged frames decode to other pixels. frames.csv's checksums must catch
  // them: every frame the reader hands out is the one written, the others are counted.
  const std::string dir = TempDir("damaged");
  const int n = 20;
  RecordingMeta meta = SmallMeta(false);
  meta.video_codec = VideoCodec::kFfvhuff;
  {
    RecordingWriter writer(dir, meta);
    for (int k = 0; k < n; ++k) writer.AddFrame(TestFrame(k), 0.04 * k, 0.01);
  }
  const std::string video = dir + "/video.mkv";
  std::string bytes = FileBytes(video);
  for (std::size_t i = bytes.size() * 3 / 10; i < bytes.size() * 8 / 10; i += bytes.size() / 40) bytes[i] ^= 0x5A;
  std::ofstream(video, std::ios::binary | std::ios::trunc) << bytes;
  RecordingReader reader(dir);
  const auto source = reader.OpenFrames();
  int intact = 0;
  while (const auto frame = source->Next()) {
    ASSERT_GE(frame->index, 0);
    ASSERT_LT(frame->index, n);
    EXPECT_EQ(cv::norm(frame->image, TestFrame(static_cast<int>(frame->index)), cv::NORM_INF), 0.0)
        << "frame " << frame->index << " was damaged but handed out";
    ++intact;
  }
  EXPECT_GT(source->corrupt_frames(), 0) << intact << " intact frames";
  EXPECT_LE(intact + source->corrupt_frames(), n);
}

TEST(Recording, OldRecordingWithoutChecksumsStillReads) {
  const std::string dir = TempDir("old");
  {
    RecordingWriter writer(dir, SmallMeta(false));
    for (int k = 0; k < 4; ++k) writer.AddFrame(TestFrame(k), 0.04 * k, 0.01);
  }
  std::ofstream(dir + "/frames.csv", std::ios::trunc) << "frame,t_s,exposure_s\n0,0,0.01\n1,0.04,0.01\n2,0.08,0.01\n";
  RecordingReader reader(dir);
  const auto source = reader.OpenFrames();
  int read = 0;
  while (source->Next()) ++read;
  EXPECT_EQ(read, 3);
  EXPECT_EQ(source->corrupt_frames(), 0);
}

TEST(Recording, AWriterEndedByAnErrorMarksTheRecordingFailed) {
  const std::string dir = TempDir("failed");
  try {
    RecordingWriter writer(dir, SmallMeta(false));
    for (int k = 0; k < 3; ++k) writer.AddFrame(TestFrame(k), 0.04 * k, 0.01);
    throw std::runtime_error("the drive failed");
  } catch (const std::runtime_error&) {
  }
  const RecordingReader reader(dir);
  EXPECT_EQ(reader.frames().size(), 3u);  // what was recorded stays readable
  EXPECT_NE(reader.meta_text().find("failed: true"), std::string::npos) << reader.meta_text();
  const std::string ok = TempDir("ok");
  {
    RecordingWriter writer(ok, SmallMeta(false));
    writer.AddFrame(TestFrame(0), 0.0, 0.01);
  }
  EXPECT_EQ(RecordingReader(ok).meta_text().find("failed"), std::string::npos);
}

// What a tracker hands out in frame k: one or two markers at sub-pixel positions no decimal
// rounding keeps (sevenths), a lock in frame 0, a jump (loss and lock) in frame 5.
TrackingResult TrackedOf(int k) {
  TrackingResult tracked;
  TrackedMarker m;
  m.id = k < 5 ? 1 : 2;
  m.led.px = 100.0 + k / 7.0;
  m.led.py = 200.0 - k / 3.0;
  m.led.width_px = 9;
  m.led.height_px = 10;
  m.led.area_px = 70 + k;
  m.led.peak = 255;
  tracked.markers.push_back(m);
  if (k % 3 == 0) {
    TrackedMarker other = m;
    other.id = 7;
    other.led.px = 500.0 + 1.0 / 9.0;
    other.heading_rad = 0.3;
    tracked.markers.push_back(other);
  }
  const double t_s = 0.04 * k + 1.0 / 3.0;
  if (k == 0)
    tracked.events.push_back({TrackEvent::Kind::kLock, TrackEvent::Reason::kNewMarker, 1, 0, t_s, 100.0, 200.0});
  if (k == 5) {
    tracked.events.push_back({TrackEvent::Kind::kLoss, TrackEvent::Reason::kJump, 1, 5, t_s, 100.5, 198.5});
    tracked.events.push_back({TrackEvent::Kind::kLock, TrackEvent::Reason::kJump, 2, 5, t_s, m.led.px, m.led.py});
  }
  return tracked;
}

RecordingMeta DetectionsMeta() {
  RecordingMeta meta = SmallMeta(true);
  meta.video = false;
  meta.detections = true;
  return meta;
}

// A recording without its video: frame times, the tracker's output, truth. Its reader gives back
// every marker and event exactly (t_s and pixels to the last bit, which re-evaluation relies on).
std::string WriteDetectionsRecording(const std::string& name, int n) {
  const std::string dir = TempDir(name);
  RecordingWriter writer(dir, DetectionsMeta());
  for (int k = 0; k < n; ++k) {
    const double t_s = 0.04 * k + 1.0 / 3.0;
    const std::int64_t index = writer.AddFrame(cv::Mat(), t_s, 0.008);
    writer.AddTracking(index, t_s, TrackedOf(k));
  }
  writer.Close();
  return dir;
}

TEST(Recording, DetectionsOnlyRecordingReadsBackTheTrackersOutputExactly) {
  const int n = 10;
  const std::string dir = WriteDetectionsRecording("detections", n);
  EXPECT_FALSE(std::filesystem::exists(dir + "/video.mkv"));
  RecordingReader reader(dir);
  EXPECT_FALSE(reader.has_video());
  EXPECT_TRUE(reader.has_detections());
  EXPECT_NE(reader.meta_text().find("detections: \"detections.csv\""), std::string::npos) << reader.meta_text();
  EXPECT_EQ(reader.meta_text().find("video"), std::string::npos) << reader.meta_text();
  EXPECT_THROW(reader.OpenFrames(), InputError);
  const std::vector<TrackedFrame> frames = reader.ReadTracking();
  ASSERT_EQ(frames.size(), static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const TrackedFrame& f = frames[static_cast<std::size_t>(k)];
    const TrackingResult expected = TrackedOf(k);
    EXPECT_EQ(f.frame, k);
    EXPECT_EQ(f.t_s, 0.04 * k + 1.0 / 3.0) << "frame " << k;  // exact, not frames.csv's 6 decimals
    ASSERT_EQ(f.tracked.markers.size(), expected.markers.size()) << "frame " << k;
    for (std::size_t i = 0; i < expected.markers.size(); ++i) {
      const TrackedMarker &a = f.tracked.markers[i], &b = expected.markers[i];
      EXPECT_EQ(a.id, b.id);
      EXPECT_EQ(a.led.px, b.led.px) << "frame " << k;
      EXPECT_EQ(a.led.py, b.led.py) << "frame " << k;
      EXPECT_EQ(a.led.width_px, b.led.width_px);
      EXPECT_EQ(a.led.height_px, b.led.height_px);
      EXPECT_EQ(a.led.area_px, b.led.area_px);
      EXPECT_EQ(a.led.peak, b.led.peak);
      ASSERT_EQ(a.heading_rad.has_value(), b.heading_rad.has_value());
      if (b.heading_rad) {
        EXPECT_NEAR(*a.heading_rad, *b.heading_rad, 1e-12);  // stored in degrees
      }
    }
    ASSERT_EQ(f.tracked.events.size(), expected.events.size()) << "frame " << k;
    for (std::size_t i = 0; i < expected.events.size(); ++i) {
      const TrackEvent &a = f.tracked.events[i], &b = expected.events[i];
      EXPECT_EQ(a.kind, b.kind);
      EXPECT_EQ(a.reason, b.reason);
      EXPECT_EQ(a.id, b.id);
      EXPECT_EQ(a.frame, b.frame);
      EXPECT_EQ(a.t_s, b.t_s);
      EXPECT_EQ(a.px, b.px);
      EXPECT_EQ(a.py, b.py);
    }
  }
  ASSERT_EQ(reader.truth().size(), 0u);  // none added: the file is there, empty
}

TEST(Recording, ARecordingNeedsItsVideoOrItsDetections) {
  RecordingMeta meta = SmallMeta(false);
  meta.video = false;
  EXPECT_THROW(RecordingWriter(TempDir("neither"), meta), std::logic_error);
  const std::string dir = TempDir("frames_only");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/frames.csv") << "frame,t_s,exposure_s\n0,0,0.01\n";
  EXPECT_THROW(RecordingReader{dir}, InputError);
  // A video-only recording has no detections to read.
  const std::string video = TempDir("video_only");
  {
    RecordingWriter writer(video, SmallMeta(false));
    writer.AddFrame(TestFrame(0), 0.0, 0.01);
    EXPECT_THROW(writer.AddTracking(0, 0.0, TrackedOf(0)), std::logic_error);
  }
  EXPECT_FALSE(RecordingReader(video).has_detections());
  EXPECT_THROW(RecordingReader(video).ReadTracking(), InputError);
}

TEST(Recording, ATruncatedLastDetectionsLineIsDropped) {
  const std::string dir = WriteDetectionsRecording("detections_cut", 6);
  const std::string path = dir + "/detections.csv";
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 5);  // a kill inside the last row
  const auto frames = RecordingReader(dir).ReadTracking();
  ASSERT_EQ(frames.size(), 6u);
  EXPECT_EQ(frames[4].tracked.markers.size(), 1u);
  EXPECT_TRUE(frames[5].tracked.markers.empty());                  // its one row was the cut one
  EXPECT_EQ(frames[5].t_s, RecordingReader(dir).frames()[5].t_s);  // then the time is frames.csv's
}

// `text` with field `column` (0-based) of line `line` (1-based) replaced by `value`.
std::string WithField(const std::string& text, int line, int column, const std::string& value) {
  std::size_t start = 0;
  for (int l = 1; l < line; ++l) start = text.find('\n', start) + 1;
  for (int c = 0; c < column; ++c) start = text.find(',', start) + 1;
  const std::size_t end = text.find_first_of(",\n", start);
  return text.substr(0, start) + value + text.substr(end);
}

std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

TEST(Recording, ADamagedDetectionsFileNamesTheFileAndLine) {
  const std::string dir = WriteDetectionsRecording("detections_damaged", 6);
  const RecordingReader reader(dir);
  const std::string text = FileBytes(dir + "/detections.csv"), events = FileBytes(dir + "/track_events.csv");
  auto parse = [&](const std::string& detections, const std::string& events_text) {
    return [&reader, detections, events_text] {
      ParseRecordingDetections(reader.frames(), detections, "detections.csv", events_text, "track_events.csv");
    };
  };
  // Line 3 is frame 0's second marker (frame 0 has two); its px made unreadable.
  const std::string bad_px = WithField(text, 3, 3, "1OO.5");
  EXPECT_EQ(MessageOf(parse(bad_px, events)), "detections.csv:3: column 'px': '1OO.5' is not a finite number");
  // Rows out of frame order.
  const std::string swapped =
      "frame,t_s,marker,px,py,width_px,height_px,area_px,peak,heading_deg\n"
      "2,0.413333,1,1,1,5,5,20,255,\n1,0.373333,1,1,1,5,5,20,255,\n";
  EXPECT_EQ(MessageOf(parse(swapped, events)), "detections.csv:3: frame 1 after frame 2: rows must be in frame order");
  // A time that is not the frame's.
  const std::string late =
      "frame,t_s,marker,px,py,width_px,height_px,area_px,peak,heading_deg\n"
      "1,0.5,1,1,1,5,5,20,255,\n";
  EXPECT_EQ(MessageOf(parse(late, events)),
            "detections.csv:2: column 't_s': 0.5 is not frame 1's time in frames.csv (0.373333)");
  // An unknown event.
  std::string bad_event = events;
  bad_event.replace(bad_event.find("lock"), 4, "lick");
  EXPECT_EQ(MessageOf(parse(text, bad_event)), "track_events.csv:2: column 'event': 'lick' is not lock or loss");
  // Through the reader: the file's path names it.
  std::ofstream(dir + "/detections.csv", std::ios::trunc) << bad_px;
  EXPECT_NE(MessageOf([&] { reader.ReadTracking(); }).find(dir + "/detections.csv:3: column 'px'"), std::string::npos);
}

TEST(Recording, DetectionsOfFramesPastFramesCsvAreDropped) {
  // A killed capture flushes its files at different moments: frames.csv may end before
  // detections.csv does. Those rows are of frames the recording does not have.
  const std::string dir = WriteDetectionsRecording("detections_longer", 8);
  const std::string frames_path = dir + "/frames.csv";
  std::string frames = FileBytes(frames_path);
  for (int k = 0; k < 3; ++k) frames.erase(frames.rfind('\n', frames.size() - 2) + 1);
  std::ofstream(frames_path, std::ios::trunc) << frames;
  const auto tracked = RecordingReader(dir).ReadTracking();
  ASSERT_EQ(tracked.size(), 5u);
  EXPECT_EQ(tracked.back().frame, 4);
  EXPECT_EQ(tracked.back().tracked.markers.size(), 1u);
}

}  // namespace
}  // namespace navcal::core
