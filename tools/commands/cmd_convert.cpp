// navcal convert IN [--topic T] [--frame F --child-frame C] [--times F] [--format F] --out OUT
// Any trajectory navcal reads (TUM, KITTI, CSV, MCAP bag) to TUM (.tum/.txt), CSV (.csv), KITTI
// (.kitti) or MCAP (.mcap, geometry_msgs/msg/PoseStamped on --out-topic in frame "floor"), by
// OUT's extension. A trajectory without heading stays one without.
#include <iostream>

#include "core/base/atomic_file.hpp"
#include "core/trajectory/trajectory_file.hpp"
#include "tools/commands/command.hpp"

namespace navcal::tools {
namespace {

struct ConvertOptions {
  std::string in, out, format = "auto", times, topic, frame, child_frame, out_topic = "/navcal/pose";
};

int RunConvert(const ConvertOptions& o) {
  core::TrajectoryReadConfig read;
  read.format = core::ParseTrajectoryFormat(o.format);
  read.times_path = o.times;
  read.mcap = {o.topic, o.frame, o.child_frame};
  const core::TrajectoryFormat out_format = core::FormatForOutput(o.out);
  const core::PoseTrack track = core::ReadPoseTrack(o.in, read);
  if (!track.note.empty()) std::cerr << "navcal: " << o.in << ": " << track.note << "\n";
  core::WriteFileAtomic(o.out, core::FormatPoseTrack(track, out_format, o.out_topic));
  if (out_format == core::TrajectoryFormat::kKitti)
    std::cerr << "navcal: " << o.out << ": KITTI poses carry no times (the first pose's time was "
              << track.poses.front().t_s << " s)\n";
  return 0;
}

}  // namespace

void AddConvertCommand(CLI::App& app, CommandRun* run) {
  auto options = std::make_shared<ConvertOptions>();
  CLI::App* cmd = app.add_subcommand("convert", Describe("convert"));
  cmd->add_option("in", options->in, "input trajectory: TUM, KITTI poses, CSV or an MCAP bag")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", options->out, "output file: .tum/.txt, .csv, .kitti or .mcap")->required();
  cmd->add_option("--format", options->format, "input format: auto (told by content, default), tum, kitti, csv, mcap");
  cmd->add_option("--times", options->times, "KITTI input: its times.txt (else frame k at k x 0.1 s)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--topic", options->topic, "MCAP input: the topic (default: the only pose topic)");
  cmd->add_option("--frame", options->frame, "MCAP tf2_msgs/TFMessage input: header frame_id");
  cmd->add_option("--child-frame", options->child_frame, "MCAP tf2_msgs/TFMessage input: child_frame_id");
  cmd->add_option("--out-topic", options->out_topic, "MCAP output: the PoseStamped topic (default /navcal/pose)");
  cmd->callback([options, run] { *run = [options] { return RunConvert(*options); }; });
}

}  // namespace navcal::tools
