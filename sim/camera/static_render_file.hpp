#pragma once

#include <optional>
#include <string>

#include "sim/camera/camera.hpp"

namespace navcal::sim {

/// A camera's static render on disk, so that runs of the same rig (a sweep's jobs that differ
/// only in detector or calibration settings) need not render it again. Binary, native byte
/// order: a cache for one machine, not an exchange format. Written atomically.
void WriteStaticRender(const std::string& path, const StaticRender& rendered);

/// The render written at `path`, or nothing if the file is missing, cut short or not one.
std::optional<StaticRender> ReadStaticRender(const std::string& path);

}  // namespace navcal::sim
