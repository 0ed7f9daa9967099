#include "core/trajectory/cdr.hpp"

#include <algorithm>
#include <bit>
#include <cstring>

#include "core/base/error.hpp"

namespace navcal::core {

namespace {
constexpr std::size_t kHeaderBytes = 4;
constexpr bool kHostLittle = std::endian::native == std::endian::little;
}  // namespace

CdrReader::CdrReader(std::string_view payload, std::string what) : data_(payload), what_(std::move(what)) {
  if (data_.size() < kHeaderBytes) throw InputError(what_ + ": CDR payload shorter than its 4-byte header");
  const auto kind = static_cast<unsigned char>(data_[1]);
  if (data_[0] != 0 || kind > 1)
    throw InputError(what_ + ": not a plain CDR payload (encapsulation " + std::to_string(kind) + ")");
  little_endian_ = kind == 1;
  pos_ = kHeaderBytes;
}

const unsigned char* CdrReader::Take(std::size_t size) {
  const std::size_t offset = pos_ - kHeaderBytes;
  pos_ += (size - offset % size) % size;
  if (pos_ > data_.size() || data_.size() - pos_ < size)
    throw InputError(what_ + ": CDR payload ends early (" + std::to_string(data_.size()) + " bytes)");
  const auto* p = reinterpret_cast<const unsigned char*>(data_.data() + pos_);
  pos_ += size;
  return p;
}

double CdrReader::Float64() {
  unsigned char b[8];
  std::memcpy(b, Take(8), 8);
  if (little_endian_ != kHostLittle) std::reverse(b, b + 8);
  double v;
  std::memcpy(&v, b, 8);
  return v;
}

std::uint32_t CdrReader::Uint32() {
  unsigned char b[4];
  std::memcpy(b, Take(4), 4);
  if (little_endian_ != kHostLittle) std::reverse(b, b + 4);
  std::uint32_t v;
  std::memcpy(&v, b, 4);
  return v;
}

std::int32_t CdrReader::Int32() { return static_cast<std::int32_t>(Uint32()); }

std::string CdrReader::String() {
  const std::uint32_t n = Uint32();
  if (n == 0) return {};
  if (n > data_.size() - pos_)
    throw InputError(what_ + ": CDR string of " + std::to_string(n) + " bytes runs past the end");
  std::string s(data_.substr(pos_, n - 1));
  pos_ += n;
  return s;
}

void CdrReader::SkipFloat64(std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) Take(8);
}

CdrWriter::CdrWriter() : out_("\x00\x01\x00\x00", kHeaderBytes) {}

void CdrWriter::Align(std::size_t size) {
  const std::size_t offset = out_.size() - kHeaderBytes;
  out_.append((size - offset % size) % size, '\0');
}

void CdrWriter::Raw(const void* p, std::size_t size) {
  unsigned char b[8];
  std::memcpy(b, p, size);
  if (!kHostLittle) std::reverse(b, b + size);
  out_.append(reinterpret_cast<const char*>(b), size);
}

void CdrWriter::Float64(double v) {
  Align(8);
  Raw(&v, 8);
}

void CdrWriter::Uint32(std::uint32_t v) {
  Align(4);
  Raw(&v, 4);
}

void CdrWriter::Int32(std::int32_t v) { Uint32(static_cast<std::uint32_t>(v)); }

void CdrWriter::String(const std::string& s) {
  Uint32(static_cast<std::uint32_t>(s.size() + 1));
  out_ += s;
  out_ += '\0';
}

}  // namespace navcal::core
