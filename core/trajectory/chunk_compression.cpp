#include "core/trajectory/chunk_compression.hpp"

#include <stdexcept>

#include <lz4frame.h>
#include <zstd.h>

#include "core/base/error.hpp"

namespace navcal::core {

std::string DecompressChunk(const std::string& compression, std::string_view data, std::uint64_t size,
                            const std::string& what) {
  if (compression.empty()) {
    if (data.size() != size)
      throw InputError(what + ": uncompressed chunk of " + std::to_string(data.size()) + " bytes, header says " +
                       std::to_string(size));
    return std::string(data);
  }
  std::string out(size, '\0');
  if (compression == "zstd") {
    const std::size_t n = ZSTD_decompress(out.data(), out.size(), data.data(), data.size());
    if (ZSTD_isError(n)) throw InputError(what + ": zstd chunk does not decompress: " + ZSTD_getErrorName(n));
    if (n != size)
      throw InputError(what + ": zstd chunk gives " + std::to_string(n) + " bytes, header says " +
                       std::to_string(size));
    return out;
  }
  if (compression == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)))
      throw std::runtime_error("lz4: cannot create a decompression context");
    std::size_t produced = 0, consumed = 0, hint = 1;
    while (hint != 0 && consumed < data.size()) {
      std::size_t dst = out.size() - produced, src = data.size() - consumed;
      hint = LZ4F_decompress(ctx, out.data() + produced, &dst, data.data() + consumed, &src, nullptr);
      if (LZ4F_isError(hint)) {
        const std::string why = LZ4F_getErrorName(hint);
        LZ4F_freeDecompressionContext(ctx);
        throw InputError(what + ": lz4 chunk does not decompress: " + why);
      }
      produced += dst, consumed += src;
      if (dst == 0 && src == 0) break;  // no progress: the output is full or the input ends early
    }
    LZ4F_freeDecompressionContext(ctx);
    if (hint != 0 || produced != size)
      throw InputError(what + ": lz4 chunk gives " + std::to_string(produced) + " bytes, header says " +
                       std::to_string(size));
    return out;
  }
  throw InputError(what + ": chunk compression '" + compression + "' is not supported (none, zstd, lz4)");
}

std::string CompressChunk(const std::string& compression, std::string_view data) {
  if (compression.empty()) return std::string(data);
  if (compression == "zstd") {
    std::string out(ZSTD_compressBound(data.size()), '\0');
    const std::size_t n = ZSTD_compress(out.data(), out.size(), data.data(), data.size(), 3);
    if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
    out.resize(n);
    return out;
  }
  if (compression == "lz4") {
    std::string out(LZ4F_compressFrameBound(data.size(), nullptr), '\0');
    const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), data.data(), data.size(), nullptr);
    if (LZ4F_isError(n)) throw std::runtime_error(std::string("lz4: ") + LZ4F_getErrorName(n));
    out.resize(n);
    return out;
  }
  throw std::invalid_argument("chunk compression '" + compression + "' is not one of none, zstd, lz4");
}

}  // namespace navcal::core
