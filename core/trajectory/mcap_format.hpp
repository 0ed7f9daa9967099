#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace navcal::core {

/// The bytes every MCAP file starts and ends with ("\x89MCAP0\r\n", major version 0).
inline constexpr std::string_view kMcapMagic{"\x89MCAP0\r\n", 8};

/// MCAP record opcodes (mcap.dev/spec) that navcal reads or writes.
enum class McapOp : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kDataEnd = 0x0F,
};

/// CRC-32 (ISO-HDLC, as zlib), the checksum MCAP uses; `crc` continues an earlier one.
std::uint32_t Crc32(std::string_view data, std::uint32_t crc = 0);

}  // namespace navcal::core
