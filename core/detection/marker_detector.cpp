#include "core/detection/marker_detector.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <sstream>

#if defined(__SSE2__) && !defined(NAVCAL_SCALAR_SCAN)
#include <emmintrin.h>  // SSE2: always present on x86-64
#endif

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/base/error.hpp"
#include "core/detection/glare_mask.hpp"

namespace navcal::core {

namespace {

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
  while (x < w && row[x] < threshold) ++x;
  return x;
}
#else
constexpr bool kSimdScan = false;

// The portable fallback (no SSE2, or NAVCAL_SCALAR_SCAN): the same contract, one byte at a time.
inline int NextBright(const std::uint8_t* row, int x, int w, int threshold) {
  while (x < w && row[x] < threshold) ++x;
  return x;
}
#endif

struct BackgroundStats {
  double median = 0.0;
  double sigma = 0.0;
};

// Median and robust sigma (1.4826 * median absolute deviation) of a grid sample of the region.
// The LED covers a tiny fraction of the frame, so both describe the floor.
BackgroundStats SampleBackground(const cv::Mat& grey, cv::Rect region, int samples) {
  const double area = static_cast<double>(region.area());
  const int step = std::max(1, static_cast<int>(std::sqrt(area / std::max(1, samples))));
  std::array<int, 256> hist{};
  int n = 0;
  for (int y = region.y + step / 2; y < region.y + region.height; y += step) {
    const std::uint8_t* row = grey.ptr<std::uint8_t>(y);
    for (int x = region.x + step / 2; x < region.x + region.width; x += step) {
      ++hist[row[x]];
      ++n;
    }
  }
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
  a.sum_ix += b.sum_ix;
  a.sum_iy += b.sum_iy;
  a.x0 = std::min(a.x0, b.x0);
  a.x1 = std::max(a.x1, b.x1);
  a.y0 = std::min(a.y0, b.y0);
  a.y1 = std::max(a.y1, b.y1);
  a.peak = std::max(a.peak, b.peak);
  b.parent = into;
}

// Joins run [x0, x1] of row y to the runs of the previous row it touches (8-connectivity: the
// column ranges overlap after widening by one pixel), merging their blobs, or starts a new blob.
void MarkerDetector::AddRun(int x0, int x1, int y, std::int64_t sum_i, std::int64_t sum_ix, int peak) {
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
    blobs_.push_back(blob);
  }
  Blob& b = blobs_[static_cast<std::size_t>(label)];
  const std::int64_t len = x1 - x0 + 1;
  b.n += len;
  b.sum_x += (static_cast<std::int64_t>(x0) + x1) * len / 2;
  b.sum_y += static_cast<std::int64_t>(y) * len;
  b.sum_i += sum_i;
  b.sum_ix += sum_ix;
  b.sum_iy += static_cast<std::int64_t>(y) * sum_i;
  b.x0 = std::min(b.x0, x0);
  b.x1 = std::max(b.x1, x1);
  b.y1 = y;
  b.peak = std::max(b.peak, peak);
  cur_runs_.push_back({x0, x1, label});
}

// One pass over the rows of `region`: the only per-pixel work outside bright runs is the SIMD skip.
void MarkerDetector::Scan(const cv::Mat& grey, cv::Rect region, int threshold) {
  blobs_.clear();
  prev_runs_.clear();
  const int w = region.width;
  const int ox = region.x;
  for (int y = region.y; y < region.y + region.height; ++y) {
    cur_runs_.clear();
    prev_cursor_ = 0;
    const std::uint8_t* row = grey.ptr<std::uint8_t>(y) + ox;
    const auto* masked = mask_ != nullptr ? &mask_->RowIntervals(y) : nullptr;
    int x = 0;
    while (true) {
      x = NextBright(row, x, w, threshold);
      if (x >= w) break;
      const int start = x;
      std::int64_t sum_i = 0;
      std::int64_t sum_ix = 0;
      int peak = 0;
      if (masked == nullptr || masked->empty()) {
        for (; x < w && row[x] >= threshold; ++x) {
          const int v = row[x];
          sum_i += v;
          sum_ix += static_cast<std::int64_t>(v) * (x + ox);
          peak = std::max(peak, v);
        }
        AddRun(start + ox, x - 1 + ox, y, sum_i, sum_ix, peak);
        continue;
      }
      // A glare mask in this row: masked pixels end a run as dark pixels do.
      int run_start = -1;
      for (; x < w && row[x] >= threshold; ++x) {
        const bool is_masked = mask_->Contains(x + ox, y);
        if (is_masked) {
          if (run_start >= 0) AddRun(run_start + ox, x - 1 + ox, y, sum_i, sum_ix, peak);
          run_start = -1;
          continue;
        }
        if (run_start < 0) {
          run_start = x;
          sum_i = sum_ix = 0;
          peak = 0;
        }
        const int v = row[x];
        sum_i += v;
        sum_ix += static_cast<std::int64_t>(v) * (x + ox);
        peak = std::max(peak, v);
      }
      if (run_start >= 0) AddRun(run_start + ox, x - 1 + ox, y, sum_i, sum_ix, peak);
    }
    std::swap(prev_runs_, cur_runs_);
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
std::optional<Marker> MarkerDetector::MakeMarker(const cv::Mat& grey, const Blob& blob, int threshold,
                                                 std::optional<double> floor_level) const {
  Marker m;
  m.width_px = blob.x1 - blob.x0 + 1;
  m.height_px = blob.y1 - blob.y0 + 1;
  m.area_px = static_cast<int>(blob.n);
  m.peak = blob.peak;
  m.x0 = blob.x0;
  m.y0 = blob.y0;
  const auto& c = config_;
  if (m.width_px < c.min_width_px || m.height_px < c.min_height_px) return std::nullopt;
  if (m.width_px > c.max_width_px || m.height_px > c.max_height_px) return std::nullopt;
  if (m.area_px < c.min_fill_ratio * m.width_px * m.height_px) return std::nullopt;
  const double aspect = static_cast<double>(std::max(m.width_px, m.height_px)) / std::min(m.width_px, m.height_px);
  if (aspect > c.max_aspect_ratio) return std::nullopt;
  if (m.peak < c.min_peak) return std::nullopt;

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
  auto add_ring = [&](int v) {
    if (v < threshold) {
      ring_sum += v;
      ++ring_n;
    }
  };
  for (int y = wy0; y <= wy1; ++y) {
    const std::uint8_t* row = grey.ptr<std::uint8_t>(y);
    if (y == wy0 || y == wy1) {
      for (int x = wx0; x <= wx1; ++x) add_ring(row[x]);
    } else {
      add_ring(row[wx0]);
      if (wx1 != wx0) add_ring(row[wx1]);
    }
  }
  const double background = ring_n > 0 ? static_cast<double>(ring_sum) / static_cast<double>(ring_n) : 0.0;
  // The score's levels count from the floor (auto mode: the frame's median), not from the window's
  // border: a glare patch cut at a high threshold has a border on its own flank, and measured from
  // there its top would look like a small sharp bump.
  const double floor = floor_level.value_or(background);
  m.contrast = m.peak - floor;
  const double shape_contrast = (blob.shape_peak > 0 ? std::min(blob.shape_peak, m.peak) : m.peak) - floor;
  const int half_level = static_cast<int>(std::ceil(floor + 0.5 * shape_contrast));
  const int quarter_level = static_cast<int>(std::ceil(floor + 0.25 * shape_contrast));
  constexpr int kSaturatedLevel = 250;  // 8-bit sensors clip at 255; JPEG and gamma leave a few levels below
  std::int64_t half = 0;
  std::int64_t quarter = 0;
  std::int64_t saturated = 0;
  double sw = 0.0;
  double swx = 0.0;
  double swy = 0.0;
  for (int y = wy0; y <= wy1; ++y) {
    const std::uint8_t* row = grey.ptr<std::uint8_t>(y);
    // 32-bit counts and grey sums within a row (a row of 10^4 pixels sums to under 2^22), so that
    // the loop vectorises; the moment needs 64 bits.
    int row_i = 0;
    std::int64_t row_ix = 0;
    int row_half = 0;
    int row_quarter = 0;
    int row_saturated = 0;
    for (int x = wx0; x <= wx1; ++x) {
      const int v = row[x];
      row_i += v;
      row_ix += static_cast<std::int64_t>(v) * x;
      row_half += v >= half_level;
      row_quarter += v >= quarter_level;
      row_saturated += v >= kSaturatedLevel;
    }
    half += row_half;
    quarter += row_quarter;
    saturated += row_saturated;
    const int n = wx1 - wx0 + 1;
    const double row_w = static_cast<double>(row_i) - background * n;
    const double row_sum_x = 0.5 * (wx0 + wx1) * n;
    sw += row_w;
    swx += static_cast<double>(row_ix) - background * row_sum_x;
    swy += row_w * y;
  }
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
  return m;
}

DetectionResult MarkerDetector::Detect(const cv::Mat& grey) {
  return Detect(grey, cv::Rect(0, 0, grey.cols, grey.rows));
}

DetectionResult MarkerDetector::Detect(const cv::Mat& grey, cv::Rect region) {
  if (grey.empty()) throw InputError("detector: empty frame (0x0)");
  if (grey.type() != CV_8UC1) throw InputError("detector: frame must be 8-bit grey (CV_8UC1); use ToGrey");
  region &= cv::Rect(0, 0, grey.cols, grey.rows);
  DetectionResult result;
  if (region.empty()) return result;

  std::vector<Blob> candidates;
  auto collect_roots = [&](std::vector<Blob>& out) {
    for (std::size_t i = 0; i < blobs_.size(); ++i) {
      if (blobs_[i].parent == static_cast<int>(i)) out.push_back(blobs_[i]);
    }
  };

  if (!config_.auto_threshold) {
    result.threshold = config_.threshold;
    Scan(grey, region, result.threshold);
    collect_roots(candidates);
  } else {
    // Auto rule (docs/detection.md): candidates above background + max(min_contrast, k sigma);
    // the final level is background + fraction * (peak of the brightest candidate of marker size
    // - background), so it follows exposure, and dim glare falls below it.
    const auto stats = SampleBackground(grey, region, config_.auto_samples);
    result.background = stats.median;
    result.noise_sigma = stats.sigma;
    const int low =
        ClampLevel(stats.median + std::max<double>(config_.auto_min_contrast, config_.auto_noise_k * stats.sigma));
    Scan(grey, region, low);
    std::vector<Blob> low_blobs;
    collect_roots(low_blobs);
    // Blobs below the size rule here only shrink at a higher level: drop them now. For the others,
    // a robust peak: the k-th brightest pixel of the box, k = half the minimum marker area, so that
    // a dust speck or hot pixel sitting on a glare patch cannot lend the glare its brightness.
    const auto small = [&](const Blob& b) {
      return b.x1 - b.x0 + 1 < config_.min_width_px || b.y1 - b.y0 + 1 < config_.min_height_px;
    };
    const auto before = low_blobs.size();
    std::erase_if(low_blobs, small);
    result.rejected += static_cast<int>(before - low_blobs.size());
    // The LED score's shape counts from a second robust peak (MakeMarker): the k-th brightest with
    // k the area of the smallest disc the size rule admits, which no speck below the rule fills.
    const std::size_t rank = std::max(1, config_.min_width_px * config_.min_height_px / 2);
    const auto shape_rank = std::max<std::size_t>(
        rank, static_cast<std::size_t>(std::ceil(M_PI / 4.0 * config_.min_width_px * config_.min_height_px)));
    std::vector<int> robust_peak;
    robust_peak.reserve(low_blobs.size());
    int brightest = -1;
    for (Blob& b : low_blobs) {
      scratch_.clear();
      for (int y = b.y0; y <= b.y1; ++y) {
        const std::uint8_t* row = grey.ptr<std::uint8_t>(y);
        scratch_.insert(scratch_.end(), row + b.x0, row + b.x1 + 1);
      }
      // One pass over the box for the larger rank; the smaller one is among the pixels above it.
      const std::size_t k = std::min(rank, scratch_.size()) - 1;
      const std::size_t k2 = std::min(shape_rank, scratch_.size()) - 1;
      const auto kth = scratch_.begin() + static_cast<std::ptrdiff_t>(k);
      const auto kth2 = scratch_.begin() + static_cast<std::ptrdiff_t>(k2);
      std::nth_element(scratch_.begin(), kth2, scratch_.end(), std::greater<>());
      b.shape_peak = *kth2;
      if (k < k2) std::nth_element(scratch_.begin(), kth, kth2, std::greater<>());
      robust_peak.push_back(*kth);
      brightest = std::max(brightest, robust_peak.back());
    }
    const int high =
        brightest < 0 ? low : ClampLevel(stats.median + config_.auto_peak_fraction * (brightest - stats.median));
    result.threshold = std::max(low, high);
    if (brightest >= 0) {
      // Dim glare: a blob that stands out much less than the brightest one is no LED.
      const double min_peak = stats.median + config_.auto_min_relative_peak * (brightest - stats.median);
      std::vector<Blob> kept;
      for (std::size_t i = 0; i < low_blobs.size(); ++i) {
        if (robust_peak[i] >= min_peak && robust_peak[i] >= config_.min_peak) {
          kept.push_back(low_blobs[i]);
        } else {
          ++result.rejected;
        }
      }
      low_blobs = std::move(kept);
    }
    if (result.threshold == low) {
      candidates = std::move(low_blobs);
    } else {
      // Rescan only the candidates that can still pass, inside their bounding boxes.
      for (const Blob& b : low_blobs) {
        if (b.peak < result.threshold) continue;
        if (b.x1 - b.x0 + 1 < config_.min_width_px || b.y1 - b.y0 + 1 < config_.min_height_px) continue;
        Scan(grey, cv::Rect(b.x0, b.y0, b.x1 - b.x0 + 1, b.y1 - b.y0 + 1), result.threshold);
        const std::size_t first = candidates.size();
        collect_roots(candidates);
        for (std::size_t i = first; i < candidates.size(); ++i) candidates[i].shape_peak = b.shape_peak;
      }
      // Overlapping boxes can find one blob twice: keep the first.
      const auto same = [](const Blob& a, const Blob& c) {
        return a.x0 == c.x0 && a.y0 == c.y0 && a.x1 == c.x1 && a.y1 == c.y1 && a.n == c.n;
      };
      std::vector<Blob> unique;
      for (const Blob& b : candidates) {
        if (std::none_of(unique.begin(), unique.end(), [&](const Blob& u) { return same(u, b); })) unique.push_back(b);
      }
      candidates = std::move(unique);
    }
  }

  result.blobs = static_cast<int>(candidates.size());
  for (const Blob& b : candidates) {
    const auto floor_level = config_.auto_threshold ? std::optional<double>(result.background) : std::nullopt;
    if (auto m = MakeMarker(grey, b, result.threshold, floor_level)) {
      result.markers.push_back(*m);
    } else {
      ++result.rejected;
    }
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
  std::sort(result.markers.begin(), result.markers.end(),
            [](const Marker& a, const Marker& b) { return a.score > b.score; });
  if (result.markers.size() > static_cast<std::size_t>(config_.max_markers)) {
    result.rejected += static_cast<int>(result.markers.size()) - config_.max_markers;
    result.markers.resize(static_cast<std::size_t>(config_.max_markers));
  }
  return result;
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
