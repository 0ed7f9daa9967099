#pragma once

#include <string>

namespace navcal::core {

/// Writes `content` to `path` through a temporary file in the same folder and a rename, so that a
/// reader never sees a half-written file. Creates missing parent folders. Throws
/// std::runtime_error on an I/O failure.
void WriteFileAtomic(const std::string& path, const std::string& content);

}  // namespace navcal::core
