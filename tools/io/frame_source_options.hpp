#pragma once

#include <memory>
#include <string>

#include "core/io/frame_sources.hpp"

namespace navcal::tools {

/// Where a command's frames come from: exactly one of a video file, a camera device or an image
/// glob, with the options each takes. detect, track and capture-points all read frames through
/// this one struct and OpenFrameSource, so they take the same camera options.
struct FrameSourceOptions {
  std::string video;          ///< video file; frame times from frames.csv beside it, else index / fps
  std::string camera;         ///< camera device: index ("0") or path ("/dev/video2")
  std::string images;         ///< image glob ("shots/*.png", sorted by name), where a command takes images
  std::string frames_csv;     ///< frame times (frame,t_s) for the video instead of frames.csv beside it
  double fps = 0.0;           ///< file times are index / fps; a camera is asked for this rate; 0: default
  core::CameraConfig device;  ///< camera: requested size, exposure, gain, frame limit (`device.device` unused)
};

/// Opens the one source `options` names. `command` prefixes the camera's warnings on stderr.
/// Throws InputError when none or several are named, or the source cannot be opened.
std::unique_ptr<core::FrameSource> OpenFrameSource(const FrameSourceOptions& options, const std::string& command);

}  // namespace navcal::tools
