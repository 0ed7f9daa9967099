#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace navcal::core {

/// Decompresses an MCAP chunk: `compression` "" (none), "zstd" (a Zstandard frame) or "lz4" (an
/// LZ4 frame), into exactly `size` bytes. Throws InputError naming `what` for another
/// compression, corrupt data or a size mismatch. The only file that includes libzstd and liblz4.
std::string DecompressChunk(const std::string& compression, std::string_view data, std::uint64_t size,
                            const std::string& what);
/// Compresses chunk records with "" , "zstd" or "lz4"; throws std::invalid_argument otherwise.
std::string CompressChunk(const std::string& compression, std::string_view data);

}  // namespace navcal::core
