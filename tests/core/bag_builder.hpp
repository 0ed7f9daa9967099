#pragma once
// A tiny MCAP + CDR builder written from the specifications for tests, independent of
// core/trajectory (it shares no code with the reader under test). Compression through libzstd
// and liblz4 directly.

#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <lz4frame.h>
#include <zstd.h>

namespace navcal::test {

/// Little-endian CDR body with the 4-byte encapsulation header 00 01 00 00.
class Cdr {
 public:
  Cdr() : bytes_("\x00\x01\x00\x00", 4) {}
  Cdr& F64(double v) {
    Pad(8);
    return Le(&v, 8);
  }
  Cdr& U32(std::uint32_t v) {
    Pad(4);
    return Le(&v, 4);
  }
  Cdr& I32(std::int32_t v) { return U32(static_cast<std::uint32_t>(v)); }
  Cdr& Str(const std::string& s) {
    U32(static_cast<std::uint32_t>(s.size() + 1));
    bytes_ += s;
    bytes_ += '\0';
    return *this;
  }
  /// std_msgs/Header with a stamp in seconds.
  Cdr& Header(double t_s, const std::string& frame) {
    const double sec = std::floor(t_s);
    return I32(static_cast<std::int32_t>(sec))
        .U32(static_cast<std::uint32_t>(std::llround((t_s - sec) * 1e9)))
        .Str(frame);
  }
  /// Point/Vector3 then Quaternion x y z w.
  Cdr& Pose(double x, double y, double z, double qx, double qy, double qz, double qw) {
    return F64(x).F64(y).F64(z).F64(qx).F64(qy).F64(qz).F64(qw);
  }
  const std::string& bytes() const { return bytes_; }

 private:
  void Pad(std::size_t n) {
    while ((bytes_.size() - 4) % n) bytes_ += '\0';
  }
  Cdr& Le(const void* p, std::size_t n) {
    bytes_.append(static_cast<const char*>(p), n);  // the test hosts are little endian
    return *this;
  }
  std::string bytes_;
};

/// MCAP file bytes: records appended by hand, optionally grouped into chunks.
class Bag {
 public:
  Bag() : out_("\x89MCAP0\r\n", 8) { Record(out_, 0x01, Str("ros2") + Str("test")); }
  void Schema(std::uint16_t id, const std::string& name) {
    Record(Target(), 0x03, U16(id) + Str(name) + Str("ros2msg") + Str(""));
  }
  void Channel(std::uint16_t id, std::uint16_t schema, const std::string& topic,
               const std::map<std::string, std::string>& meta = {}) {
    std::string m;
    for (const auto& [k, v] : meta) m += Str(k) + Str(v);
    Record(Target(), 0x04, U16(id) + U16(schema) + Str(topic) + Str("cdr") + Str(m));
  }
  void Message(std::uint16_t channel, std::uint64_t t_ns, const std::string& cdr) {
    Record(Target(), 0x05, U16(channel) + U32(seq_++) + U64(t_ns) + U64(t_ns) + cdr);
  }
  /// Messages after this go into a chunk until EndChunk.
  void BeginChunk() {
    chunk_ = std::string();
    in_chunk_ = true;
  }
  void EndChunk(const std::string& compression) {
    in_chunk_ = false;
    std::string packed = chunk_;
    if (compression == "zstd") {
      packed.resize(ZSTD_compressBound(chunk_.size()));
      packed.resize(ZSTD_compress(packed.data(), packed.size(), chunk_.data(), chunk_.size(), 1));
    } else if (compression == "lz4") {
      packed.resize(LZ4F_compressFrameBound(chunk_.size(), nullptr));
      packed.resize(LZ4F_compressFrame(packed.data(), packed.size(), chunk_.data(), chunk_.size(), nullptr));
    }
    Record(out_, 0x06, U64(0) + U64(0) + U64(chunk_.size()) + U32(0) + Str(compression) + U64(packed.size()) + packed);
  }
  std::string Finish() {
    Record(out_, 0x0F, U32(0));
    Record(out_, 0x02, U64(0) + U64(0) + U32(0));
    return out_ + std::string("\x89MCAP0\r\n", 8);
  }

 private:
  std::string& Target() { return in_chunk_ ? chunk_ : out_; }
  template <typename T>
  static std::string Le(T v) {
    std::string s;
    for (std::size_t i = 0; i < sizeof(T); ++i)
      s += static_cast<char>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xFF);
    return s;
  }
  static std::string U16(std::uint16_t v) { return Le(v); }
  static std::string U32(std::uint32_t v) { return Le(v); }
  static std::string U64(std::uint64_t v) { return Le(v); }
  static std::string Str(const std::string& s) { return U32(static_cast<std::uint32_t>(s.size())) + s; }
  static void Record(std::string& to, std::uint8_t op, const std::string& body) {
    to += static_cast<char>(op);
    to += U64(body.size());
    to += body;
  }
  std::string out_, chunk_;
  bool in_chunk_ = false;
  std::uint32_t seq_ = 0;
};

}  // namespace navcal::test
