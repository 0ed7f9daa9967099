#include "sim/camera/static_render_file.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>

#include "core/base/atomic_file.hpp"

namespace navcal::sim {
namespace {

constexpr char kMagic[] = "navcal static render 1\n";

void PutInt(std::string& out, std::int32_t v) { out.append(reinterpret_cast<const char*>(&v), sizeof v); }

void PutMat(std::string& out, const cv::Mat& m) {
  const cv::Mat c = m.isContinuous() ? m : m.clone();
  PutInt(out, c.rows);
  PutInt(out, c.cols);
  PutInt(out, c.type());
  out.append(reinterpret_cast<const char*>(c.data), c.total() * c.elemSize());
}

// Reads from `in` at `at`, advancing it; false when the text is too short.
bool GetInt(const std::string& in, std::size_t& at, std::int32_t& v) {
  if (in.size() - at < sizeof v) return false;
  std::memcpy(&v, in.data() + at, sizeof v);
  at += sizeof v;
  return true;
}

bool GetMat(const std::string& in, std::size_t& at, cv::Mat& m) {
  std::int32_t rows = 0, cols = 0, type = 0;
  if (!GetInt(in, at, rows) || !GetInt(in, at, cols) || !GetInt(in, at, type)) return false;
  if (rows <= 0 || cols <= 0 || rows > 1 << 15 || cols > 1 << 15) return false;
  if (type != CV_32FC1 && type != CV_32FC3) return false;
  m.create(rows, cols, type);
  const std::size_t bytes = m.total() * m.elemSize();
  if (in.size() - at < bytes) return false;
  std::memcpy(m.data, in.data() + at, bytes);
  at += bytes;
  return true;
}

}  // namespace

void WriteStaticRender(const std::string& path, const StaticRender& rendered) {
  std::string out(kMagic);
  PutInt(out, static_cast<std::int32_t>(rendered.renderer_name.size()));
  out += rendered.renderer_name;
  PutMat(out, rendered.rays);
  PutMat(out, rendered.radiance);
  PutMat(out, rendered.electrons);
  core::WriteFileAtomic(path, out);
}

std::optional<StaticRender> ReadStaticRender(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return std::nullopt;
  const std::string in((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const std::size_t magic = sizeof kMagic - 1;
  if (in.compare(0, magic, kMagic) != 0) return std::nullopt;
  std::size_t at = magic;
  std::int32_t name_size = 0;
  if (!GetInt(in, at, name_size) || name_size < 0 || in.size() - at < static_cast<std::size_t>(name_size))
    return std::nullopt;
  StaticRender r;
  r.renderer_name = in.substr(at, static_cast<std::size_t>(name_size));
  at += static_cast<std::size_t>(name_size);
  if (!GetMat(in, at, r.rays) || !GetMat(in, at, r.radiance) || !GetMat(in, at, r.electrons) || at != in.size())
    return std::nullopt;
  return r;
}

}  // namespace navcal::sim
