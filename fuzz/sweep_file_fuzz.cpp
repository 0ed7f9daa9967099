// Fuzz target: a sweep file (tools/sweep/sweep_spec.hpp) with its base scenario inline, through a
// file as `navcal sweep` reads it. Combinations are checked too (bounded by the job limit).
#include <fstream>
#include <string>

#include "fuzz/fuzz_check.hpp"
#include "tools/sweep/sweep_spec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace navcal;
  static const std::string path = fuzz::ScratchFile("sweep") + ".yaml";
  std::ofstream(path, std::ios::binary) << fuzz::Text(data, size);
  fuzz::ParseOrRefuse([&] {
    const tools::SweepSpec spec = tools::LoadSweepSpec(path);
    fuzz::Check(spec.JobCount() >= 1, "at least one job");
    fuzz::Check(spec.seeds >= 1, "seeds >= 1");
  });
  return 0;
}
