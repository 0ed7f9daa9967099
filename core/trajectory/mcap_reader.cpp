#include "core/trajectory/mcap_reader.hpp"

#include <cstring>

#include "core/base/error.hpp"
#include "core/trajectory/chunk_compression.hpp"
#include "core/trajectory/mcap_format.hpp"

namespace navcal::core {

namespace {

/// A bounded little-endian cursor over record bytes; `base` is the offset of data[0] in the file.
class Cursor {
 public:
  Cursor(std::string_view data, std::size_t base, const std::string& source)
      : data_(data), base_(base), source_(source) {}
  bool AtEnd() const { return pos_ == data_.size(); }
  std::size_t Offset() const { return base_ + pos_; }
  std::size_t Left() const { return data_.size() - pos_; }
  std::string_view Bytes(std::uint64_t n, const char* what) {
    if (n > Left())
      throw InputError(source_ + ": truncated at byte " + std::to_string(Offset()) + ": " + what + " needs " +
                       std::to_string(n) + " bytes, " + std::to_string(Left()) + " left");
    const auto out = data_.substr(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return out;
  }
  template <typename T>
  T Int(const char* what) {
    const auto b = Bytes(sizeof(T), what);
    T v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i)
      v |= static_cast<T>(static_cast<T>(static_cast<unsigned char>(b[i])) << (8 * i));
    return v;
  }
  std::string String(const char* what) { return std::string(Bytes(Int<std::uint32_t>(what), what)); }
  std::string_view Rest() { return Bytes(Left(), "record"); }

 private:
  std::string_view data_;
  std::size_t base_;
  const std::string& source_;
  std::size_t pos_ = 0;
};

struct Schema {
  std::string name, encoding;
};

struct State {
  const std::string& source;
  std::map<std::uint16_t, Schema> schemas;
  McapContents out;
};

void ReadRecords(Cursor& in, State& state, bool inside_chunk, bool* saw_footer);

void ReadRecord(std::uint8_t op, Cursor& body, State& s, bool inside_chunk) {
  switch (static_cast<McapOp>(op)) {
    case McapOp::kSchema: {
      const auto id = body.Int<std::uint16_t>("schema id");
      Schema schema;
      schema.name = body.String("schema name");
      schema.encoding = body.String("schema encoding");
      s.schemas[id] = schema;
      return;
    }
    case McapOp::kChannel: {
      McapChannel c;
      c.id = body.Int<std::uint16_t>("channel id");
      const auto schema_id = body.Int<std::uint16_t>("channel schema id");
      c.topic = body.String("channel topic");
      c.message_encoding = body.String("channel message encoding");
      Cursor map(body.Bytes(body.Int<std::uint32_t>("channel metadata"), "channel metadata"), body.Offset(), s.source);
      while (!map.AtEnd()) {
        std::string key = map.String("metadata key");
        c.metadata[key] = map.String("metadata value");
      }
      if (schema_id != 0) {
        const auto it = s.schemas.find(schema_id);
        if (it == s.schemas.end())
          throw InputError(s.source + ": byte " + std::to_string(body.Offset()) + ": channel '" + c.topic +
                           "' refers to schema " + std::to_string(schema_id) + " that was not defined before it");
        c.schema_name = it->second.name;
        c.schema_encoding = it->second.encoding;
      }
      s.out.channels[c.id] = c;
      return;
    }
    case McapOp::kMessage: {
      McapMessage m;
      m.channel_id = body.Int<std::uint16_t>("message channel id");
      body.Int<std::uint32_t>("message sequence");
      m.log_time_ns = body.Int<std::uint64_t>("message log time");
      body.Int<std::uint64_t>("message publish time");
      m.data = std::string(body.Rest());
      m.number = s.out.messages.size() + 1;
      s.out.messages.push_back(std::move(m));
      return;
    }
    case McapOp::kChunk: {
      if (inside_chunk)
        throw InputError(s.source + ": byte " + std::to_string(body.Offset()) + ": chunk inside a chunk");
      const std::size_t at = body.Offset();
      body.Int<std::uint64_t>("chunk start time");
      body.Int<std::uint64_t>("chunk end time");
      const auto size = body.Int<std::uint64_t>("chunk uncompressed size");
      const auto crc = body.Int<std::uint32_t>("chunk crc");
      const std::string compression = body.String("chunk compression");
      const auto records = body.Bytes(body.Int<std::uint64_t>("chunk records"), "chunk records");
      // Hostile sizes must not allocate gigabytes: no real compressor gains more than 1000x here.
      constexpr std::uint64_t kMaxRatio = 1000;
      if (size > (static_cast<std::uint64_t>(records.size()) + 1024) * kMaxRatio)
        throw InputError(s.source + ": chunk at byte " + std::to_string(at) + " claims " + std::to_string(size) +
                         " uncompressed bytes from " + std::to_string(records.size()));
      const std::string what = s.source + ": chunk at byte " + std::to_string(at);
      const std::string plain = DecompressChunk(compression, records, size, what);
      if (crc != 0 && Crc32(plain) != crc) throw InputError(what + ": CRC mismatch (corrupt chunk)");
      Cursor inner(plain, 0, s.source);
      ReadRecords(inner, s, true, nullptr);
      return;
    }
    default:
      return;  // indexes, statistics, attachments, metadata: not needed for poses
  }
}

void ReadRecords(Cursor& in, State& state, bool inside_chunk, bool* saw_footer) {
  while (!in.AtEnd()) {
    const auto op = in.Int<std::uint8_t>("record opcode");
    const auto length = in.Int<std::uint64_t>("record length");
    const std::size_t start = in.Offset();
    Cursor body(in.Bytes(length, "record"), inside_chunk ? 0 : start, state.source);
    if (!inside_chunk && op == static_cast<std::uint8_t>(McapOp::kFooter)) {
      *saw_footer = true;
      return;
    }
    ReadRecord(op, body, state, inside_chunk);
  }
}

}  // namespace

McapContents ParseMcap(const std::string& bytes, const std::string& source) {
  if (bytes.size() < kMcapMagic.size() || std::string_view(bytes).substr(0, kMcapMagic.size()) != kMcapMagic)
    throw InputError(source + ": not an MCAP file (no magic bytes)");
  State state{source, {}, {}};
  Cursor in(std::string_view(bytes).substr(kMcapMagic.size()), kMcapMagic.size(), source);
  if (in.Left() > 0 && in.Int<std::uint8_t>("first opcode") != static_cast<std::uint8_t>(McapOp::kHeader))
    throw InputError(source + ": byte 8: the first record is not a Header");
  Cursor rest(std::string_view(bytes).substr(kMcapMagic.size()), kMcapMagic.size(), source);
  bool footer = false;
  ReadRecords(rest, state, false, &footer);
  if (!footer) throw InputError(source + ": truncated: no footer record (the recording did not finish)");
  const std::size_t tail = rest.Left();
  if (tail != kMcapMagic.size() || rest.Bytes(tail, "magic") != kMcapMagic)
    throw InputError(source + ": truncated: no closing magic bytes after the footer");
  return std::move(state.out);
}

}  // namespace navcal::core
