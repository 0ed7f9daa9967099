#include "core/trajectory/mcap_writer.hpp"

#include <algorithm>

#include "core/base/error.hpp"
#include "core/trajectory/chunk_compression.hpp"
#include "core/trajectory/mcap_format.hpp"

namespace navcal::core {

namespace {

template <typename T>
void Put(std::string& out, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i)
    out += static_cast<char>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xFFu);
}

void PutString(std::string& out, const std::string& s) {
  Put(out, static_cast<std::uint32_t>(s.size()));
  out += s;
}

void PutRecord(std::string& out, McapOp op, const std::string& body) {
  Put(out, static_cast<std::uint8_t>(op));
  Put(out, static_cast<std::uint64_t>(body.size()));
  out += body;
}

}  // namespace

void McapWriterConfig::Validate() const {
  if (compression != "" && compression != "zstd" && compression != "lz4")
    throw InputError("mcap compression: '" + compression + "' is not one of none, zstd, lz4");
  if (chunk_bytes == 0) throw InputError("mcap chunk_bytes: 0 is not a chunk size");
}

McapWriter::McapWriter(McapWriterConfig config, const std::string& profile) : config_(std::move(config)) {
  config_.Validate();
  out_ = std::string(kMcapMagic);
  std::string header;
  PutString(header, profile);
  PutString(header, "navcal");
  PutRecord(out_, McapOp::kHeader, header);
}

std::uint16_t McapWriter::AddSchema(const std::string& name, const std::string& encoding, const std::string& data) {
  std::string body;
  const std::uint16_t id = next_schema_++;
  Put(body, id);
  PutString(body, name);
  PutString(body, encoding);
  PutString(body, data);
  PutRecord(out_, McapOp::kSchema, body);
  return id;
}

std::uint16_t McapWriter::AddChannel(std::uint16_t schema_id, const std::string& topic,
                                     const std::string& message_encoding,
                                     const std::map<std::string, std::string>& metadata) {
  std::string body, map;
  const std::uint16_t id = next_channel_++;
  Put(body, id);
  Put(body, schema_id);
  PutString(body, topic);
  PutString(body, message_encoding);
  for (const auto& [key, value] : metadata) PutString(map, key), PutString(map, value);
  PutString(body, map);
  PutRecord(out_, McapOp::kChannel, body);
  return id;
}

void McapWriter::AddMessage(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                            const std::string& data) {
  std::string body;
  Put(body, channel_id);
  Put(body, sequence_++);
  Put(body, log_time_ns);
  Put(body, publish_time_ns);
  body += data;
  if (!config_.chunked) {
    PutRecord(out_, McapOp::kMessage, body);
    return;
  }
  chunk_start_ns_ = chunk_.empty() ? log_time_ns : std::min(chunk_start_ns_, log_time_ns);
  chunk_end_ns_ = chunk_.empty() ? log_time_ns : std::max(chunk_end_ns_, log_time_ns);
  PutRecord(chunk_, McapOp::kMessage, body);
  if (chunk_.size() >= config_.chunk_bytes) FlushChunk();
}

void McapWriter::FlushChunk() {
  if (chunk_.empty()) return;
  const std::string packed = CompressChunk(config_.compression, chunk_);
  std::string body;
  Put(body, chunk_start_ns_);
  Put(body, chunk_end_ns_);
  Put(body, static_cast<std::uint64_t>(chunk_.size()));
  Put(body, Crc32(chunk_));
  PutString(body, config_.compression);
  Put(body, static_cast<std::uint64_t>(packed.size()));
  body += packed;
  PutRecord(out_, McapOp::kChunk, body);
  chunk_.clear();
}

std::string McapWriter::Finish() {
  FlushChunk();
  std::string data_end;
  Put(data_end, Crc32(out_));
  PutRecord(out_, McapOp::kDataEnd, data_end);
  std::string footer;
  Put(footer, std::uint64_t{0});  // no summary section
  Put(footer, std::uint64_t{0});
  Put(footer, std::uint32_t{0});
  PutRecord(out_, McapOp::kFooter, footer);
  out_ += kMcapMagic;
  return std::move(out_);
}

}  // namespace navcal::core
