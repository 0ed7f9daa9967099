#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace navcal::core {

/// Reads an OMG CDR (XCDR1) payload as ROS 2 serialises messages: a 4-byte encapsulation header
/// (0x00 0x00 big endian, 0x00 0x01 little endian), then primitives aligned to their own size
/// relative to the end of the header. Every read past the end throws InputError naming `what`.
class CdrReader {
 public:
  CdrReader(std::string_view payload, std::string what);
  double Float64();
  std::uint32_t Uint32();
  std::int32_t Int32();
  /// A CDR string: uint32 length including the terminating NUL, the bytes, the NUL.
  std::string String();
  /// Skips `count` float64 values (a covariance array).
  void SkipFloat64(std::size_t count);

 private:
  const unsigned char* Take(std::size_t size);
  std::string_view data_;
  std::string what_;
  std::size_t pos_ = 0;
  bool little_endian_ = true;
};

/// Writes a little-endian CDR payload (the layout CdrReader reads).
class CdrWriter {
 public:
  CdrWriter();
  void Float64(double v);
  void Uint32(std::uint32_t v);
  void Int32(std::int32_t v);
  void String(const std::string& s);
  const std::string& bytes() const { return out_; }

 private:
  void Align(std::size_t size);
  void Raw(const void* p, std::size_t size);
  std::string out_;
};

}  // namespace navcal::core
