#pragma once

#include <cstdlib>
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

/// The test program's own folder, FreshProcessDir(`tag`), made at the first call (later calls
/// return it, whatever their tag) and removed when the program ends (the end-to-end runs write
/// videos), unless NAVCAL_KEEP_TEST_OUTPUT is set for a look at the files.
inline std::filesystem::path TestProcessDir(const std::string& tag) {
  struct RemovedAtExit {
    std::filesystem::path dir;
    ~RemovedAtExit() {
      std::error_code ignored;
      if (std::getenv("NAVCAL_KEEP_TEST_OUTPUT") == nullptr) std::filesystem::remove_all(dir, ignored);
    }
  };
  static const RemovedAtExit root{FreshProcessDir(tag)};
  return root.dir;
}

}  // namespace navcal::test
