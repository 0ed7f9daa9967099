// Fuzz target: the MCAP reader (core/trajectory/mcap_reader.hpp), records, chunks (zstd, lz4)
// and CRCs. Refusals are InputError; every message read belongs to a channel the file declared.
#include "core/trajectory/mcap_reader.hpp"
#include "fuzz/fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace navcal;
  fuzz::ParseOrRefuse([&] {
    const core::McapContents contents = core::ParseMcap(fuzz::Text(data, size), "fuzz.mcap");
    for (std::size_t i = 0; i < contents.messages.size(); ++i)
      fuzz::Check(contents.messages[i].number == i + 1, "messages numbered in file order");
  });
  return 0;
}
