#pragma once

#include <cstdint>
#include <map>
#include <string>

namespace navcal::core {

/// How McapWriter lays out the data section.
struct McapWriterConfig {
  bool chunked = true;                ///< messages in Chunk records (false: bare Message records)
  std::string compression = "zstd";   ///< chunk compression: "" (none), "zstd" or "lz4"
  std::size_t chunk_bytes = 1 << 20;  ///< a chunk is closed once its records exceed this, bytes
  /// Throws InputError naming the field and its bad value.
  void Validate() const;
};

/// Builds an MCAP file in memory (mcap.dev/spec): magic, Header, Schema and Channel records,
/// messages (chunked and compressed as configured, CRCs set), DataEnd, Footer without a summary
/// section, magic. Readers that need a summary (indexed seeking) rebuild it with `mcap recover`.
class McapWriter {
 public:
  explicit McapWriter(McapWriterConfig config = {}, const std::string& profile = "ros2");
  /// Adds a schema; returns its id (1, 2, ...).
  std::uint16_t AddSchema(const std::string& name, const std::string& encoding, const std::string& data);
  /// Adds a channel; returns its id (0, 1, ...).
  std::uint16_t AddChannel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                           const std::map<std::string, std::string>& metadata = {});
  void AddMessage(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                  const std::string& data);
  /// Closes the file and returns its bytes; the writer is spent afterwards.
  std::string Finish();

 private:
  void FlushChunk();
  McapWriterConfig config_;
  std::string out_;
  std::string chunk_;
  std::uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  std::uint16_t next_schema_ = 1, next_channel_ = 0;
  std::uint32_t sequence_ = 0;
};

}  // namespace navcal::core
