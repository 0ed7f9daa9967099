#include "core/trajectory/trajectory_file.hpp"

#include <fstream>
#include <sstream>

#include "core/base/error.hpp"
#include "core/trajectory/csv_format.hpp"
#include "core/trajectory/kitti_format.hpp"
#include "core/trajectory/mcap_format.hpp"
#include "core/trajectory/tum_format.hpp"

namespace navcal::core {

namespace {

std::string ReadWhole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

TrajectoryFormat ParseTrajectoryFormat(const std::string& text, const std::string& field) {
  if (text == "auto") return TrajectoryFormat::kAuto;
  if (text == "tum") return TrajectoryFormat::kTum;
  if (text == "kitti") return TrajectoryFormat::kKitti;
  if (text == "csv") return TrajectoryFormat::kCsv;
  if (text == "mcap") return TrajectoryFormat::kMcap;
  throw InputError(field + ": '" + text + "' is not one of auto, tum, kitti, csv, mcap");
}

void TrajectoryReadConfig::Validate() const {
  if (!times_path.empty() && format != TrajectoryFormat::kAuto && format != TrajectoryFormat::kKitti)
    throw InputError("times file '" + times_path + "': only KITTI poses take a times file");
}

TrajectoryFormat DetectTrajectoryFormat(const std::string& bytes, const std::string& source) {
  if (bytes.compare(0, kMcapMagic.size(), kMcapMagic) == 0) return TrajectoryFormat::kMcap;
  std::istringstream in(bytes);
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (number == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    if (line.find(',') != std::string::npos) return TrajectoryFormat::kCsv;
    std::istringstream fields(line);
    std::size_t count = 0;
    for (std::string token; fields >> token;) ++count;
    if (count == 8) return TrajectoryFormat::kTum;
    if (count == 12) return TrajectoryFormat::kKitti;
    throw InputError(source + ":" + std::to_string(number) + ": " + std::to_string(count) +
                     " fields: neither TUM (8), KITTI (12) nor CSV (a header with commas)");
  }
  throw InputError(source + ": no trajectory data (empty file)");
}

PoseTrack ReadPoseTrack(const std::string& path, const TrajectoryReadConfig& config) {
  config.Validate();
  const std::string bytes = ReadWhole(path);
  const TrajectoryFormat format =
      config.format == TrajectoryFormat::kAuto ? DetectTrajectoryFormat(bytes, path) : config.format;
  if (!config.times_path.empty() && format != TrajectoryFormat::kKitti)
    throw InputError(config.times_path + ": a times file is given, but " + path + " is not KITTI poses");
  switch (format) {
    case TrajectoryFormat::kTum:
      return ParseTum(bytes, path);
    case TrajectoryFormat::kKitti:
      return config.times_path.empty()
                 ? ParseKitti(bytes, path)
                 : ParseKitti(bytes, path, ParseKittiTimes(ReadWhole(config.times_path), config.times_path));
    case TrajectoryFormat::kCsv:
      return ParseCsvTrajectory(bytes, path);
    case TrajectoryFormat::kMcap:
    case TrajectoryFormat::kAuto:
      break;
  }
  return ReadMcapTrajectory(bytes, path, config.mcap);
}

TrajectoryFormat FormatForOutput(const std::string& path) {
  if (EndsWith(path, ".tum") || EndsWith(path, ".txt")) return TrajectoryFormat::kTum;
  if (EndsWith(path, ".csv")) return TrajectoryFormat::kCsv;
  if (EndsWith(path, ".kitti")) return TrajectoryFormat::kKitti;
  if (EndsWith(path, ".mcap")) return TrajectoryFormat::kMcap;
  throw InputError(path + ": output format unknown: the name must end in .tum, .txt, .csv, .kitti or .mcap");
}

std::string FormatPoseTrack(const PoseTrack& track, TrajectoryFormat format, const std::string& topic) {
  switch (format) {
    case TrajectoryFormat::kTum:
      return FormatTum(track);
    case TrajectoryFormat::kKitti:
      return FormatKitti(track);
    case TrajectoryFormat::kCsv:
      return FormatCsvTrajectory(track);
    case TrajectoryFormat::kMcap:
    case TrajectoryFormat::kAuto:
      break;
  }
  return FormatMcapTrajectory(track, topic, "floor");
}

}  // namespace navcal::core
