#pragma once

#include <string>

#include "core/trajectory/mcap_trajectory.hpp"
#include "core/trajectory/pose_track.hpp"

namespace navcal::core {

/// The trajectory file formats navcal reads and writes.
enum class TrajectoryFormat { kAuto, kTum, kKitti, kCsv, kMcap };
/// "auto", "tum", "kitti", "csv" or "mcap"; throws InputError naming `field` otherwise.
TrajectoryFormat ParseTrajectoryFormat(const std::string& text, const std::string& field = "--format");

/// How to read one trajectory file.
struct TrajectoryReadConfig {
  TrajectoryFormat format = TrajectoryFormat::kAuto;  ///< kAuto: told by content
  std::string times_path;                             ///< KITTI: a times.txt (empty: frame k at k x 0.1 s)
  McapSelection mcap;                                 ///< MCAP: topic, TF frames
  /// Throws InputError when the options do not fit the format (a times file for a TUM file).
  void Validate() const;
};

/// The format of file content: MCAP by its magic bytes; text by its first data line: a comma
/// means CSV, 8 fields TUM, 12 fields KITTI. Throws InputError naming the file and line otherwise.
TrajectoryFormat DetectTrajectoryFormat(const std::string& bytes, const std::string& source);

/// Reads a trajectory file of any supported format. Throws InputError naming the file.
PoseTrack ReadPoseTrack(const std::string& path, const TrajectoryReadConfig& config = {});

/// The format for an output file name: .tum or .txt TUM, .csv CSV, .kitti KITTI, .mcap MCAP;
/// throws InputError otherwise.
TrajectoryFormat FormatForOutput(const std::string& path);
/// A trajectory as the bytes of `format` (MCAP: PoseStamped on `topic` in frame "floor").
std::string FormatPoseTrack(const PoseTrack& track, TrajectoryFormat format, const std::string& topic = "/navcal/pose");

}  // namespace navcal::core
