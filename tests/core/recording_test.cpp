#include "core/io/recording.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "core/base/error.hpp"
#include "core/io/lossless_video.hpp"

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

}  // namespace
}  // namespace navcal::core
