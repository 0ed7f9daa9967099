#pragma once

#include <CLI/CLI.hpp>

#include "tools/io/frame_source_options.hpp"

namespace navcal::tools {

/// Adds the frame-source flags every frame-reading command takes (--video, --camera and, with
/// `images`, --images; --fps, --frames-csv and the camera's --width, --height, --exposure,
/// --gain, --max-frames) to `cmd`, reading into `options`.
void AddFrameSourceFlags(CLI::App* cmd, FrameSourceOptions& options, bool images);

}  // namespace navcal::tools
