#include "core/detection/marker_detector.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <tuple>
#include <type_traits>

#if defined(__SSE2__) && !defined(NAVCAL_SCALAR_SCAN)
#include <emmintrin.h>  // SSE2: always present on x86-64
#endif

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/base/error.hpp"
#include "core/detection/glare_mask.hpp"

namespace navcal::core {

namespace {

// Sum and number of the pixels below `threshold` on the border of columns [x0, x1] x rows [y0, y1]:
// its first and last rows, and its first and last columns between them.
inline void RingBelow(const cv::Mat& grey, int x0, int x1, int y0, int y1, int threshold, std::int64_t& sum,
                      std::int64_t& n) {
  const auto add = [&](int v) {
    const bool below = v < threshold;
    sum += below ? v : 0;
    n += below ? 1 : 0;
  };
  for (int y = y0; y <= y1; ++y) {
    const std::uint8_t* row = grey.ptr<std::uint8_t>(y);
    if (y == y0 || y == y1) {
      for (int x = x0; x <= x1; ++x) add(row[x]);
    } else {
      add(row[x0]);
      if (x1 != x0) add(row[x1]);
    }
  }
}

#if defined(__SSE2__) && !defined(NAVCAL_SCALAR_SCAN)
constexpr bool kSimdScan = true;

// First column >= x in [x, w) whose grey level is >= threshold, or w. Dark spans are skipped 64
// bytes per step: v >= t exactly when max(v, t) == v, so one compare of the byte-wise maximum of
// four vectors tells whether any of 64 pixels is bright. Only SSE2, which every x86-64 CPU has.
inline int NextBright(const std::uint8_t* row, int x, int w, int threshold) {
  const __m128i tv = _mm_set1_epi8(static_cast<char>(threshold));
  while (x + 64 <= w) {
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x));
    const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x + 16));
    const __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x + 32));
    const __m128i d = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x + 48));
    const __m128i m = _mm_max_epu8(_mm_max_epu8(a, b), _mm_max_epu8(c, d));
    if (_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(m, tv), m)) != 0) break;
    x += 64;
  }
  while (x + 16 <= w) {
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x));
    const int bits = _mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(a, tv), a));
    if (bits != 0) return x + __builtin_ctz(static_cast<unsigned>(bits));
    x += 16;
  }
  if (x < w && w >= 16) {
    // The last 1..15 columns: the 16 bytes that end the row, the ones before x masked off.
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + w - 16));
    const unsigned bits =
        static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(a, tv), a))) >> (x - (w - 16));
    return bits != 0 ? x + __builtin_ctz(bits) : w;
  }
  while (x < w && row[x] < threshold) ++x;
  return x;
}

// Bit i set when p[i] >= threshold, for the 16 bytes at p.
inline unsigned BrightBits16(const std::uint8_t* p, int threshold) {
  const __m128i tv = _mm_set1_epi8(static_cast<char>(threshold));
  const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  return static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(a, tv), a)));
}

// First column >= x in [x, w) whose grey level is below threshold, or w.
inline int NextDark(const std::uint8_t* row, int x, int w, int threshold) {
  for (; x + 16 <= w; x += 16) {
    const unsigned dark = ~BrightBits16(row + x, threshold) & 0xffffu;
    if (dark != 0) return x + __builtin_ctz(dark);
  }
  while (x < w && row[x] >= threshold) ++x;
  return x;
}

// Whether any of the w >= 16 columns of `row` is at or above threshold: the byte-wise maximum of
// the row, 16 columns a step (the last step ends at the row's end), compared once.
inline bool AnyBright(const std::uint8_t* row, int w, int threshold) {
  const auto load = [row](int x) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x)); };
  const __m128i tv = _mm_set1_epi8(static_cast<char>(threshold));
  if (w <= 64) {
    // A tracking window's row: four steps, overlapping where the row is shorter, with no loop.
    const __m128i m = _mm_max_epu8(_mm_max_epu8(load(0), load(std::min(16, w - 16))),
                                   _mm_max_epu8(load(std::min(32, w - 16)), load(w - 16)));
    return _mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(m, tv), m)) != 0;
  }
  __m128i m = load(w - 16);
  int x = 0;
  for (; x + 64 < w; x += 64) {
    m = _mm_max_epu8(_mm_max_epu8(m, _mm_max_epu8(load(x), load(x + 16))), _mm_max_epu8(load(x + 32), load(x + 48)));
  }
  for (; x + 16 < w; x += 16) m = _mm_max_epu8(m, load(x));
  return _mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(m, tv), m)) != 0;
}

// Brightest grey level of columns [x0, x1].
inline int RowMax(const std::uint8_t* row, int x0, int x1) {
  int x = x0;
  int peak = 0;
  if (x1 - x0 + 1 >= 16) {
    __m128i m = _mm_setzero_si128();
    for (; x + 16 <= x1 + 1; x += 16) m = _mm_max_epu8(m, _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x)));
    m = _mm_max_epu8(m, _mm_srli_si128(m, 8));
    m = _mm_max_epu8(m, _mm_srli_si128(m, 4));
    m = _mm_max_epu8(m, _mm_srli_si128(m, 2));
    m = _mm_max_epu8(m, _mm_srli_si128(m, 1));
    peak = _mm_cvtsi128_si32(m) & 0xff;
  }
  for (; x <= x1; ++x) peak = std::max(peak, static_cast<int>(row[x]));
  return peak;
}

// Sum and brightest grey level of columns [x0, x1] of a row `cols` pixels long: 16 columns a step,
// the columns past x1 masked off; where 16 bytes would run past the row, one pixel at a time.
inline void RunSumPeak(const std::uint8_t* row, int x0, int x1, int cols, std::int64_t& sum, int& peak) {
  const __m128i zero = _mm_setzero_si128();
  const __m128i lane = _mm_setr_epi8(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  __m128i s = zero;
  __m128i m = zero;
  int x = x0;
  for (; x <= x1 && x + 16 <= cols; x += 16) {
    const __m128i valid = _mm_cmplt_epi8(lane, _mm_set1_epi8(static_cast<char>(std::min(16, x1 - x + 1))));
    const __m128i v = _mm_and_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x)), valid);
    s = _mm_add_epi64(s, _mm_sad_epu8(v, zero));
    m = _mm_max_epu8(m, v);
  }
  m = _mm_max_epu8(m, _mm_srli_si128(m, 8));
  m = _mm_max_epu8(m, _mm_srli_si128(m, 4));
  m = _mm_max_epu8(m, _mm_srli_si128(m, 2));
  m = _mm_max_epu8(m, _mm_srli_si128(m, 1));
  peak = _mm_cvtsi128_si32(m) & 0xff;
  sum = static_cast<std::int64_t>(_mm_cvtsi128_si64(s)) +
        static_cast<std::int64_t>(_mm_cvtsi128_si64(_mm_srli_si128(s, 8)));
  for (; x <= x1; ++x) {
    sum += row[x];
    peak = std::max(peak, static_cast<int>(row[x]));
  }
}

// Statistics of the centre window (MakeMarker): the sums of grey level v, v x column and v x row,
// and how many pixels are at or above three levels.
struct WindowSums {
  std::int64_t sum = 0;
  std::int64_t sum_x = 0;
  std::int64_t sum_y = 0;
  std::int64_t at_least[3] = {0, 0, 0};
};

// Columns [x0, x1] of rows [y0, y1] of `grey`, levels 1..255. Sixteen pixels a step, summed in
// registers: psadbw for the grey levels (and, times the row, for v x row), pmaddwd for v x column,
// a compare of max(v, level) with v for each count; the last step of a row masks the columns past
// x1, and where 16 bytes would run past the frame's edge the rest is done one pixel at a time.
WindowSums SumWindow(const cv::Mat& grey, int x0, int x1, int y0, int y1, const int (&levels)[3]) {
  WindowSums s;
  const __m128i zero = _mm_setzero_si128();
  const __m128i lane = _mm_setr_epi8(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m128i offset_lo = _mm_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7);
  const __m128i offset_hi = _mm_setr_epi16(8, 9, 10, 11, 12, 13, 14, 15);
  __m128i level_v[3];
  for (int k = 0; k < 3; ++k) level_v[k] = _mm_set1_epi8(static_cast<char>(levels[k]));
  const auto total = [](__m128i v) {
    return static_cast<std::int64_t>(_mm_cvtsi128_si64(v)) +
           static_cast<std::int64_t>(_mm_cvtsi128_si64(_mm_srli_si128(v, 8)));
  };
  __m128i sum = zero;    // two 64-bit lanes
  __m128i sum_y = zero;  // two 64-bit lanes
  __m128i count[3] = {zero, zero, zero};
  std::int64_t sum_x = 0;  // v x (column - x0), exact in 64 bits
  // 16-byte reads from columns below this stay in the row; windows over 2048 columns (none of the
  // size rules admits one) go one pixel at a time, for the 16- and 32-bit lanes' sake.
  const int simd_end = x1 - x0 < 2048 ? std::min(x1 + 1, grey.cols - 15) : x0;
  for (int y = y0; y <= y1; ++y) {
    const std::uint8_t* row = grey.ptr<std::uint8_t>(y);
    __m128i row_sum = zero;
    __m128i row_moment = zero;                  // four 32-bit lanes: < 2^31 for any row of a frame
    __m128i row_count[3] = {zero, zero, zero};  // bytes: one count per 16-column step, at most 255 steps
    int x = x0;
    for (; x < simd_end; x += 16) {
      const int n = std::min(16, x1 - x + 1);
      const __m128i valid = _mm_cmplt_epi8(lane, _mm_set1_epi8(static_cast<char>(n)));
      const __m128i v = _mm_and_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x)), valid);
      row_sum = _mm_add_epi64(row_sum, _mm_sad_epu8(v, zero));
      const __m128i base = _mm_set1_epi16(static_cast<short>(x - x0));
      row_moment =
          _mm_add_epi32(row_moment, _mm_madd_epi16(_mm_unpacklo_epi8(v, zero), _mm_add_epi16(offset_lo, base)));
      row_moment =
          _mm_add_epi32(row_moment, _mm_madd_epi16(_mm_unpackhi_epi8(v, zero), _mm_add_epi16(offset_hi, base)));
      for (int k = 0; k < 3; ++k) {
        const __m128i ge = _mm_and_si128(_mm_cmpeq_epi8(_mm_max_epu8(v, level_v[k]), v), valid);
        row_count[k] = _mm_sub_epi8(row_count[k], ge);
      }
    }
    sum = _mm_add_epi64(sum, row_sum);
    sum_y = _mm_add_epi64(sum_y, _mm_mul_epu32(row_sum, _mm_set1_epi32(y)));
    for (int k = 0; k < 3; ++k) count[k] = _mm_add_epi64(count[k], _mm_sad_epu8(row_count[k], zero));
    row_moment = _mm_add_epi32(row_moment, _mm_srli_si128(row_moment, 8));
    row_moment = _mm_add_epi32(row_moment, _mm_srli_si128(row_moment, 4));
    sum_x += _mm_cvtsi128_si32(row_moment);
    for (; x <= x1; ++x) {  // at the frame's right edge
      const int v = row[x];
      s.sum += v;
      sum_x += static_cast<std::int64_t>(v) * (x - x0);
      s.sum_y += static_cast<std::int64_t>(v) * y;
      for (int k = 0; k < 3; ++k) s.at_least[k] += v >= levels[k];
    }
  }
  s.sum += total(sum);
  s.sum_y += total(sum_y);
  for (int k = 0; k < 3; ++k) s.at_least[k] += total(count[k]);
  s.sum_x = sum_x + s.sum * x0;
  return s;
}

// The runs of a compact blob (FloodCompact), row by row: runs of at most 16 pixels are kept in
// registers, their sum and peak taken once for all of them, and each run's pixels kept to find
// where the peak is; longer runs, or runs at the frame's right edge, are left to the caller.
class RunBytes {
 public:
  // Run k: `len` pixels at p, `readable` bytes of the row from p. False: not kept.
  bool Add(std::size_t k, const std::uint8_t* p, int len, int readable) {
    if (len > 16 || readable < 16) return false;
    const __m128i lane = _mm_setr_epi8(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    const __m128i v = _mm_and_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)),
                                    _mm_cmplt_epi8(lane, _mm_set1_epi8(static_cast<char>(len))));
    runs_[k] = v;
    sum_ = _mm_add_epi64(sum_, _mm_sad_epu8(v, _mm_setzero_si128()));
    max_ = _mm_max_epu8(max_, v);
    return true;
  }
  std::int64_t Sum() const {
    return static_cast<std::int64_t>(_mm_cvtsi128_si64(sum_)) +
           static_cast<std::int64_t>(_mm_cvtsi128_si64(_mm_srli_si128(sum_, 8)));
  }
  int Peak() const {
    __m128i m = _mm_max_epu8(max_, _mm_srli_si128(max_, 8));
    m = _mm_max_epu8(m, _mm_srli_si128(m, 4));
    m = _mm_max_epu8(m, _mm_srli_si128(m, 2));
    m = _mm_max_epu8(m, _mm_srli_si128(m, 1));
    return _mm_cvtsi128_si32(m) & 0xff;
  }
  // The first pixel of kept run k at grey level `level` (1..255), or -1.
  int Find(std::size_t k, int level) const {
    const int bits = _mm_movemask_epi8(_mm_cmpeq_epi8(runs_[k], _mm_set1_epi8(static_cast<char>(level))));
    return bits != 0 ? __builtin_ctz(static_cast<unsigned>(bits)) : -1;
  }

 private:
  __m128i runs_[49];  // NOLINT(modernize-avoid-c-arrays): std::array drops __m128i's alignment attribute
  __m128i sum_ = _mm_setzero_si128();
  __m128i max_ = _mm_setzero_si128();
};

// The centre window of an LED (MakeMarker): at most 16 columns and kMaxRows rows, one SIMD step a
// row. One read of its rows takes the sums of SumWindow and the border's pixels below the threshold
// (RingBelow), and keeps the rows (16 bytes each), so that the counts at the levels set from
// that border (SumWindow's at_least) read them from there, not from the frame again.
class SmallWindow {
 public:
  static constexpr int kMaxRows = 64;
  // Reads columns [x0, x1] of rows [y0, y1] (x0 < x1, y0 < y1). False, having read nothing, where
  // the window is wider than 16 columns or higher than kMaxRows rows, or 16 bytes from x0 would
  // run past the row.
  bool Read(const cv::Mat& grey, int x0, int x1, int y0, int y1, int threshold) {
    if (x1 - x0 >= 16 || x1 <= x0 || y1 <= y0 || y1 - y0 >= kMaxRows || x0 + 16 > grey.cols) return false;
    rows_n_ = y1 - y0 + 1;
    const __m128i zero = _mm_setzero_si128();
    const __m128i lane = _mm_setr_epi8(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    const __m128i valid = _mm_cmplt_epi8(lane, _mm_set1_epi8(static_cast<char>(x1 - x0 + 1)));
    // The border: every column of the first and last rows, the first and last column of the others.
    const __m128i sides =
        _mm_or_si128(_mm_cmpeq_epi8(lane, zero), _mm_cmpeq_epi8(lane, _mm_set1_epi8(static_cast<char>(x1 - x0))));
    const __m128i tv = _mm_set1_epi8(static_cast<char>(threshold));
    __m128i sum = zero;         // two 64-bit lanes
    __m128i prefixes = zero;    // the sums of the running sum after each row: gives v x row
    __m128i columns_lo = zero;  // each column's sum, 16 bits: at most 255 x kMaxRows < 2^15
    __m128i columns_hi = zero;
    __m128i border_sum = zero;
    __m128i border_count = zero;  // bytes: at most kMaxRows a lane
    const auto row = [&](int i, __m128i border) __attribute__((always_inline)) {
      const __m128i v =
          _mm_and_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(grey.ptr<std::uint8_t>(y0 + i) + x0)), valid);
      rows_[i] = v;
      sum = _mm_add_epi64(sum, _mm_sad_epu8(v, zero));
      prefixes = _mm_add_epi64(prefixes, sum);
      columns_lo = _mm_add_epi16(columns_lo, _mm_unpacklo_epi8(v, zero));
      columns_hi = _mm_add_epi16(columns_hi, _mm_unpackhi_epi8(v, zero));
      const __m128i below = _mm_andnot_si128(_mm_cmpeq_epi8(_mm_max_epu8(v, tv), v), border);  // v < threshold
      border_sum = _mm_add_epi64(border_sum, _mm_sad_epu8(_mm_and_si128(v, below), zero));
      border_count = _mm_sub_epi8(border_count, below);
    };
    row(0, valid);
    for (int i = 1; i < rows_n_ - 1; ++i) row(i, sides);
    row(rows_n_ - 1, valid);
    // v x column, from the columns' sums.
    __m128i moment = _mm_add_epi32(_mm_madd_epi16(columns_lo, _mm_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7)),
                                   _mm_madd_epi16(columns_hi, _mm_setr_epi16(8, 9, 10, 11, 12, 13, 14, 15)));
    moment = _mm_add_epi32(moment, _mm_srli_si128(moment, 8));
    moment = _mm_add_epi32(moment, _mm_srli_si128(moment, 4));
    sum_ = Total(sum);
    // Sum over rows i of i x (row sum i) = rows x sum - (the running sums' sum).
    sum_y_ = static_cast<std::int64_t>(y0 + rows_n_) * sum_ - Total(prefixes);
    sum_x_ = _mm_cvtsi128_si32(moment) + sum_ * x0;
    ring_sum_ = Total(border_sum);
    ring_n_ = Total(_mm_sad_epu8(border_count, zero));
    return true;
  }
  std::int64_t ring_sum() const { return ring_sum_; }
  std::int64_t ring_n() const { return ring_n_; }
  // SumWindow's figures, from the rows read; levels 1..255 (columns past x1 are 0 and never count).
  WindowSums Sums(const int (&levels)[3]) const {
    // v >= level exactly when v - 128 > level - 1 - 128 as signed bytes: one compare a level.
    const __m128i flip = _mm_set1_epi8(static_cast<char>(0x80));
    __m128i below_v[3];
    for (int k = 0; k < 3; ++k) below_v[k] = _mm_set1_epi8(static_cast<char>((levels[k] - 1) ^ 0x80));
    __m128i count[3] = {_mm_setzero_si128(), _mm_setzero_si128(), _mm_setzero_si128()};  // bytes
    for (int i = 0; i < rows_n_; ++i) {
      const __m128i v = _mm_xor_si128(rows_[i], flip);
      for (int k = 0; k < 3; ++k) count[k] = _mm_sub_epi8(count[k], _mm_cmpgt_epi8(v, below_v[k]));
    }
    WindowSums s;
    s.sum = sum_;
    s.sum_x = sum_x_;
    s.sum_y = sum_y_;
    for (int k = 0; k < 3; ++k) s.at_least[k] = Total(_mm_sad_epu8(count[k], _mm_setzero_si128()));
    return s;
  }

 private:
  static std::int64_t Total(__m128i v) {
    return static_cast<std::int64_t>(_mm_cvtsi128_si64(v)) +
           static_cast<std::int64_t>(_mm_cvtsi128_si64(_mm_srli_si128(v, 8)));
  }
  __m128i rows_[kMaxRows];  // NOLINT(modernize-avoid-c-arrays): std::array drops __m128i's alignment attribute
  int rows_n_ = 0;
  std::int64_t sum_ = 0, sum_x_ = 0, sum_y_ = 0, ring_sum_ = 0, ring_n_ = 0;
};
#else
constexpr bool kSimdScan = false;

// The portable fallback (no SSE2, or NAVCAL_SCALAR_SCAN): the same contract, one byte at a time.
inline int NextBright(const std::uint8_t* row, int x, int w, int threshold) {
  while (x < w && row[x] < threshold) ++x;
  return x;
}

inline unsigned BrightBits16(const std::uint8_t* p, int threshold) {
  unsigned bits = 0;
  for (int i = 0; i < 16; ++i) bits |= static_cast<unsigned>(p[i] >= threshold) << i;
  return bits;
}

inline int NextDark(const std::uint8_t* row, int x, int w, int threshold) {
  while (x < w && row[x] >= threshold) ++x;
  return x;
}

inline bool AnyBright(const std::uint8_t* row, int w, int threshold) { return NextBright(row, 0, w, threshold) < w; }

inline int RowMax(const std::uint8_t* row, int x0, int x1) {
  int peak = 0;
  for (int x = x0; x <= x1; ++x) peak = std::max(peak, static_cast<int>(row[x]));
  return peak;
}

inline void RunSumPeak(const std::uint8_t* row, int x0, int x1, int /*cols*/, std::int64_t& sum, int& peak) {
  sum = 0;
  peak = 0;
  for (int x = x0; x <= x1; ++x) {
    sum += row[x];
    peak = std::max(peak, static_cast<int>(row[x]));
  }
}

struct WindowSums {
  std::int64_t sum = 0;
  std::int64_t sum_x = 0;
  std::int64_t sum_y = 0;
  std::int64_t at_least[3] = {0, 0, 0};
};

WindowSums SumWindow(const cv::Mat& grey, int x0, int x1, int y0, int y1, const int (&levels)[3]) {
  WindowSums s;
  for (int y = y0; y <= y1; ++y) {
    const std::uint8_t* row = grey.ptr<std::uint8_t>(y);
    for (int x = x0; x <= x1; ++x) {
      const int v = row[x];
      s.sum += v;
      s.sum_x += static_cast<std::int64_t>(v) * x;
      s.sum_y += static_cast<std::int64_t>(v) * y;
      for (int k = 0; k < 3; ++k) s.at_least[k] += v >= levels[k];
    }
  }
  return s;
}

// Reads nothing: the caller takes RingBelow and SumWindow.
class SmallWindow {
 public:
  bool Read(const cv::Mat& /*grey*/, int /*x0*/, int /*x1*/, int /*y0*/, int /*y1*/, int /*threshold*/) {
    return false;
  }
  std::int64_t ring_sum() const { return 0; }
  std::int64_t ring_n() const { return 0; }
  WindowSums Sums(const int (&/*levels*/)[3]) const { return {}; }
};

// Keeps nothing: every run is summed by the caller.
class RunBytes {
 public:
  bool Add(std::size_t /*k*/, const std::uint8_t* /*p*/, int /*len*/, int /*readable*/) { return false; }
  std::int64_t Sum() const { return 0; }
  int Peak() const { return 0; }
  int Find(std::size_t /*k*/, int /*level*/) const { return -1; }
};

#endif

struct BackgroundStats {
  double median = 0.0;
  double sigma = 0.0;
};

// Histogram of the pixels of `region` on a grid: columns region.x + offset + i step, rows likewise.
// Four histograms filled in turn, summed at the end: a floor puts most samples in a few bins, and
// one histogram would make every increment wait for the previous one to the same bin.
std::array<int, 256> GridHistogram(const cv::Mat& grey, cv::Rect region, int step, int offset, int& n) {
  std::array<std::array<int, 256>, 4> h{};
  n = 0;
  const int x_end = region.x + region.width;
  for (int y = region.y + offset; y < region.y + region.height; y += step) {
    const std::uint8_t* row = grey.ptr<std::uint8_t>(y);
    int x = region.x + offset;
    for (; x + 3 * step < x_end; x += 4 * step) {
      ++h[0][row[x]];
      ++h[1][row[x + step]];
      ++h[2][row[x + 2 * step]];
      ++h[3][row[x + 3 * step]];
      n += 4;
    }
    for (; x < x_end; x += step, ++n) ++h[0][row[x]];
  }
  for (std::size_t v = 0; v < 256; ++v) h[0][v] += h[1][v] + h[2][v] + h[3][v];
  return h[0];
}

// Median and robust sigma (1.4826 * median absolute deviation) of a histogram of n samples.
BackgroundStats StatsOf(const std::array<int, 256>& hist, int n) {
  BackgroundStats stats;
  if (n == 0) return stats;
  const int half = (n + 1) / 2;
  int cumulative = 0;
  int median = 0;
  for (; median < 255; ++median) {
    cumulative += hist[static_cast<std::size_t>(median)];
    if (cumulative >= half) break;
  }
  // Interpolate inside the median bin so that a quiet floor gives a non-integer level.
  const int below = cumulative - hist[static_cast<std::size_t>(median)];
  const double in_bin = hist[static_cast<std::size_t>(median)] > 0
                            ? (half - below) / static_cast<double>(hist[static_cast<std::size_t>(median)])
                            : 0.5;
  stats.median = median - 0.5 + in_bin;
  // MAD: smallest d with at least half of the samples within [median - d, median + d].
  int within = hist[static_cast<std::size_t>(median)];
  int d = 0;
  while (within < half && d < 255) {
    ++d;
    if (median - d >= 0) within += hist[static_cast<std::size_t>(median - d)];
    if (median + d <= 255) within += hist[static_cast<std::size_t>(median + d)];
  }
  stats.sigma = std::max(0.5, 1.4826 * d);
  return stats;
}

// Grid step for about `samples` pixels of the region.
int GridStep(cv::Rect region, int samples) {
  const double area = static_cast<double>(region.area());
  return std::max(1, static_cast<int>(std::sqrt(area / std::max(1, samples))));
}

// Median and robust sigma of a grid sample of the region (about `samples` pixels). The LED covers a
// tiny fraction of the frame, so both describe the floor.
BackgroundStats SampleBackground(const cv::Mat& grey, cv::Rect region, int step, int offset) {
  int n = 0;
  const auto hist = GridHistogram(grey, region, step, offset, n);
  return StatsOf(hist, n);
}

// The check grid: every 4th point of the background grid on both axes (1/16 of its samples).
constexpr int kCheckStride = 4;
// Regions (tracking windows) sample at most this many pixels of their own floor.
constexpr int kRegionSamples = 256;

// cv::Mat::empty() without its library call: a tracking window's whole search is a few hundred
// instructions.
bool NoPixels(const cv::Mat& m) {
  return m.data == nullptr || m.dims == 0 || (m.dims <= 2 ? m.rows == 0 || m.cols == 0 : m.total() == 0);
}

// region &= the frame, skipped for the common region already inside it.
void ClipToFrame(cv::Rect& region, const cv::Mat& grey) {
  const bool inside = region.x >= 0 && region.y >= 0 && region.width > 0 && region.height > 0 &&
                      region.width <= grey.cols - region.x && region.height <= grey.rows - region.y;
  if (!inside) region &= cv::Rect(0, 0, grey.cols, grey.rows);
}

// static_cast<int>(std::ceil(x)) without the library's general sequence, for grey levels.
int CeilToInt(double x) {
  if (!(std::abs(x) < 1e9)) return static_cast<int>(std::ceil(x));
  const int t = static_cast<int>(x);  // toward zero
  return t + (static_cast<double>(t) < x ? 1 : 0);
}

int ClampLevel(double level) { return std::clamp(static_cast<int>(std::lround(level)), 1, 255); }

}  // namespace

void MarkerDetectorConfig::Validate() const {
  auto bad = [](const std::string& field, double value) {
    std::ostringstream message;
    message << "detector: " << field << " = " << value << " is out of range";
    throw InputError(message.str());
  };
  if (!auto_threshold && (threshold < 1 || threshold > 255)) bad("threshold (1..255)", threshold);
  if (!(auto_noise_k >= 0.0)) bad("auto_noise_k (>= 0)", auto_noise_k);
  if (auto_min_contrast < 1 || auto_min_contrast > 254) bad("auto_min_contrast (1..254)", auto_min_contrast);
  if (!(auto_min_relative_peak >= 0.0 && auto_min_relative_peak <= 1.0)) {
    bad("auto_min_relative_peak (0..1)", auto_min_relative_peak);
  }
  if (!(auto_peak_fraction >= 0.0 && auto_peak_fraction < 1.0)) bad("auto_peak_fraction (0..1)", auto_peak_fraction);
  if (auto_samples < 16) bad("auto_samples (>= 16)", auto_samples);
  if (auto_refresh_frames < 1) bad("auto_refresh_frames (>= 1)", auto_refresh_frames);
  if (!(auto_refresh_levels > 0.0 && auto_refresh_levels <= 255.0)) {
    bad("auto_refresh_levels (0..255)", auto_refresh_levels);
  }
  if (weighted_margin_px < 0 || weighted_margin_px > 16) bad("weighted_margin_px (0..16)", weighted_margin_px);
  if (min_width_px < 1) bad("min_width_px (>= 1)", min_width_px);
  if (min_height_px < 1) bad("min_height_px (>= 1)", min_height_px);
  if (max_width_px < min_width_px) bad("max_width_px (>= min_width_px)", max_width_px);
  if (max_height_px < min_height_px) bad("max_height_px (>= min_height_px)", max_height_px);
  if (!(min_fill_ratio >= 0.0 && min_fill_ratio <= 1.0)) bad("min_fill_ratio (0..1)", min_fill_ratio);
  if (!(max_aspect_ratio >= 1.0)) bad("max_aspect_ratio (>= 1)", max_aspect_ratio);
  if (min_peak < 0 || min_peak > 255) bad("min_peak (0..255)", min_peak);
  if (max_markers < 1) bad("max_markers (>= 1)", max_markers);
  if (!(max_led_diameter_px >= 1.0 && max_led_diameter_px <= 1000.0)) {
    bad("max_led_diameter_px (1..1000)", max_led_diameter_px);
  }
  if (!(auto_min_shape >= 0.0 && auto_min_shape <= 1.0)) bad("auto_min_shape (0..1)", auto_min_shape);
  if (!(auto_min_relative_score >= 0.0 && auto_min_relative_score <= 1.0)) {
    bad("auto_min_relative_score (0..1)", auto_min_relative_score);
  }
}

MarkerDetector::MarkerDetector(MarkerDetectorConfig config) : config_(config) {
  config_.Validate();
  blobs_.reserve(256);
  prev_runs_.reserve(64);
  cur_runs_.reserve(64);
}

int MarkerDetector::Find(int blob) {
  while (blobs_[static_cast<std::size_t>(blob)].parent != blob) {
    auto& b = blobs_[static_cast<std::size_t>(blob)];
    b.parent = blobs_[static_cast<std::size_t>(b.parent)].parent;  // path halving
    blob = b.parent;
  }
  return blob;
}

void MarkerDetector::Union(int into, int from) {
  Blob& a = blobs_[static_cast<std::size_t>(into)];
  Blob& b = blobs_[static_cast<std::size_t>(from)];
  a.n += b.n;
  a.sum_x += b.sum_x;
  a.sum_y += b.sum_y;
  a.sum_i += b.sum_i;
  a.x0 = std::min(a.x0, b.x0);
  a.x1 = std::max(a.x1, b.x1);
  a.y0 = std::min(a.y0, b.y0);
  a.y1 = std::max(a.y1, b.y1);
  if (b.peak > a.peak) {
    a.peak = b.peak;
    a.peak_x = b.peak_x;
    a.peak_y = b.peak_y;
  }
  b.parent = into;
}

// Joins run [x0, x1] of row y to the runs of the previous row it touches (8-connectivity: the
// column ranges overlap after widening by one pixel), merging their blobs, or starts a new blob.
void MarkerDetector::AddRun(const std::uint8_t* row, int x0, int x1, int y, std::int64_t sum_i, int peak) {
  int label = -1;
  // Runs arrive left to right, so previous-row runs that end left of this one are done for good.
  while (prev_cursor_ < prev_runs_.size() && prev_runs_[prev_cursor_].x1 < x0 - 1) ++prev_cursor_;
  for (std::size_t k = prev_cursor_; k < prev_runs_.size(); ++k) {
    const Run& p = prev_runs_[k];
    if (p.x0 > x1 + 1) break;
    const int root = Find(p.blob);
    if (label < 0) {
      label = root;
    } else if (root != label) {
      Union(label, root);
    }
  }
  if (label < 0) {
    label = static_cast<int>(blobs_.size());
    Blob blob;
    blob.x0 = x0;
    blob.x1 = x1;
    blob.y0 = y;
    blob.y1 = y;
    blob.parent = label;
    blob.seed_x = x0;
    blob.seed_y = y;
    blobs_.push_back(blob);
  }
  Blob& b = blobs_[static_cast<std::size_t>(label)];
  const std::int64_t len = x1 - x0 + 1;
  b.n += len;
  b.sum_x += (static_cast<std::int64_t>(x0) + x1) * len / 2;
  b.sum_y += static_cast<std::int64_t>(y) * len;
  b.sum_i += sum_i;
  b.x0 = std::min(b.x0, x0);
  b.x1 = std::max(b.x1, x1);
  b.y1 = y;
  if (peak > b.peak) {  // where: the run's first pixel at its peak
    b.peak = peak;
    b.peak_x = static_cast<int>(std::find(row + x0, row + x1 + 1, static_cast<std::uint8_t>(peak)) - row);
    b.peak_y = y;
  }
  cur_runs_.push_back({x0, x1, label});
}

// Regions at most this wide (tracking windows, candidate boxes) are searched from test rows
// (FloodScan): their rows lie far apart in memory, every row read is a wait, and most rows are
// never read. Wider regions, a whole frame, are read row after row (Scan), the order in which the
// hardware prefetcher streams the frame ahead of the scan; out of order it waits on every row.
constexpr int kFloodMaxWidthPx = 256;

// One row of the scan: the bright runs of row y within [ox, ox + w), from column ox + x (the pixels
// before it are known to be dark), joined to the previous row's runs.
void MarkerDetector::ScanRow(const cv::Mat& grey, int y, int ox, int w, int x, int threshold) {
  cur_runs_.clear();
  prev_cursor_ = 0;
  const std::uint8_t* row = grey.ptr<std::uint8_t>(y) + ox;
  const auto* masked = mask_ != nullptr ? &mask_->RowIntervals(y) : nullptr;
  while (true) {
    x = NextBright(row, x, w, threshold);
    if (x >= w) break;
    const int start = x;
    std::int64_t sum_i = 0;
    int peak = 0;
    if (masked == nullptr || masked->empty()) {
      for (; x < w && row[x] >= threshold; ++x) {
        const int v = row[x];
        sum_i += v;
        peak = std::max(peak, v);
      }
      AddRun(row - ox, start + ox, x - 1 + ox, y, sum_i, peak);
      continue;
    }
    // A glare mask in this row: masked pixels end a run as dark pixels do.
    int run_start = -1;
    for (; x < w && row[x] >= threshold; ++x) {
      const bool is_masked = mask_->Contains(x + ox, y);
      if (is_masked) {
        if (run_start >= 0) AddRun(row - ox, run_start + ox, x - 1 + ox, y, sum_i, peak);
        run_start = -1;
        continue;
      }
      if (run_start < 0) {
        run_start = x;
        sum_i = 0;
        peak = 0;
      }
      const int v = row[x];
      sum_i += v;
      peak = std::max(peak, v);
    }
    if (run_start >= 0) AddRun(row - ox, run_start + ox, x - 1 + ox, y, sum_i, peak);
  }
  std::swap(prev_runs_, cur_runs_);
}

// One pass over the rows of `region`: the only per-pixel work outside bright runs is the SIMD skip.
// Narrow regions go to FloodScan, which finds the same blobs of the size rule.
void MarkerDetector::Scan(const cv::Mat& grey, cv::Rect region, int threshold) {
  if (region.width <= kFloodMaxWidthPx && config_.min_height_px > 1 && mask_ == nullptr) {
    FloodScan(grey, region, threshold);
  } else {
    ScanEveryRow(grey, region, threshold);
  }
}

// Every blob, whatever its size.
void MarkerDetector::ScanEveryRow(const cv::Mat& grey, cv::Rect region, int threshold) {
  blobs_.clear();
  prev_runs_.clear();
  for (int y = region.y; y < region.y + region.height; ++y) ScanRow(grey, y, region.x, region.width, 0, threshold);
}

// Visited bits of the flood fills over `region`, one per pixel. The bits are cleared word by word
// where they were set (dirty_), so that a whole frame's bitmap costs only what was filled.
void MarkerDetector::ResetVisited(cv::Rect region) {
  for (const std::size_t word : dirty_) visited_[word] = 0;
  dirty_.clear();
  flood_region_ = region;
  flood_words_ = (region.width + 63) / 64;
  const std::size_t size = static_cast<std::size_t>(flood_words_) * static_cast<std::size_t>(region.height);
  if (visited_.size() < size) visited_.resize(size, 0);
}

bool MarkerDetector::Visited(int x, int y) const {
  const int cx = x - flood_region_.x;
  const std::size_t word = static_cast<std::size_t>((y - flood_region_.y) * flood_words_ + cx / 64);
  return (visited_[word] >> (cx % 64) & 1u) != 0;
}

// Marks region columns [x0, x1] of frame row y visited. Inlined, and the columns (never negative)
// divided as unsigned: a tracking window marks one run or two, and the call with signed divisions
// cost 48 instructions a mark (callgrind, 10-marker tracking).
__attribute__((always_inline)) inline void MarkerDetector::MarkVisited(int y, int x0, int x1) {
  std::uint64_t* bits = visited_.data() + static_cast<std::ptrdiff_t>((y - flood_region_.y) * flood_words_);
  const auto u0 = static_cast<unsigned>(x0);
  const auto u1 = static_cast<unsigned>(x1);
  if (u0 / 64 == u1 / 64) {  // the common run, within one word
    std::uint64_t& word = bits[u0 / 64];
    if (word == 0) dirty_.push_back(static_cast<std::size_t>(&word - visited_.data()));
    word |= (~std::uint64_t{0} >> (63 - (u1 - u0))) << (u0 % 64);
    return;
  }
  for (unsigned word = u0 / 64; word <= u1 / 64; ++word) {
    const unsigned lo = std::max(u0, word * 64) - word * 64;
    const unsigned hi = std::min(u1, word * 64 + 63) - word * 64;
    if (bits[word] == 0) dirty_.push_back(static_cast<std::size_t>(bits + word - visited_.data()));
    bits[word] |= (~std::uint64_t{0} >> (63 - (hi - lo))) << lo;
  }
}

namespace {

// Bit i set when column i of `row` (kStrip = 32 or 64 columns, of a row `cols` long from there) is at or above
// `threshold`; 0 past the row's end and past the strip.
template <int kStrip>
inline std::uint64_t BrightBits64(const std::uint8_t* row, int cols, int threshold) {
  static_assert(kStrip == 32 || kStrip == 64);
  if (cols >= kStrip) {
    const std::uint64_t low = static_cast<std::uint64_t>(BrightBits16(row, threshold)) |
                              static_cast<std::uint64_t>(BrightBits16(row + 16, threshold)) << 16;
    if constexpr (kStrip == 32) return low;
    return low | static_cast<std::uint64_t>(BrightBits16(row + 32, threshold)) << 32 |
           static_cast<std::uint64_t>(BrightBits16(row + 48, threshold)) << 48;
  }
  std::uint64_t bits = 0;
  for (int x = 0; x < cols && x < kStrip; ++x) bits |= static_cast<std::uint64_t>(row[x] >= threshold) << x;
  return bits;
}

// A row's bits and their 8-connected reach into the next row: the bit itself and both neighbours.
inline std::uint64_t Reach(std::uint64_t bits) { return bits | bits << 1 | bits >> 1; }

// The run of `bright` that holds every bit of `touch` (nonzero, a subset of bright); 0 when they lie
// in more than one run.
inline std::uint64_t OneRun(std::uint64_t bright, std::uint64_t touch) {
  const int lo = __builtin_ctzll(touch);
  const int hi = 63 - __builtin_clzll(touch);
  const std::uint64_t dark_below = lo == 0 ? 0 : ~bright & (~std::uint64_t{0} >> (64 - lo));
  const std::uint64_t dark_above = hi == 63 ? 0 : ~bright & (~std::uint64_t{0} << (hi + 1));
  const int first = dark_below == 0 ? 0 : 64 - __builtin_clzll(dark_below);
  const int last = dark_above == 0 ? 63 : __builtin_ctzll(dark_above) - 1;
  const std::uint64_t run = (~std::uint64_t{0} >> (63 - (last - first))) << first;
  return (bright & run) == run ? run : 0;
}

// Whether the set bits of `bits` (nonzero) form one run: adding the lowest bit carries through the
// run and clears it (the carry out of bit 63 is dropped).
inline bool IsOneRun(std::uint64_t bits) { return ((bits + (bits & (~bits + 1))) & bits) == 0; }

}  // namespace

// Flood's blob for the common case of a tracking window: a compact blob, one run in each of its
// rows, inside a kStrip-column strip (32 or 64) around the seed run. The rows are read as masks of
// bright pixels (two or four SIMD compares a row), grown outward from the seed row (a row's run is
// the one its neighbour towards the seed reaches) and checked closed: no row reaches a second run of the row
// next to it, and the strip's sides are not touched where the region goes on. The sums, the box
// and the peak (taken in Flood's order: the seed row, then outward by distance, the row above
// first) are Flood's. Returns false, having changed nothing, where any of this does not hold.
template <int kStrip>
bool MarkerDetector::FloodCompact(const cv::Mat& grey, int threshold, int y_seed, int x0_seed, int x1_seed, Blob& b) {
  const cv::Rect& region = flood_region_;
  const int end = region.x + region.width;  // past the region's last column
  if (x1_seed - x0_seed + 1 > kStrip * 3 / 4) return false;
  const int base = std::clamp((x0_seed + x1_seed) / 2 - kStrip / 2, region.x, std::max(region.x, end - kStrip));
  const std::uint64_t strip = kStrip == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << kStrip) - 1;
  const std::uint64_t valid = end - base >= kStrip ? strip : (std::uint64_t{1} << (end - base)) - 1;
  // Strip sides where the region goes on: a blob touching them may reach beyond the strip.
  const std::uint64_t open =
      (base > region.x ? std::uint64_t{1} : 0) | (base + kStrip < end ? std::uint64_t{1} << (kStrip - 1) : 0);
  constexpr int kReach = 24;  // rows either side of the seed row
  constexpr int kSeed = kReach;
  std::array<std::uint64_t, 2 * kReach + 1> bright;
  std::array<std::uint64_t, 2 * kReach + 1> blob;
  std::array<std::int64_t, 2 * kReach + 1> row_sum;
  std::array<int, 2 * kReach + 1> row_peak;
  std::array<bool, 2 * kReach + 1> kept;  // the row's run is in `bytes`, not in row_sum and row_peak
  RunBytes bytes;
  const int cols = grey.cols - base;  // the row's length from the strip's first column
  // The sums over the rows taken, kept as they are taken (a row's run is never taken back).
  std::int64_t n = 0;
  std::int64_t twice_sum_x = 0;  // of 2 x: each row's (2 base + first + last) len is even
  std::int64_t sum_y = 0;
  std::uint64_t columns = 0;
  bool all_kept = true;
  bool several_runs = false;  // some row taken holds bright pixels beside its run
  // Row i's run of the blob: the run of its bright pixels that `touch` (bits of it) is in.
  const auto take = [&](int i, std::uint64_t touch) __attribute__((always_inline)) {
    const auto k = static_cast<std::size_t>(i);
    // Most rows of an LED hold just the one run.
    const std::uint64_t run = IsOneRun(bright[k]) ? bright[k] : OneRun(bright[k], touch);
    if (run == 0 || (run & open) != 0) return false;
    several_runs |= run != bright[k];
    blob[k] = run;
    const int first = __builtin_ctzll(run);
    const int last = 63 - __builtin_clzll(run);
    const int y = y_seed + i - kSeed;
    const std::uint8_t* row = grey.ptr<std::uint8_t>(y) + base;
    const std::int64_t len = last - first + 1;
    n += len;
    twice_sum_x += (2 * static_cast<std::int64_t>(base) + first + last) * len;
    sum_y += static_cast<std::int64_t>(y) * len;
    columns |= run;
    kept[k] = bytes.Add(k, row + first, last - first + 1, cols - first);
    if (!kept[k]) {
      RunSumPeak(row, first, last, cols, row_sum[k], row_peak[k]);
      all_kept = false;
    }
    return true;
  };
  const auto bits_of = [&](int y) {
    return BrightBits64<kStrip>(grey.ptr<std::uint8_t>(y) + base, cols, threshold) & valid;
  };
  bright[kSeed] = bits_of(y_seed);
  if (!take(kSeed, std::uint64_t{1} << (x0_seed - base))) return false;
  // Grows the blob from the seed row, row by row in direction `step` (+1 down, -1 up), up to row
  // index `last`: the last row taken, or -1 where a row's run may not be taken.
  const auto grow = [&](auto step, int last) __attribute__((always_inline)) {
    constexpr int kDir = decltype(step)::value;
    int i = kSeed;
    while (i != last) {
      const int next = i + kDir;
      const auto k = static_cast<std::size_t>(next);
      bright[k] = bits_of(y_seed + next - kSeed);
      const std::uint64_t touch = bright[k] & Reach(blob[static_cast<std::size_t>(i)]);
      if (touch == 0) return i;
      if (!take(next, touch)) return -1;
      i = next;
    }
    return i;
  };
  // The region's rows either side of the seed, as row indices; a blob that reaches kReach rows from
  // the seed while the region goes on is not compact.
  const int region_lo = region.y - y_seed + kSeed;
  const int region_hi = region.y + region.height - 1 - y_seed + kSeed;
  const int hi = grow(std::integral_constant<int, 1>{}, std::min(region_hi, 2 * kReach));
  if (hi < 0 || (hi == 2 * kReach && region_hi > 2 * kReach)) return false;
  const int lo = grow(std::integral_constant<int, -1>{}, std::max(region_lo, 0));
  if (lo < 0 || (lo == 0 && region_lo < 0)) return false;
  for (int i = lo; i <= hi && several_runs; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const std::uint64_t reach = (i > lo ? Reach(blob[k - 1]) : 0) | (i < hi ? Reach(blob[k + 1]) : 0);
    if ((bright[k] & reach & ~blob[k]) != 0) return false;  // a second run in this row
  }
  b = Blob{};
  b.parent = static_cast<int>(blobs_.size());
  b.seed_x = x0_seed;
  b.seed_y = y_seed;
  b.y0 = y_seed + lo - kSeed;
  b.y1 = y_seed + hi - kSeed;
  b.n = n;
  b.sum_x = twice_sum_x / 2;  // exact: a sum of even numbers, not negative
  b.sum_y = sum_y;
  // Only test rows are ever asked whether they are visited (FloodScan); no other blob touches this one.
  const int stride = std::max(1, config_.min_height_px);
  // The first test row at or below the blob's top: the seed row is a test row (FloodScan), and test
  // rows are stride apart (stepped, not divided: the blob's top is at most kReach rows up).
  int first_test = y_seed;
  while (first_test - stride >= b.y0) first_test -= stride;
  for (int y = first_test; y <= b.y1; y += stride) {
    const std::uint64_t run = blob[static_cast<std::size_t>(y - y_seed + kSeed)];
    MarkVisited(y, base + __builtin_ctzll(run) - region.x, base + 63 - __builtin_clzll(run) - region.x);
  }
  b.x0 = base + __builtin_ctzll(columns);
  b.x1 = base + 63 - __builtin_clzll(columns);
  // The peak, where Flood meets it first: the first row holding it in the order seed row, then
  // outward by distance, the row above first.
  b.sum_i = bytes.Sum();
  b.peak = bytes.Peak();
  for (int i = lo; i <= hi && !all_kept; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (kept[k]) continue;
    b.sum_i += row_sum[k];
    b.peak = std::max(b.peak, row_peak[k]);
  }
  const auto peak_in = [&](int i) __attribute__((always_inline)) {  // column of row i's first pixel at the peak, or -1
    const auto k = static_cast<std::size_t>(i);
    const int first = __builtin_ctzll(blob[k]);
    if (kept[k]) {
      const int at = bytes.Find(k, b.peak);
      return at < 0 ? -1 : base + first + at;
    }
    if (row_peak[k] != b.peak) return -1;
    const std::uint8_t* row = grey.ptr<std::uint8_t>(y_seed + i - kSeed) + base;
    const int last = 63 - __builtin_clzll(blob[k]);
    return base + static_cast<int>(std::find(row + first, row + last + 1, static_cast<std::uint8_t>(b.peak)) - row);
  };
  int at = kSeed;
  int x = peak_in(kSeed);
  for (int d = 1; x < 0; ++d) {  // some row holds the peak
    if (kSeed - d >= lo && (x = peak_in(kSeed - d)) >= 0) {
      at = kSeed - d;
    } else if (kSeed + d <= hi && (x = peak_in(kSeed + d)) >= 0) {
      at = kSeed + d;
    }
  }
  b.peak_x = x;
  b.peak_y = y_seed + at - kSeed;
  return true;
}

// The blob of run [x0, x1] of row y (frame columns; bright at `threshold`, not visited), grown
// 8-connected inside flood_region_, run by run into the rows above and below: the same sums as
// Scan gives it. The rows next to a run are looked at 16 columns at a time: a bright bit not yet
// visited starts a run there. No glare mask (the callers scan row by row when there is one).
MarkerDetector::Blob MarkerDetector::Flood(const cv::Mat& grey, int threshold, int y_seed, int x0_seed, int x1_seed,
                                           bool sums) {
  const cv::Rect& region = flood_region_;
  const int w = region.width;
  const int ox = region.x;
  const int oy = region.y;
  const int words = flood_words_;
  const auto row_bits = [&](int y) { return visited_.data() + static_cast<std::ptrdiff_t>((y - oy) * words); };
  // Visited bits of region columns [x, x + 16) of a row (bits past the region's end are 0).
  const auto visited16 = [&](const std::uint64_t* bits, int x) {
    const int word = x / 64;
    const int shift = x % 64;
    std::uint64_t v = bits[word] >> shift;
    if (shift > 48 && word + 1 < words) v |= bits[word + 1] << (64 - shift);
    return static_cast<unsigned>(v & 0xffffu);
  };
  const auto mark = [&](int y, int x0, int x1) { MarkVisited(y, x0, x1); };
  Blob b;
  b.x0 = b.y0 = std::numeric_limits<int>::max();
  b.x1 = b.y1 = std::numeric_limits<int>::min();
  b.parent = static_cast<int>(blobs_.size());
  b.seed_x = x0_seed;
  b.seed_y = y_seed;
  // Adds run [x0, x1] (region columns) of row y, found from row `from` (whose run spans [p0, p1]),
  // and queues it; asks for the rows next to it, which the queue reaches later.
  const auto add = [&](const std::uint8_t* row, int y, int x0, int x1, int from, int p0, int p1)
      __attribute__((always_inline)) {
    const std::int64_t len = x1 - x0 + 1;
    b.n += len;
    int peak = 0;
    if (sums) {
      std::int64_t sum_i = 0;
      for (int x = x0; x <= x1; ++x) {
        const int v = row[x];
        sum_i += v;
        peak = std::max(peak, v);
      }
      b.sum_x += (static_cast<std::int64_t>(x0 + ox) + x1 + ox) * len / 2;
      b.sum_y += static_cast<std::int64_t>(y) * len;
      b.sum_i += sum_i;
    } else {
      peak = RowMax(row, x0, x1);
    }
    if (peak > b.peak) {  // where: the run's first pixel at its peak
      b.peak = peak;
      b.peak_x = ox + static_cast<int>(std::find(row + x0, row + x1 + 1, static_cast<std::uint8_t>(peak)) - row);
      b.peak_y = y;
    }
    b.x0 = std::min(b.x0, x0 + ox);
    b.x1 = std::max(b.x1, x1 + ox);
    b.y0 = std::min(b.y0, y);
    b.y1 = std::max(b.y1, y);
    mark(y, x0, x1);
    flood_.push_back({x0, x1, y, from, p0, p1});
    if (!sums) {  // large blobs of a whole frame: their rows are far apart and cold
      for (const int ny : {y - 1, y + 1}) {
        if (ny >= oy && ny < oy + region.height) __builtin_prefetch(grey.ptr<std::uint8_t>(ny) + ox + x0);
      }
    }
  };
  // 16-byte reads from region columns below this stay inside the frame's row.
  const int simd_end = grey.cols - 16 - ox;
  // Runs of row y in columns [c0, c1] not yet visited: added, found from `run`.
  const auto look = [&](const RowRun& run, int y, int c0, int c1) {
    const std::uint8_t* row = grey.ptr<std::uint8_t>(y) + ox;
    const std::uint64_t* bits = row_bits(y);
    for (int chunk = c0; chunk <= c1; chunk += 16) {
      const int n = std::min(16, c1 - chunk + 1);
      unsigned found = 0;
      if (chunk <= simd_end) {
        found = BrightBits16(row + chunk, threshold) & (n == 16 ? 0xffffu : (1u << n) - 1u);
      } else {
        for (int i = 0; i < n; ++i) found |= static_cast<unsigned>(row[chunk + i] >= threshold) << i;
      }
      found &= ~visited16(bits, chunk);
      while (found != 0) {
        const int c = chunk + __builtin_ctz(found);
        int a = c;
        while (a > 0 && row[a - 1] >= threshold) --a;  // only at the chunk's first column
        const int e = NextDark(row, c + 1, w, threshold) - 1;
        add(row, y, a, e, run.y, run.x0, run.x1);
        const int done = e - chunk + 1;  // columns of this chunk the run covers
        found = done >= 16 ? 0u : found & ~((1u << done) - 1u);
      }
    }
  };
  flood_.clear();
  add(grey.ptr<std::uint8_t>(y_seed) + ox, y_seed, x0_seed - ox, x1_seed - ox, y_seed, 0, -1);
  // Breadth first: the rows a run asked for have had time to arrive when it is taken.
  for (std::size_t next = 0; next < flood_.size(); ++next) {
    const RowRun run = flood_[next];
    const int c0 = std::max(0, run.x0 - 1);
    const int c1 = std::min(w - 1, run.x1 + 1);
    for (const int y : {run.y - 1, run.y + 1}) {
      if (y < oy || y >= oy + region.height) continue;
      if (y != run.from) {
        look(run, y, c0, c1);
        continue;
      }
      // The row it was found from: its parent run's columns are visited already.
      if (c0 < run.p0) look(run, y, c0, std::min(c1, run.p0 - 1));
      if (c1 > run.p1) look(run, y, std::max(c0, run.p1 + 1), c1);
    }
  }
  return b;
}

// The blob of bright pixel (x, y) (Flood), its seed pixel.
MarkerDetector::Blob MarkerDetector::FloodFrom(const cv::Mat& grey, int threshold, int x, int y, bool sums) {
  const std::uint8_t* row = grey.ptr<std::uint8_t>(y);
  int x0 = x;
  while (x0 > flood_region_.x && row[x0 - 1] >= threshold) --x0;
  const int end = flood_region_.x + flood_region_.width;
  const int x1 =
      flood_region_.x + NextDark(row + flood_region_.x, x + 1 - flood_region_.x, end - flood_region_.x, threshold) - 1;
  Blob b = Flood(grey, threshold, y, x0, x1, sums);
  b.seed_x = x;
  return b;
}

// A blob of the size rule spans at least s = min_height_px rows, so it crosses one of every s rows
// of the region. Only those test rows are read in full; each bright run found there that no blob
// holds yet is grown into its blob (Flood). Every blob at least s rows high is found whole, with
// the same sums as Scan gives it; shorter blobs between two test rows, which the size rule
// rejects, are never read.
void MarkerDetector::FloodScan(const cv::Mat& grey, cv::Rect region, int threshold) {
  blobs_.clear();
  ResetVisited(region);
  const int w = region.width;
  const int ox = region.x;
  const int stride = std::max(1, config_.min_height_px);
  for (int test = region.y + stride - 1; test < region.y + region.height; test += stride) {
    const std::uint8_t* row = grey.ptr<std::uint8_t>(test) + ox;
    if (w >= 16 && !AnyBright(row, w, threshold)) continue;  // most test rows: one compare
    for (int x = NextBright(row, 0, w, threshold); x < w; x = NextBright(row, x + 1, w, threshold)) {
      const int x1 = NextDark(row, x + 1, w, threshold) - 1;
      if (!Visited(x + ox, test)) {
        Blob b;
        // An LED's blob fits a 32-column strip (half the compares a row); a wider one the 64-column one.
        if (!(x1 - x < 16 && FloodCompact<32>(grey, threshold, test, x + ox, x1 + ox, b)) &&
            !FloodCompact<64>(grey, threshold, test, x + ox, x1 + ox, b)) {
          b = Flood(grey, threshold, test, x + ox, x1 + ox, true);
        }
        blobs_.push_back(b);
      }
      x = x1;
    }
  }
}

// LED-likeness of a blob whose window holds `half` pixels at least half its contrast above the
// local background, `quarter` pixels at least a quarter above it, and `saturated` pixels at the
// sensor's top (docs/detection.md, "Ranking"). An LED is a small emitting disc: its edge is a step
// blurred by the optics, so nearly every pixel above a quarter of the contrast is also above half
// (half / quarter ~ 0.75 for a radius 3 disc, 1 when it saturates), and its half-contrast area is
// small. A glare patch is a smooth wide bump: half / quarter = ln 2 / ln 4 = 0.5 for any Gaussian,
// at any exposure, and its half-contrast area is wide. Both shape terms are independent of the
// exposure; the contrast term is what makes a dim patch rank below a bright compact blob.
// Pixels at or above `half_level`, `quarter_level` and `saturated_level` in the blob's box grown
// step by step (by half the box's larger side, at most 4 times) until the mean of its border is
// below `quarter_level`, or it covers the frame.
void CountLevels(const cv::Mat& grey, cv::Rect box, int half_level, int quarter_level, int saturated_level,
                 std::int64_t& half, std::int64_t& quarter, std::int64_t& saturated) {
  const int step = std::max(2, std::max(box.width, box.height) / 2);
  cv::Rect window;
  for (int grow = step; grow <= 4 * step; grow += step) {
    window = cv::Rect(box.x - grow, box.y - grow, box.width + 2 * grow, box.height + 2 * grow) &
             cv::Rect(0, 0, grey.cols, grey.rows);
    std::int64_t border_sum = 0;
    std::int64_t border_n = 0;
    for (int y = window.y; y < window.y + window.height; ++y) {
      const std::uint8_t* row = grey.ptr<std::uint8_t>(y);
      const bool edge = y == window.y || y == window.y + window.height - 1;
      for (int x = window.x; x < window.x + window.width; x += edge ? 1 : std::max(1, window.width - 1)) {
        border_sum += row[x];
        ++border_n;
      }
    }
    if (border_n == 0 || border_sum < static_cast<std::int64_t>(quarter_level) * border_n) break;
  }
  half = quarter = saturated = 0;
  for (int y = window.y; y < window.y + window.height; ++y) {
    const std::uint8_t* row = grey.ptr<std::uint8_t>(y);
    for (int x = window.x; x < window.x + window.width; ++x) {
      half += row[x] >= half_level;
      quarter += row[x] >= quarter_level;
      saturated += row[x] >= saturated_level;
    }
  }
}

struct LedScore {
  double shape = 0.0;
  double score = 0.0;
};

LedScore ScoreLed(double contrast, std::int64_t half, std::int64_t quarter, std::int64_t saturated,
                  double max_diameter_px) {
  constexpr double kDiscSharpness = 0.7;  // half / quarter of a small blurred disc: shape 1 from here up
  LedScore s;
  if (half <= 0 || quarter <= 0 || contrast <= 0.0) return s;
  const double sharpness = std::min(1.0, static_cast<double>(half) / static_cast<double>(quarter) / kDiscSharpness);
  const double diameter_px = 2.0 * std::sqrt(static_cast<double>(half) / M_PI);
  const double size =
      diameter_px <= max_diameter_px ? 1.0 : (max_diameter_px / diameter_px) * (max_diameter_px / diameter_px);
  const double saturation = 0.8 + 0.2 * std::min(1.0, static_cast<double>(saturated) / static_cast<double>(half));
  s.shape = sharpness * size;
  s.score = std::min(1.0, contrast / 255.0) * s.shape * saturation;
  return s;
}

// The window: the bounding box grown by a margin. It gives the LED score (above) and the weighted
// centre (the default): over the bounding box grown by a margin, every pixel weighs its
// grey level minus the local background, the mean of the window's border pixels that are below
// the threshold. Including the dim skirt below the threshold is what makes it sub-pixel: a
// threshold cuts the profile on a pixel grid, and which edge pixels survive the cut jumps with the
// sub-pixel position; the skirt's weights are near zero, so the window edge does not matter.
// Background noise adds zero-mean weights, and the unclamped weights keep it unbiased.
bool MarkerDetector::MakeMarker(const cv::Mat& grey, const Blob& blob, int threshold, std::optional<double> floor_level,
                                Marker& m) const {
  m.width_px = blob.x1 - blob.x0 + 1;
  m.height_px = blob.y1 - blob.y0 + 1;
  m.area_px = static_cast<int>(blob.n);
  m.peak = blob.peak;
  m.x0 = blob.x0;
  m.y0 = blob.y0;
  const auto& c = config_;
  if (m.width_px < c.min_width_px || m.height_px < c.min_height_px) return false;
  if (m.width_px > c.max_width_px || m.height_px > c.max_height_px) return false;
  if (m.area_px < c.min_fill_ratio * m.width_px * m.height_px) return false;
  const double aspect = static_cast<double>(std::max(m.width_px, m.height_px)) / std::min(m.width_px, m.height_px);
  if (aspect > c.max_aspect_ratio) return false;
  if (m.peak < c.min_peak) return false;

  m.px = static_cast<double>(blob.sum_x) / static_cast<double>(blob.n);
  m.py = static_cast<double>(blob.sum_y) / static_cast<double>(blob.n);
  m.flux = static_cast<double>(blob.sum_i);

  const int margin = c.weighted_margin_px;
  const int wx0 = std::max(0, blob.x0 - margin);
  const int wx1 = std::min(grey.cols - 1, blob.x1 + margin);
  const int wy0 = std::max(0, blob.y0 - margin);
  const int wy1 = std::min(grey.rows - 1, blob.y1 + margin);
  // Local background from the window's border.
  std::int64_t ring_sum = 0;
  std::int64_t ring_n = 0;
  SmallWindow small;  // an LED's window: read once for the border, the sums and the counts
  const bool read = small.Read(grey, wx0, wx1, wy0, wy1, threshold);
  if (read) {
    ring_sum = small.ring_sum();
    ring_n = small.ring_n();
  } else {
    RingBelow(grey, wx0, wx1, wy0, wy1, threshold, ring_sum, ring_n);
  }
  const double background = ring_n > 0 ? static_cast<double>(ring_sum) / static_cast<double>(ring_n) : 0.0;
  // The score's levels count from the floor (auto mode: the frame's median), not from the window's
  // border: a glare patch cut at a high threshold has a border on its own flank, and measured from
  // there its top would look like a small sharp bump.
  const double floor = floor_level.value_or(background);
  m.contrast = m.peak - floor;
  const double shape_contrast = (blob.shape_peak > 0 ? std::min(blob.shape_peak, m.peak) : m.peak) - floor;
  const int half_level = CeilToInt(floor + 0.5 * shape_contrast);
  const int quarter_level = CeilToInt(floor + 0.25 * shape_contrast);
  constexpr int kSaturatedLevel = 250;  // 8-bit sensors clip at 255; JPEG and gamma leave a few levels below
  std::int64_t half = 0;
  std::int64_t quarter = 0;
  std::int64_t saturated = 0;
  double sw = 0.0;
  double swx = 0.0;
  double swy = 0.0;
  // Levels clamped to 1..255 count the same pixels (every pixel is >= 0; none is >= 256, and
  // 256 as a byte would wrap): 256 is kept apart by counting it as none.
  const int levels[3] = {std::clamp(half_level, 1, 255), std::clamp(quarter_level, 1, 255), kSaturatedLevel};
  const auto counted = [&](std::int64_t count, int level, std::int64_t pixels) {
    return level <= 0 ? pixels : level > 255 ? 0 : count;
  };
  const WindowSums sums = read ? small.Sums(levels) : SumWindow(grey, wx0, wx1, wy0, wy1, levels);
  const std::int64_t cols = wx1 - wx0 + 1;
  const std::int64_t rows = wy1 - wy0 + 1;
  half = counted(sums.at_least[0], half_level, cols * rows);
  quarter = counted(sums.at_least[1], quarter_level, cols * rows);
  saturated = sums.at_least[2];
  // Sums of (v - background) x 1, x column, x row over the window; the window's own sums of 1,
  // column and row are (wx0 + wx1) / 2 and (wy0 + wy1) / 2 times the pixel count.
  const double pixels = static_cast<double>(cols * rows);
  sw = static_cast<double>(sums.sum) - background * pixels;
  swx = static_cast<double>(sums.sum_x) - background * pixels * 0.5 * (wx0 + wx1);
  swy = static_cast<double>(sums.sum_y) - background * pixels * 0.5 * (wy0 + wy1);
  // A blob cut high on a wide patch (a threshold set by a brighter LED elsewhere) has the window's
  // border still above a quarter of its contrast: its quarter- and half-contrast areas reach
  // beyond the window. Count them over a window grown until its border is below that level.
  if (background >= quarter_level) {
    CountLevels(grey, cv::Rect(blob.x0, blob.y0, m.width_px, m.height_px), half_level, quarter_level, kSaturatedLevel,
                half, quarter, saturated);
  }
  const LedScore led = ScoreLed(m.contrast, half, quarter, saturated, c.max_led_diameter_px);
  m.shape = led.shape;
  m.score = led.score;
  if (c.centroid == CentroidMode::kWeighted && sw > 0.0) {
    m.px = swx / sw;
    m.py = swy / sw;
    m.flux = sw;
  }
  return true;
}

DetectionResult MarkerDetector::Detect(const cv::Mat& grey) {
  return Detect(grey, cv::Rect(0, 0, grey.cols, grey.rows));
}

// The floor changes slowly, so whole frames reuse the statistics of the last sampled frame, for at
// most auto_refresh_frames frames. Every frame samples a sparse check grid (1/16 of the points, a
// subset of the full grid) and compares it with the check taken together with those statistics:
// same points, so only sensor noise separates the two (the median of 256 samples moves by about
// 0.08 sigma), and a change of exposure, gain or lighting beyond the tolerance resamples the full
// grid in the same frame. Regions (tracking windows) always sample their own floor.
MarkerDetector::Background MarkerDetector::AutoBackground(const cv::Mat& grey, cv::Rect region, bool& sampled) {
  const int step = GridStep(region, config_.auto_samples);
  const auto as_background = [](const BackgroundStats& b) { return Background{b.median, b.sigma}; };
  sampled = true;
  if (region != cv::Rect(0, 0, grey.cols, grey.rows)) {
    // A tracking window's own floor, from at most kRegionSamples of its pixels: a median and a
    // MAD need no more, and a window sampled whole would cost more than its search.
    const int region_step = GridStep(region, std::min(config_.auto_samples, kRegionSamples));
    return as_background(SampleBackground(grey, region, region_step, region_step / 2));
  }
  auto& cache = background_;
  const auto check = [&] { return as_background(SampleBackground(grey, region, kCheckStride * step, step / 2)); };
  std::optional<Background> now;
  if (cache.frame == grey.size() && cache.frames_since + 1 < config_.auto_refresh_frames) {
    now = check();
    const double median_tolerance = std::max(config_.auto_refresh_levels, 0.5 * cache.full.sigma);
    const double sigma_tolerance = std::max(config_.auto_refresh_levels, 0.5 * cache.check.sigma);
    if (std::abs(now->median - cache.check.median) <= median_tolerance &&
        std::abs(now->sigma - cache.check.sigma) <= sigma_tolerance) {
      ++cache.frames_since;
      sampled = false;
      return cache.full;
    }
  }
  cache.frame = grey.size();
  cache.full = as_background(SampleBackground(grey, region, step, step / 2));
  cache.check = now ? *now : check();
  cache.frames_since = 0;
  return cache.full;
}

void MarkerDetector::CollectRoots(std::vector<Blob>& out) const {
  for (std::size_t i = 0; i < blobs_.size(); ++i) {
    if (blobs_[i].parent == static_cast<int>(i)) out.push_back(blobs_[i]);
  }
}

namespace {

// The k-th brightest pixel of `box` (ties counted, k >= 1), from the pixels at or above `floor`:
// -1 when fewer than k of them are. A histogram of those pixels, read from the top.
int KthBrightest(const cv::Mat& grey, cv::Rect box, int floor, int k) {
  std::array<int, 256> hist{};
  for (int y = box.y; y < box.y + box.height; ++y) {
    const std::uint8_t* row = grey.ptr<std::uint8_t>(y) + box.x;
    if (floor <= 0) {
      for (int x = 0; x < box.width; ++x) ++hist[row[x]];
      continue;
    }
    for (int x = NextBright(row, 0, box.width, floor); x < box.width; x = NextBright(row, x, box.width, floor)) {
      for (; x < box.width && row[x] >= floor; ++x) ++hist[row[x]];
    }
  }
  int above = 0;
  for (int v = 255; v >= std::max(0, floor); --v) {
    above += hist[static_cast<std::size_t>(v)];
    if (above >= k) return v;
  }
  return -1;
}

}  // namespace

// The k-th brightest pixel of the blob's box, k = min(rank, box area). Ranked from the pixels at or
// above a floor, the first that holds k of them: halfway from `floor` to the peak, then a quarter
// of the way, and so on; at last all pixels. A glare patch under a speck is ranked from its top, not
// from its whole area.
int MarkerDetector::RobustPeak(const cv::Mat& grey, const Blob& b, int floor, int rank) const {
  const cv::Rect box(b.x0, b.y0, b.x1 - b.x0 + 1, b.y1 - b.y0 + 1);
  const int k = std::min(rank, box.area());
  if (floor > 0) {
    for (int step = (b.peak - floor) / 2; step > 4; step /= 2) {
      const int v = KthBrightest(grey, box, floor + step, k);
      if (v >= 0) return v;
    }
    const int v = KthBrightest(grey, box, floor, k);
    if (v >= 0) return v;
  }
  return KthBrightest(grey, box, 0, k);
}

// Whether blob `b` (found at the low level) has a part of at least `pixels` pixels at `level`: the
// part around its peak pixel, or else a blob of its box at that level connected to it (grown at
// the low level inside the box, it reaches the blob's seed pixel).
bool MarkerDetector::HasPart(const cv::Mat& grey, const Blob& b, int level, int low, int pixels) {
  if (level <= low) return b.n >= pixels;
  if (b.peak < level) return false;
  const cv::Rect box(b.x0, b.y0, b.x1 - b.x0 + 1, b.y1 - b.y0 + 1);
  // First the part around the blob's peak pixel (an LED's top): grown at `level`, inside the blob.
  ResetVisited(box);
  if (FloodFrom(grey, level, b.peak_x, b.peak_y, false).n >= pixels) return true;
  ScanEveryRow(grey, box, level);
  parts_.clear();
  for (std::size_t i = 0; i < blobs_.size(); ++i) {
    if (blobs_[i].parent == static_cast<int>(i) && blobs_[i].n >= pixels) parts_.push_back(blobs_[i]);
  }
  for (const Blob& p : parts_) {
    ResetVisited(box);
    FloodFrom(grey, low, p.seed_x, p.seed_y, false);
    if (Visited(b.seed_x, b.seed_y)) return true;
  }
  return false;
}

// Low-level blobs of `region` that pass the size rule, into low_: the region's whole scan at `low`
// when `seed_level` <= low, else only the blobs that hold a blob of at least `pixels` pixels at
// `seed_level`, grown (Flood) at the low level from the blobs of a scan at seed_level; a seed
// inside a blob grown before is that blob. Dust specks, smaller than that at the seed level, cost
// nothing more than the scan. Returns the blobs dropped by the size rule.
int MarkerDetector::LowBlobs(const cv::Mat& grey, cv::Rect region, int low, int seed_level, int pixels) {
  low_.clear();
  const auto small = [&](const Blob& b) {
    return b.x1 - b.x0 + 1 < config_.min_width_px || b.y1 - b.y0 + 1 < config_.min_height_px;
  };
  int dropped = 0;
  if (seed_level <= low) {
    Scan(grey, region, low);
    for (std::size_t i = 0; i < blobs_.size(); ++i) {
      if (blobs_[i].parent != static_cast<int>(i)) continue;
      if (small(blobs_[i])) {
        ++dropped;
      } else {
        low_.push_back(blobs_[i]);
      }
    }
    return dropped;
  }
  ScanEveryRow(grey, region, seed_level);
  seeds_.clear();
  CollectRoots(seeds_);
  ResetVisited(region);
  blobs_.clear();
  for (const Blob& seed : seeds_) {
    if (seed.n < pixels) {  // too small a top for anything the rule keeps
      ++dropped;
      continue;
    }
    // Its blob at the low level (box and peak: the sums are not needed here), unless a blob grown
    // from an earlier seed holds it already.
    if (Visited(seed.seed_x, seed.seed_y)) continue;
    const Blob b = FloodFrom(grey, low, seed.seed_x, seed.seed_y, false);
    if (small(b)) {
      ++dropped;
    } else {
      low_.push_back(b);
    }
  }
  return dropped;
}

DetectionResult MarkerDetector::Detect(const cv::Mat& grey, cv::Rect region) {
  DetectionResult result;
  Detect(grey, region, result);
  return result;
}

void MarkerDetector::Detect(const cv::Mat& grey, cv::Rect region, DetectionResult& result) {
  Detect(grey, region, region, result);
}

void MarkerDetector::Detect(const cv::Mat& grey, cv::Rect region, cv::Rect floor_region, DetectionResult& result) {
  if (NoPixels(grey)) throw InputError("detector: empty frame (0x0)");
  if (grey.type() != CV_8UC1) throw InputError("detector: frame must be 8-bit grey (CV_8UC1); use ToGrey");
  ClipToFrame(region, grey);
  std::vector<Marker> markers = std::move(result.markers);
  markers.clear();
  result = DetectionResult{};
  result.markers = std::move(markers);
  if (region.empty()) return;
  const bool whole = region == cv::Rect(0, 0, grey.cols, grey.rows);

  if (!config_.auto_threshold) {
    result.threshold = config_.threshold;
    Scan(grey, region, result.threshold);
  } else {
    ClipToFrame(floor_region, grey);
    candidates_.clear();
    AutoCandidates(grey, region, floor_region.empty() ? region : floor_region, whole, result);
  }

  const auto floor_level = config_.auto_threshold ? std::optional<double>(result.background) : std::nullopt;
  const auto consider = [&](const Blob& b) {
    ++result.blobs;
    // A region's search reports only blobs whose pixels lie within it: one its edge cuts (where the
    // edge is not the frame's) would have a wrong centre.
    const bool cut = (b.x0 == region.x && region.x > 0) || (b.y0 == region.y && region.y > 0) ||
                     (b.x1 == region.x + region.width - 1 && region.x + region.width < grey.cols) ||
                     (b.y1 == region.y + region.height - 1 && region.y + region.height < grey.rows);
    if (cut) {
      ++result.cut;
      ++result.rejected;
      return;
    }
    if (!MakeMarker(grey, b, result.threshold, floor_level, result.markers.emplace_back())) {
      result.markers.pop_back();
      ++result.rejected;
    }
  };
  if (!config_.auto_threshold) {
    for (std::size_t i = 0; i < blobs_.size(); ++i) {  // the scan's blobs, those not merged into another
      if (blobs_[i].parent == static_cast<int>(i)) consider(blobs_[i]);
    }
  } else {
    for (const Blob& b : candidates_) consider(b);
  }
  if (config_.auto_threshold && !result.markers.empty()) {
    // Glare: not LED-shaped at all, or far less LED-like than the best candidate of the frame.
    double best = 0.0;
    for (const Marker& m : result.markers) best = std::max(best, m.shape >= config_.auto_min_shape ? m.score : 0.0);
    const auto before = result.markers.size();
    std::erase_if(result.markers, [&](const Marker& m) {
      return m.shape < config_.auto_min_shape || m.score < config_.auto_min_relative_score * best;
    });
    result.rejected += static_cast<int>(before - result.markers.size());
  }
  // Highest score first; equal scores (saturated twins) by position, whatever order the scan met them in.
  if (result.markers.size() > 1) {  // a tracking window's one marker: no call into the sort
    std::sort(result.markers.begin(), result.markers.end(), [](const Marker& a, const Marker& b) {
      return a.score != b.score ? a.score > b.score : std::tie(a.y0, a.x0) < std::tie(b.y0, b.x0);
    });
  }
  if (result.markers.size() > static_cast<std::size_t>(config_.max_markers)) {
    result.rejected += static_cast<int>(result.markers.size()) - config_.max_markers;
    result.markers.resize(static_cast<std::size_t>(config_.max_markers));
  }
}

// Auto rule (docs/detection.md): candidates above background + max(min_contrast, k sigma); the
// final level is background + fraction * (robust peak of the brightest candidate of marker size -
// background), so it follows exposure, and dim glare falls below it.
void MarkerDetector::AutoCandidates(const cv::Mat& grey, cv::Rect region, cv::Rect floor_region, bool whole,
                                    DetectionResult& result) {
  const auto stats = AutoBackground(grey, floor_region, result.background_sampled);
  result.background = stats.median;
  result.noise_sigma = stats.sigma;
  const int low =
      ClampLevel(stats.median + std::max<double>(config_.auto_min_contrast, config_.auto_noise_k * stats.sigma));
  // Robust peaks: the k-th brightest pixel of the box, k = half the minimum marker area, so that a
  // dust speck or hot pixel sitting on a glare patch cannot lend the glare its brightness. The LED
  // score's shape counts from a second one, k = the area of the smallest disc the size rule admits,
  // which no speck below the rule fills.
  const int rank = std::max(1, config_.min_width_px * config_.min_height_px / 2);
  const int shape_rank =
      std::max(rank, static_cast<int>(std::ceil(M_PI / 4.0 * config_.min_width_px * config_.min_height_px)));
  const auto box_of = [](const Blob& b) { return cv::Rect(b.x0, b.y0, b.x1 - b.x0 + 1, b.y1 - b.y0 + 1); };

  // The brightest robust peak P comes from the brightest blob whose top holds together: at least k
  // pixels connected at its own relative level (b + 0.5 (R - b)); a blob is kept only if at least k
  // of its pixels hold together at the relative level set from P. A glare patch lent a bright top
  // by dust specks smaller than k, however many sit on it, has no such part. Whole frames look
  // first only at the blobs that hold a blob of at least k pixels at the seed level, the last
  // frame's relative level with slack: every blob the rule can keep, and P's, does when this
  // frame's relative level is at or above the seed level (checked; if not, the seed level comes
  // down to it and the search is done again), and the costly part of a low scan, dim glare, is not
  // looked at.
  int seed_level = whole && mask_ == nullptr && seed_hint_ > low ? seed_hint_ : low;
  int brightest = -1;
  std::size_t brightest_blob = 0;
  double min_peak = 0.0;
  const auto relative_level = [&](double peak) {
    return stats.median + config_.auto_min_relative_peak * (peak - stats.median);
  };
  while (true) {
    result.rejected = LowBlobs(grey, region, low, seed_level, rank);
    robust_.resize(low_.size());
    order_.resize(low_.size());
    for (std::size_t i = 0; i < low_.size(); ++i) {
      robust_[i] = RobustPeak(grey, low_[i], low, rank);
      order_[i] = i;
    }
    std::sort(order_.begin(), order_.end(), [&](std::size_t a, std::size_t c) {
      if (robust_[a] != robust_[c]) return robust_[a] > robust_[c];
      const int aa = box_of(low_[a]).area();
      const int ca = box_of(low_[c]).area();
      return aa != ca ? aa < ca : a < c;
    });
    brightest = -1;
    for (const std::size_t i : order_) {
      const int own = static_cast<int>(std::ceil(relative_level(robust_[i])));
      if (HasPart(grey, low_[i], own, low, rank)) {
        brightest = robust_[i];
        brightest_blob = i;
        break;
      }
    }
    min_peak = relative_level(brightest);
    if (seed_level <= low || (brightest >= 0 && min_peak >= seed_level)) break;
    seed_level = brightest >= 0 ? std::max(low, static_cast<int>(std::floor(min_peak))) : low;
  }
  result.seed_level = seed_level > low ? seed_level : 0;
  if (whole) {
    constexpr double kHintSlack = 0.8;  // the next frame seeds at 80 % of this frame's relative level
    seed_hint_ = brightest >= 0
                     ? static_cast<int>(std::floor(stats.median + kHintSlack * config_.auto_min_relative_peak *
                                                                      (brightest - stats.median)))
                     : 0;
  }
  const int high =
      brightest < 0 ? low : ClampLevel(stats.median + config_.auto_peak_fraction * (brightest - stats.median));
  result.threshold = std::max(low, high);
  // Dim glare: a blob that stands out much less than the brightest one, or has no part of marker
  // size at that level, is no LED.
  const int relative = static_cast<int>(std::ceil(min_peak));
  const int keep_level = std::max(relative, config_.min_peak);
  kept_.clear();
  for (std::size_t i = 0; i < low_.size(); ++i) {
    Blob b = low_[i];
    const bool keep =
        brightest >= 0 && robust_[i] >= keep_level && (i == brightest_blob || HasPart(grey, b, relative, low, rank));
    if (!keep) {
      ++result.rejected;
      continue;
    }
    b.shape_peak = RobustPeak(grey, b, low, shape_rank);
    kept_.push_back(b);
  }
  // In position order, whichever order the scan found them in (a blob two boxes find keeps the
  // shape peak of the first).
  std::sort(kept_.begin(), kept_.end(), [](const Blob& a, const Blob& c) {
    return std::tie(a.y0, a.x0, a.y1, a.x1) < std::tie(c.y0, c.x0, c.y1, c.x1);
  });
  if (result.threshold == low) {
    candidates_ = kept_;
    if (seed_level > low) {  // grown without their sums: grow the kept ones again, with them
      ResetVisited(region);
      for (Blob& b : candidates_) {
        const int shape_peak = b.shape_peak;
        b = FloodFrom(grey, low, b.seed_x, b.seed_y, true);
        b.shape_peak = shape_peak;
      }
    }
    return;
  }
  // Rescan only the candidates that can still pass, inside their bounding boxes.
  for (const Blob& b : kept_) {
    if (b.peak < result.threshold) continue;
    Scan(grey, box_of(b), result.threshold);
    const std::size_t first = candidates_.size();
    CollectRoots(candidates_);
    for (std::size_t i = first; i < candidates_.size(); ++i) candidates_[i].shape_peak = b.shape_peak;
  }
  // Overlapping boxes can find one blob twice: keep the first.
  const auto same = [](const Blob& a, const Blob& c) {
    return a.x0 == c.x0 && a.y0 == c.y0 && a.x1 == c.x1 && a.y1 == c.y1 && a.n == c.n;
  };
  std::size_t unique = 0;
  for (std::size_t i = 0; i < candidates_.size(); ++i) {
    const auto end = candidates_.begin() + static_cast<std::ptrdiff_t>(unique);
    if (std::none_of(candidates_.begin(), end, [&](const Blob& u) { return same(u, candidates_[i]); })) {
      candidates_[unique++] = candidates_[i];
    }
  }
  candidates_.resize(unique);
}

cv::Mat ToGrey(const cv::Mat& image) {
  if (image.empty()) throw InputError("frame is empty (0x0)");
  const int depth = image.depth();
  const int channels = image.channels();
  if (channels != 1 && channels != 3 && channels != 4) {
    throw InputError("frame has " + std::to_string(channels) + " channels; expected 1, 3 (BGR) or 4 (BGRA)");
  }
  cv::Mat grey;
  if (channels == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else if (channels == 4) {
    cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
  } else {
    grey = image;
  }
  switch (depth) {
    case CV_8U:
      return grey;
    case CV_16U: {
      cv::Mat out;
      grey.convertTo(out, CV_8U, 1.0 / 256.0);
      return out;
    }
    case CV_32F:
    case CV_64F: {
      cv::Mat out;
      grey.convertTo(out, CV_8U, 255.0);  // saturating: values outside 0..1 clip
      return out;
    }
    default:
      throw InputError("frame depth " + std::to_string(depth) + " is not supported (8/16-bit integer or float)");
  }
}

std::optional<Marker> DetectOneMarker(const cv::Mat& image) {
  MarkerDetector detector;
  const auto result = detector.Detect(ToGrey(image));
  if (result.markers.empty()) return std::nullopt;
  return result.markers.front();
}

bool SimdScan() { return kSimdScan; }

CentroidMode ParseCentroidMode(const std::string& text, const std::string& field) {
  if (text == "weighted") return CentroidMode::kWeighted;
  if (text == "binary") return CentroidMode::kBinary;
  throw InputError(field + ": '" + text + "' is not a centroid mode (weighted or binary)");
}

}  // namespace navcal::core
