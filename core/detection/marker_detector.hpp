#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace navcal::core {

class GlareMask;

/// How a marker's centre is computed from its pixels.
enum class CentroidMode {
  kWeighted,  ///< sub-pixel: intensity above the local background, over the blob and a margin (default)
  kBinary,    ///< the paper's rule: mean coordinates of the pixels above the threshold
};

/// Parameters of the LED marker detector. The defaults follow the paper (5 px rule) and a dark
/// floor with a bright LED; only what differs needs to be set.
struct MarkerDetectorConfig {
  bool auto_threshold = true;       ///< true: threshold from frame statistics (see docs/detection.md)
  int threshold = 128;              ///< grey level 1..255 used when auto_threshold is false; pixels >= it are bright
  double auto_noise_k = 6.0;        ///< auto: candidate level = background + k * noise sigma; typical 6
  int auto_min_contrast = 16;       ///< auto: candidate level at least this many grey levels above background
  double auto_peak_fraction = 0.2;  ///< auto: final level = background + fraction * (brightest LED peak - background)
  double auto_min_relative_peak =
      0.5;  ///< auto: a marker's peak above background is at least this fraction of the brightest's (dim glare)
  int auto_samples = 4096;  ///< auto: about this many pixels, on a regular grid, make the background histogram
  int auto_refresh_frames =
      16;  ///< auto: whole frames reuse the background statistics for at most this many frames (1 = every frame)
  double auto_refresh_levels = 1.0;  ///< auto: a frame whose sparse check (1/16 of the grid) moved more than max(this,
                                     ///< sigma/2) grey levels resamples
  CentroidMode centroid = CentroidMode::kWeighted;  ///< centre rule
  int weighted_margin_px =
      2;                    ///< weighted mode: pixels around the bounding box included; their border is the background
  int min_width_px = 5;     ///< the paper's rule: a marker spans at least 5 px on both axes
  int min_height_px = 5;    ///< see min_width_px
  int max_width_px = 120;   ///< larger blobs (lamps, windows) are rejected
  int max_height_px = 120;  ///< see max_width_px
  double min_fill_ratio = 0.4;    ///< area / (width * height); a disc gives 0.785, a diagonal streak much less
  double max_aspect_ratio = 2.5;  ///< max(width, height) / min(width, height); a round LED gives about 1
  int min_peak = 0;               ///< grey level the peak must reach (auto mode: the robust peak); 0 disables
  int max_markers = 16;           ///< at most this many markers, the most LED-like (highest score) first
  double max_led_diameter_px =
      14.0;  ///< LED score: a half-contrast area wider than this (equivalent diameter) is glare-like; radius 6 LED ~12
  double auto_min_shape = 0.5;  ///< auto: a candidate whose shape score (0..1, docs/detection.md) is below is glare
  double auto_min_relative_score =
      0.5;  ///< auto: a candidate scoring below this fraction of the frame's best is glare (glare <= 60 % of an LED)

  /// Throws InputError naming the first bad field and its value.
  void Validate() const;
};

/// One detected marker (an LED blob). Pixel coordinates in the OpenCV convention: x right, y down,
/// the centre of the top-left pixel is (0, 0).
struct Marker {
  double px = 0.0;        ///< centre x, pixels
  double py = 0.0;        ///< centre y, pixels
  int width_px = 0;       ///< bounding-box width of the pixels above the threshold
  int height_px = 0;      ///< bounding-box height
  int area_px = 0;        ///< number of pixels above the threshold
  int peak = 0;           ///< brightest grey level in the blob
  double flux = 0.0;      ///< sum of grey levels above the background (weighted mode) or of the pixels (binary)
  double contrast = 0.0;  ///< peak minus the floor (auto: the frame's median; fixed: the window's border), grey levels
  double shape = 0.0;     ///< 0..1: how LED-like the profile is (sharp edge, compact); docs/detection.md
  double score = 0.0;     ///< 0..1: LED-likeness, contrast / 255 x shape x saturation term; markers rank by it
  int x0 = 0;             ///< bounding box: first column
  int y0 = 0;             ///< bounding box: first row
};

/// Everything one detection pass found, with its quality figures.
struct DetectionResult {
  std::vector<Marker> markers;  ///< accepted markers, highest score first, at most max_markers
  int threshold = 0;            ///< grey level used (the final auto level in auto mode)
  double background = 0.0;      ///< auto mode: median background grey level; fixed mode: 0
  double noise_sigma = 0.0;     ///< auto mode: robust noise sigma of the background, grey levels
  int blobs = 0;                ///< connected blobs found above the threshold
  int rejected = 0;             ///< blobs rejected by the filters (size, shape, peak) or cut
  int cut = 0;                  ///< region searches: blobs the region's edge cuts (pixels beyond it), not reported
  bool background_sampled =
      false;  ///< auto mode: the background histogram was sampled for this frame (false: the last one's, checked)
  int seed_level = 0;  ///< auto mode, whole frames: candidates grown from blobs at this level (0: the whole low scan)
};

/// The marker detector: one pass over the frame thresholds each row, run-length encodes its bright
/// pixels (SSE2 skips dark spans 64 bytes at a time; a scalar loop where SSE2 is missing or
/// NAVCAL_SCALAR_SCAN is defined), joins runs into 8-connected blobs with
/// per-blob accumulators (no label image), then filters and computes centres; narrow regions are
/// searched from every min_height_px-th row. In auto mode a detector carries what it learnt of
/// earlier whole frames: the background statistics, which lag the frame's own by at most the
/// per-frame check's tolerance, and the seed level, which changes only its speed
/// (docs/detection.md). Not thread-safe: use one detector per thread (it keeps scratch buffers).
class MarkerDetector {
 public:
  /// Throws InputError if the config is invalid.
  explicit MarkerDetector(MarkerDetectorConfig config = {});

  /// Detects markers in a whole grey frame (CV_8UC1; see ToGrey for other types).
  DetectionResult Detect(const cv::Mat& grey);
  /// Detects markers whose pixels lie within `region` (clipped to the frame): tracking windows.
  DetectionResult Detect(const cv::Mat& grey, cv::Rect region);
  /// The same into `out`, whose storage is reused (a tracker's windows, frame after frame).
  void Detect(const cv::Mat& grey, cv::Rect region, DetectionResult& out);
  /// The same, auto mode sampling the floor over `floor_region` (clipped to the frame) instead of
  /// `region`: a tight window, of which its marker is a large share, samples a wider one.
  void Detect(const cv::Mat& grey, cv::Rect region, cv::Rect floor_region, DetectionResult& out);

  /// Pixels of `mask` are never bright (learned glare). The mask must outlive its use; nullptr clears.
  void SetGlareMask(const GlareMask* mask) { mask_ = mask; }
  const MarkerDetectorConfig& config() const { return config_; }

 private:
  struct Background {
    double median = 0.0;  // grey level of the floor
    double sigma = 0.0;   // robust noise sigma, grey levels
  };
  // Auto mode: the background of `region`; whole frames reuse the last one's while its check holds.
  Background AutoBackground(const cv::Mat& grey, cv::Rect region, bool& sampled);
  // Per-blob accumulators, exact integers: a run [x0, x1] of row y with grey levels v adds
  // n += len, sum_x += sum of x, sum_y += y len, sum_i += sum v.
  struct Blob {
    std::int64_t n = 0, sum_x = 0, sum_y = 0, sum_i = 0;
    int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
    int peak = 0;
    int shape_peak = 0;  // auto mode: robust peak the LED score's shape counts from; 0: the peak
    int parent = 0;      // union-find: blobs merged into another point to it
    int seed_x = 0;      // one pixel of the blob (its first run's first)
    int seed_y = 0;
    int peak_x = 0;  // a pixel of the blob at its peak
    int peak_y = 0;
  };
  struct Run {
    int x0;    // first column, inclusive, frame coordinates
    int x1;    // last column, inclusive
    int blob;  // blob index (possibly not the root)
  };
  void Scan(const cv::Mat& grey, cv::Rect region, int threshold);
  void ScanEveryRow(const cv::Mat& grey, cv::Rect region, int threshold);
  void ScanRow(const cv::Mat& grey, int y, int ox, int w, int x, int threshold);
  void FloodScan(const cv::Mat& grey, cv::Rect region, int threshold);
  void ResetVisited(cv::Rect region);
  bool Visited(int x, int y) const;
  Blob Flood(const cv::Mat& grey, int threshold, int y, int x0, int x1, bool sums);
  template <int kStrip>
  bool FloodCompact(const cv::Mat& grey, int threshold, int y, int x0, int x1, Blob& out);
  void MarkVisited(int y, int x0, int x1);
  Blob FloodFrom(const cv::Mat& grey, int threshold, int x, int y, bool sums);
  void CollectRoots(std::vector<Blob>& out) const;
  int LowBlobs(const cv::Mat& grey, cv::Rect region, int low, int seed_level, int pixels);
  int RobustPeak(const cv::Mat& grey, const Blob& b, int floor, int rank) const;
  bool HasPart(const cv::Mat& grey, const Blob& b, int level, int low, int pixels);
  void AutoCandidates(const cv::Mat& grey, cv::Rect region, cv::Rect floor_region, bool whole, DetectionResult& result);
  void AddRun(const std::uint8_t* row, int x0, int x1, int y, std::int64_t sum_i, int peak);
  int Find(int blob);
  void Union(int into, int from);
  // The marker of `blob` into `m` (a default Marker); false where the filters reject it.
  // `floor_level`: the grey level the score's contrast counts from; nullopt: the window's border.
  bool MakeMarker(const cv::Mat& grey, const Blob& blob, int threshold, std::optional<double> floor_level,
                  Marker& m) const;

  MarkerDetectorConfig config_;
  const GlareMask* mask_ = nullptr;
  std::vector<Blob> blobs_;
  std::vector<Run> prev_runs_;
  std::vector<Run> cur_runs_;
  std::size_t prev_cursor_ = 0;
  std::vector<std::uint8_t> scratch_;
  std::vector<Blob> candidates_;        // auto mode: blobs at the final level, before the filters
  std::vector<Blob> low_;               // auto mode: blobs at the low level that pass the size rule
  std::vector<Blob> kept_;              // auto mode: low-level blobs that stand out enough
  std::vector<Blob> seeds_;             // auto mode, whole frames: blobs at the seed level
  std::vector<Blob> parts_;             // auto mode: large enough blobs inside a candidate's box
  std::vector<int> robust_;             // auto mode: robust peak of each low_ blob, -1 when not ranked
  std::vector<std::size_t> order_;      // auto mode: low_ by raw peak, brightest first
  int seed_hint_ = 0;                   // auto mode, whole frames: the level the next frame seeds from (0: none)
  std::vector<std::uint64_t> visited_;  // Flood: a bit per pixel of flood_region_, zero where not dirty
  std::vector<std::size_t> dirty_;      // Flood: words of visited_ set since ResetVisited
  cv::Rect flood_region_;
  int flood_words_ = 0;  // 64-bit words per row of flood_region_
  struct RowRun {
    int x0, x1, y;  // region columns, inclusive; frame row
    int from;       // the row it was found from (its own for the first run)
    int p0, p1;     // the columns of the run it was found from
  };
  std::vector<RowRun> flood_;  // FloodScan: runs whose neighbouring rows are still to look at
  // Whole-frame background statistics kept between frames (auto mode; docs/detection.md).
  struct BackgroundCache {
    cv::Size frame;        // frame size they belong to; empty: none yet
    Background full;       // from the whole grid
    Background check;      // from the sparse check grid, sampled with `full`
    int frames_since = 0;  // whole frames since they were sampled
  } background_;
};

/// A grey CV_8UC1 view or copy of any frame: 8-bit grey as is (no copy), BGR/BGRA converted,
/// 16-bit scaled by 1/256, float scaled from 0..1. Throws InputError for empty frames and
/// unsupported types, naming the type.
cv::Mat ToGrey(const cv::Mat& image);

/// The one marker of a frame with the default config (the most LED-like accepted blob), or nullopt.
std::optional<Marker> DetectOneMarker(const cv::Mat& image);

/// True when the scan skips dark spans with SSE2; false for the scalar fallback (no SSE2, or the
/// build option NAVCAL_SCALAR_SCAN).
bool SimdScan();

/// Parses "weighted" or "binary"; throws InputError naming `field` otherwise.
CentroidMode ParseCentroidMode(const std::string& text, const std::string& field);

}  // namespace navcal::core
