#pragma once

#include <filesystem>
#include <string>

#include <unistd.h>

namespace navcal::test {

/// An empty folder `<temp>/<tag>_<pid>` for one test process (CTest runs several at once).
inline std::filesystem::path FreshProcessDir(const std::string& tag) {
  const auto dir = std::filesystem::temp_directory_path() / (tag + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace navcal::test
