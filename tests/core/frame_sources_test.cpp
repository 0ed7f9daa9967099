#include "core/io/frame_sources.hpp"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "core/base/error.hpp"
#include "core/io/track_csv.hpp"

namespace navcal::core {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::path(NAVCAL_BINARY_DIR) / "test_output" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

VideoFileConfig Video(const std::string& path) {
  VideoFileConfig config;
  config.path = path;
  return config;
}

CameraConfig Camera(const std::string& device) {
  CameraConfig config;
  config.device = device;
  return config;
}

cv::Mat NumberedFrame(int i) {
  cv::Mat m(48, 64, CV_8UC3, cv::Scalar(10, 10, 10));
  m(cv::Rect(4 + 4 * i, 10, 8, 8)).setTo(cv::Scalar(250, 250, 250));
  return m;
}

TEST(ImageSequenceSource, SortsByNameSkipsCorruptFilesAndKeepsIndices) {
  const auto dir = FreshDir("images");
  for (int i : {2, 0, 3}) cv::imwrite((dir / ("f" + std::to_string(i) + ".png")).string(), NumberedFrame(i));
  std::ofstream((dir / "f1.png").string()) << "not a png";
  ImageSequenceSource source({(dir / "f*.png").string(), 10.0});
  ASSERT_EQ(source.files().size(), 4u);
  std::vector<std::int64_t> indices;
  while (auto frame = source.Next()) {
    indices.push_back(frame->index);
    EXPECT_DOUBLE_EQ(frame->t_s, static_cast<double>(frame->index) / 10.0);
    EXPECT_EQ(frame->image.at<cv::Vec3b>(12, 6 + 4 * static_cast<int>(frame->index))[0], 250);  // the right file
  }
  EXPECT_EQ(indices, (std::vector<std::int64_t>{0, 2, 3}));
  EXPECT_EQ(source.corrupt_frames(), 1);
}

TEST(ImageSequenceSource, NoMatchIsAnInputError) {
  EXPECT_THROW(ImageSequenceSource({"/nonexistent/dir/*.png", 25.0}), InputError);
}

TEST(VideoFileSource, ReadsFramesWithIndexOverFpsOrFramesCsvTimes) {
  const auto dir = FreshDir("video");
  const std::string path = (dir / "clip.avi").string();
  {
    cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(64, 48));
    ASSERT_TRUE(writer.isOpened());
    for (int i = 0; i < 8; ++i) writer.write(NumberedFrame(i));
  }
  {
    VideoFileSource source(Video(path));
    EXPECT_DOUBLE_EQ(source.fps(), 10.0);
    int n = 0;
    while (auto frame = source.Next()) {
      EXPECT_EQ(frame->index, n);
      EXPECT_NEAR(frame->t_s, n / 10.0, 1e-12);
      ++n;
    }
    EXPECT_EQ(n, 8);
    EXPECT_EQ(source.corrupt_frames(), 0);
  }
  {
    VideoFileConfig config = Video(path);
    config.fps = 4.0;
    VideoFileSource source(config);
    source.Next();
    EXPECT_NEAR(source.Next()->t_s, 0.25, 1e-12);
  }
  std::ofstream(dir / "frames.csv") << "frame,t_s\n0,100.0\n1,100.5\n2,100.75\n3,101\n4,101.5\n5,102\n6,102.5\n7,103\n";
  {
    VideoFileSource source(Video(path));
    EXPECT_DOUBLE_EQ(source.Next()->t_s, 100.0);
    EXPECT_DOUBLE_EQ(source.Next()->t_s, 100.5);
    EXPECT_DOUBLE_EQ(source.Next()->t_s, 100.75);
  }
  std::ofstream(dir / "frames.csv") << "frame,t_s\n0,1\n1,abc\n";
  EXPECT_THROW(VideoFileSource(Video(path)), InputError);
  std::ofstream(dir / "frames.csv") << "frame,t_s\n0,1\n";
  VideoFileSource short_times(Video(path));
  short_times.Next();
  EXPECT_THROW(short_times.Next(), InputError);  // frame 1 has no time
}

TEST(VideoFileSource, MissingOrUnreadableFileIsAnInputError) {
  const auto dir = FreshDir("badvideo");
  EXPECT_THROW(VideoFileSource(Video((dir / "missing.mp4").string())), InputError);
  std::ofstream(dir / "junk.mp4") << "this is not a video file at all";
  EXPECT_THROW(VideoFileSource(Video((dir / "junk.mp4").string())), InputError);
}

TEST(CameraSource, UnknownDeviceIsAnInputError) {
  EXPECT_THROW(CameraSource(Camera("/nonexistent/video99")), InputError);
}

TEST(TrackCsv, RoundTripsRowsWithAndWithoutHeading) {
  TrackCsvWriter writer;
  TrackedMarker m;
  m.id = 2;
  m.led.px = 12.34567;
  m.led.py = 0.5;
  m.led.width_px = 6;
  m.led.height_px = 7;
  m.led.area_px = 33;
  m.led.peak = 255;
  writer.Add(5, 0.2, m);
  m.heading_rad = M_PI / 2;
  writer.Add(6, 0.24, m);
  EXPECT_EQ(writer.Text().substr(0, writer.Text().find('\n')),
            "frame,t_s,marker,px,py,width_px,height_px,area_px,peak,heading_deg,other_px,other_py");
  const auto dir = FreshDir("track");
  writer.Write((dir / "track.csv").string());
  const auto rows = ReadTrackCsv((dir / "track.csv").string());
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].frame, 5);
  EXPECT_EQ(rows[0].marker, 2);
  EXPECT_NEAR(rows[0].px, 12.3457, 1e-9);  // 4 decimals: 1e-4 px is far below any centroid error
  EXPECT_FALSE(rows[0].heading_deg.has_value());
  EXPECT_NEAR(*rows[1].heading_deg, 90.0, 1e-9);
  EXPECT_EQ(rows[1].area_px, 33);
}

}  // namespace
}  // namespace navcal::core
