#include "tools/commands/frame_source_flags.hpp"

namespace navcal::tools {

void AddFrameSourceFlags(CLI::App* cmd, FrameSourceOptions& o, bool images) {
  auto* video = cmd->add_option("--video", o.video, "video file (frame times from frames.csv beside it, or index/fps)")
                    ->check(CLI::ExistingFile);
  auto* camera = cmd->add_option("--camera", o.camera, "camera device: index (0) or path (/dev/video2)");
  video->excludes(camera);
  if (images) {
    auto* glob = cmd->add_option("--images", o.images, "image glob, e.g. 'shots/*.png' (sorted by name)");
    video->excludes(glob);
    camera->excludes(glob);
  }
  cmd->add_option("--fps", o.fps, "frame rate: file times are index/fps; a camera is asked for it");
  cmd->add_option("--frames-csv", o.frames_csv, "frame times (frame,t_s) for --video, instead of frames.csv beside it");
  cmd->add_option("--width", o.device.width_px, "camera: requested frame width, pixels");
  cmd->add_option("--height", o.device.height_px, "camera: requested frame height, pixels");
  cmd->add_option("--exposure", o.device.exposure, "camera: manual exposure, backend units");
  cmd->add_option("--gain", o.device.gain, "camera: gain, backend units");
  cmd->add_option("--max-frames", o.device.max_frames, "camera: stop after this many frames (default: until it stops)");
}

}  // namespace navcal::tools
