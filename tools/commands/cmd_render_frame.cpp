// navcal render-frame SCENARIO.yaml --t SECONDS --out frame.png [--undistorted]
#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "core/base/atomic_file.hpp"
#include "core/base/error.hpp"
#include "sim/camera/camera.hpp"
#include "sim/scenario/scenario.hpp"
#include "tools/commands/command.hpp"

namespace navcal::tools {
namespace {

struct RenderFrameOptions {
  std::string scenario, out;
  double t_s = 0.0;
  bool undistorted = false;
};

// One frame of the scenario's camera with every robot standing at the scenario's start pose
// (robot i offset 0.3 m along y so several robots stay apart). --undistorted renders the same
// camera with every distortion term zeroed: the ideal pinhole view with the same intrinsics.
int RunRenderFrame(const RenderFrameOptions& o) {
  const sim::Scenario scenario = sim::LoadScenario(o.scenario);
  if (!(o.t_s >= 0.0) || !std::isfinite(o.t_s)) throw core::InputError("--t: must be a time >= 0 in seconds");
  const std::string ext = o.out.size() >= 4 ? o.out.substr(o.out.size() - 4) : "";
  if (ext != ".png" && ext != ".PNG") throw core::InputError("--out: " + o.out + ": must be a .png file");
  const sim::CameraConfig camera = o.undistorted ? sim::WithoutDistortion(scenario.camera) : scenario.camera;
  sim::SimulatedCamera sim_camera(camera, scenario.scene, scenario.sensor, scenario.seed);
  const std::vector<double>& start = scenario.drive.start_mm;
  const core::Pose2 pose{start.at(0) / 1000.0, start.at(1) / 1000.0,
                         scenario.drive.start_heading_deg * std::numbers::pi / 180.0};
  const cv::Mat frame = sim_camera.Render(o.t_s, [&](int robot, double) {
    return core::Pose2{pose.x_m, pose.y_m + 0.3 * robot, pose.theta_rad};
  });
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", frame, png)) throw std::runtime_error("cannot encode the frame as PNG");
  core::WriteFileAtomic(o.out, std::string(png.begin(), png.end()));
  return 0;
}

}  // namespace

void AddRenderFrameCommand(CLI::App& app, CommandRun* run) {
  auto options = std::make_shared<RenderFrameOptions>();
  CLI::App* cmd = app.add_subcommand("render-frame", Describe("render-frame"));
  cmd->add_option("scenario", options->scenario, "scenario file (YAML)")->required();
  cmd->add_option("--t", options->t_s, "time of the frame's exposure start, seconds");
  cmd->add_option("--out", options->out, "PNG file to write")->required();
  cmd->add_flag("--undistorted", options->undistorted, "the same camera without lens distortion");
  cmd->callback([options, run] { *run = [options] { return RunRenderFrame(*options); }; });
}

}  // namespace navcal::tools
