#include "tools/io/frame_source_options.hpp"

#include <iostream>

#include "core/base/error.hpp"

namespace navcal::tools {

std::unique_ptr<core::FrameSource> OpenFrameSource(const FrameSourceOptions& o, const std::string& command) {
  const int given = !o.video.empty() + !o.camera.empty() + !o.images.empty();
  if (given != 1) throw core::InputError(command + ": give exactly one of --video, --camera, --images");
  if (!(o.fps >= 0)) throw core::InputError("--fps: must be > 0");
  if (!o.video.empty()) {
    core::VideoFileConfig c;
    c.path = o.video;
    c.fps = o.fps;
    c.frames_csv = o.frames_csv;
    return std::make_unique<core::VideoFileSource>(c);
  }
  if (!o.images.empty()) {
    core::ImageSequenceConfig c;
    c.pattern = o.images;
    if (o.fps > 0) c.fps = o.fps;
    return std::make_unique<core::ImageSequenceSource>(c);
  }
  core::CameraConfig c = o.device;
  c.device = o.camera;
  c.fps = o.fps;
  auto camera = std::make_unique<core::CameraSource>(c);
  for (const auto& w : camera->warnings()) std::cerr << "navcal " << command << ": " << w << "\n";
  return camera;
}

}  // namespace navcal::tools
