#include "sim/camera/camera.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numbers>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "core/base/config_check.hpp"

namespace navcal::sim {
namespace {

constexpr int kSupersample = 2;         // static render: pinhole pixels per output pixel, each axis
constexpr double kTexelM = 0.002;       // floor texture resolution, metres
constexpr double kMotionStepPx = 0.25;  // at most this much image motion between sub-frame samples

// R2 low-discrepancy offsets in [-0.5, 0.5): sub-pixel positions of the body samples.
cv::Point2d R2Offset(int s) {
  const double a = 0.5 + s * 0.7548776662466927, b = 0.5 + s * 0.5698402909980532;
  return {a - std::floor(a) - 0.5, b - std::floor(b) - 0.5};
}

}  // namespace

struct SimulatedCamera::RobotSamples {
  const RobotAppearance* look = nullptr;  ///< how this robot is drawn
  std::vector<RobotPlacement> at;         ///< one per sub-frame sample, in time order
  cv::Rect footprint;                     ///< pixels the box may cover during the exposure
};

SimulatedCamera::~SimulatedCamera() = default;

// The static images are shared read-only (cv::Mat copies are references); the per-frame buffer
// is the new camera's own.
SimulatedCamera::SimulatedCamera(const SimulatedCamera& scene_from, std::uint64_t seed)
    : SimulatedCamera(scene_from.model_.config(), scene_from.scene_, scene_from.sensor_config_, seed,
                      scene_from.static_render()) {}

SimulatedCamera::SimulatedCamera(const CameraConfig& camera, const SceneConfig& scene, const SensorConfig& sensor,
                                 std::uint64_t seed, const StaticRender& rendered)
    : model_(core::Validated(camera)),
      scene_(core::Validated(scene)),
      sensor_config_(core::Validated(sensor)),
      sensor_(sensor, camera.width_px, camera.height_px, camera.lens.cx_px, camera.lens.cy_px, seed),
      clock_(sensor, seed),
      renderer_name_(rendered.renderer_name),
      rays_(rendered.rays),
      static_radiance_(rendered.radiance),
      static_electrons_(rendered.electrons) {
  const cv::Size size(camera.width_px, camera.height_px);
  if (rays_.size() != size || rays_.type() != CV_32FC3 || static_radiance_.size() != size ||
      static_radiance_.type() != CV_32FC1 || static_electrons_.size() != size || static_electrons_.type() != CV_32FC1)
    throw std::runtime_error("camera: the static render does not fit this camera's image");
  static_sigma_ = sensor_.NoiseSigma(static_electrons_);
  BuildAppearances();
}

// One appearance per listed look, plus the scalar look when some robot has none listed.
void SimulatedCamera::BuildAppearances() {
  for (const RobotLook& look : scene_.robot_looks) appearances_.emplace_back(scene_, look, model_.centre_in_floor());
  if (appearances_.empty() || scene_.robots > static_cast<int>(scene_.robot_looks.size()))
    appearances_.emplace_back(scene_, model_.centre_in_floor());
}

const RobotAppearance& SimulatedCamera::Appearance(int robot_index) const {
  const std::size_t k = static_cast<std::size_t>(std::max(robot_index, 0));
  return k < scene_.robot_looks.size() ? appearances_[k] : appearances_.back();
}

// The static scene through the lens: for every output pixel, four sub-pixel samples are
// undistorted into a pinhole render with twice the resolution and a field of view wide enough
// for all of them (the barrel lens sees more than the pinhole of the same focal length); the
// render is sampled bilinearly there and the four samples averaged.
SimulatedCamera::SimulatedCamera(const CameraConfig& camera, const SceneConfig& scene, const SensorConfig& sensor,
                                 std::uint64_t seed)
    : model_(core::Validated(camera)),
      scene_(core::Validated(scene)),
      sensor_config_(core::Validated(sensor)),
      sensor_(sensor, camera.width_px, camera.height_px, camera.lens.cx_px, camera.lens.cy_px, seed),
      clock_(sensor, seed) {
  BuildAppearances();
  const int w = camera.width_px, h = camera.height_px;
  const Lens& lens = model_.lens();
  const cv::Matx33d& r = model_.floor_from_camera();
  // Normalised coordinates of the pixel centres (Newton, each row started from its left
  // neighbour), then of the 2x2 sub-pixel samples by bilinear interpolation of that grid (the
  // static background needs no more: the error is second order, ~1e-6 px).
  rays_.create(h, w, CV_32FC3);
  cv::Mat centres(h, w, CV_64FC2);
  std::atomic<bool> failed{false};
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      std::optional<cv::Point2d> guess;
      for (int u = 0; u < w; ++u) {
        const auto xy = lens.NormalizedFromPixel({double(u), double(v)}, guess);
        if (!xy) {
          failed = true;
          return;
        }
        guess = xy;
        centres.at<cv::Vec2d>(v, u) = cv::Vec2d(xy->x, xy->y);
        const cv::Vec3d ray = r * cv::Vec3d(xy->x, xy->y, 1.0);
        rays_.at<cv::Vec3f>(v, u) = cv::Vec3f(float(ray[0]), float(ray[1]), float(ray[2]));
      }
    }
  });
  if (failed) throw std::runtime_error("camera: the lens distortion cannot be inverted over the image");
  const double q = 0.5 / kSupersample;
  const cv::Point2d offsets[4] = {{-q, -q}, {q, -q}, {-q, q}, {q, q}};
  cv::Mat sub[4];
  for (int k = 0; k < 4; ++k) {
    sub[k].create(h, w, CV_64FC2);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        // Interpolate between this pixel and the neighbours on the offset's side (extrapolate
        // at the image border).
        const int du = offsets[k].x < 0 ? (u > 0 ? -1 : 1) : (u + 1 < w ? 1 : -1);
        const int dv = offsets[k].y < 0 ? (v > 0 ? -1 : 1) : (v + 1 < h ? 1 : -1);
        const double a = std::abs(offsets[k].x) * (du * offsets[k].x > 0 ? 1 : -1);
        const double b = std::abs(offsets[k].y) * (dv * offsets[k].y > 0 ? 1 : -1);
        const cv::Vec2d p00 = centres.at<cv::Vec2d>(v, u), p01 = centres.at<cv::Vec2d>(v, u + du);
        const cv::Vec2d p10 = centres.at<cv::Vec2d>(v + dv, u), p11 = centres.at<cv::Vec2d>(v + dv, u + du);
        sub[k].at<cv::Vec2d>(v, u) = (1 - b) * ((1 - a) * p00 + a * p01) + b * ((1 - a) * p10 + a * p11);
      }
  }

  double x_min = 1e9, x_max = -1e9, y_min = 1e9, y_max = -1e9;
  for (const cv::Mat& m : sub) {
    std::vector<cv::Mat> xy;
    cv::split(m, xy);
    double lo, hi;
    cv::minMaxLoc(xy[0], &lo, &hi);
    x_min = std::min(x_min, lo);
    x_max = std::max(x_max, hi);
    cv::minMaxLoc(xy[1], &lo, &hi);
    y_min = std::min(y_min, lo);
    y_max = std::max(y_max, hi);
  }
  FloorView view;
  const int margin = 4;
  view.fx_px = kSupersample * camera.lens.fx_px;
  view.fy_px = kSupersample * camera.lens.fy_px;
  view.cx_px = -x_min * view.fx_px + margin;
  view.cy_px = -y_min * view.fy_px + margin;
  view.width_px = static_cast<int>(std::ceil((x_max - x_min) * view.fx_px)) + 2 * margin + 1;
  view.height_px = static_cast<int>(std::ceil((y_max - y_min) * view.fy_px)) + 2 * margin + 1;
  view.floor_from_camera = r;
  view.centre_in_floor_m = model_.centre_in_floor();

  // The floor footprint of the wide view (its corners and edge midpoints), plus a margin.
  double fx0 = 1e9, fx1 = -1e9, fy0 = 1e9, fy1 = -1e9;
  for (const double a : {0.0, 0.5, 1.0})
    for (const double b : {0.0, 0.5, 1.0}) {
      const cv::Vec3d ray = r * cv::Vec3d(x_min + a * (x_max - x_min), y_min + b * (y_max - y_min), 1.0);
      if (ray[2] >= -1e-9) throw std::runtime_error("camera: the view reaches the horizon; tilt it down");
      const double s = -view.centre_in_floor_m[2] / ray[2];
      fx0 = std::min(fx0, view.centre_in_floor_m[0] + s * ray[0]);
      fx1 = std::max(fx1, view.centre_in_floor_m[0] + s * ray[0]);
      fy0 = std::min(fy0, view.centre_in_floor_m[1] + s * ray[1]);
      fy1 = std::max(fy1, view.centre_in_floor_m[1] + s * ray[1]);
    }
  view.texel_m = kTexelM;
  view.texture_x0_m = fx0 - 0.05;
  view.texture_y0_m = fy0 - 0.05;
  const int cols = static_cast<int>(std::ceil((fx1 - fx0 + 0.1) / kTexelM));
  const int rows = static_cast<int>(std::ceil((fy1 - fy0 + 0.1) / kTexelM));
  if (static_cast<double>(cols) * rows > 64e6) throw std::runtime_error("camera: the view covers too much floor");
  view.diffuse_radiance = MakeFloorTexture(scene, view.texture_x0_m, view.texture_y0_m, cols, rows, kTexelM, seed);
  for (const LampConfig& lamp : scene.lamps) {
    view.lamps.push_back({cv::Vec3d(lamp.x_mm, lamp.y_mm, lamp.z_mm) / 1000.0, lamp.glare, lamp.spread_rad});
  }

  std::unique_ptr<GlContext> context = CreateOffscreenContext();
  renderer_name_ = context->RendererName();
  const cv::Mat pinhole = RenderFloor(*context, view);

  static_radiance_ = cv::Mat::zeros(h, w, CV_32FC1);
  for (const cv::Mat& m : sub) {
    cv::Mat map(h, w, CV_32FC2);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const cv::Vec2d xy = m.at<cv::Vec2d>(v, u);
        map.at<cv::Vec2f>(v, u) =
            cv::Vec2f(float(xy[0] * view.fx_px + view.cx_px), float(xy[1] * view.fy_px + view.cy_px));
      }
    cv::Mat sampled;
    cv::remap(pinhole, sampled, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    static_radiance_ += sampled * 0.25;
  }
  static_electrons_ = static_radiance_.clone();
  sensor_.Expose(static_electrons_, {0, 0});
  sensor_.Bloom(static_electrons_);
  static_sigma_ = sensor_.NoiseSigma(static_electrons_);
}

// Bilinear interpolation of the pixel-centre ray table: the ray field is smooth, so the error
// is second order in the sub-pixel offset (below 1e-4 px for the paper-like lens).
cv::Vec3d SimulatedCamera::RayAt(double u, double v) const {
  const double uc = std::clamp(u, 0.0, rays_.cols - 1.000001), vc = std::clamp(v, 0.0, rays_.rows - 1.000001);
  const int i = static_cast<int>(uc), j = static_cast<int>(vc);
  const double a = u - i, b = v - j;  // unclamped: linear extrapolation beyond the border
  const cv::Vec3f& r00 = rays_.at<cv::Vec3f>(j, i);
  const cv::Vec3f& r01 = rays_.at<cv::Vec3f>(j, i + 1);
  const cv::Vec3f& r10 = rays_.at<cv::Vec3f>(j + 1, i);
  const cv::Vec3f& r11 = rays_.at<cv::Vec3f>(j + 1, i + 1);
  cv::Vec3d out;
  for (int k = 0; k < 3; ++k) {
    out[k] = (1 - b) * ((1 - a) * r00[k] + a * r01[k]) + b * ((1 - a) * r10[k] + a * r11[k]);
  }
  return out;
}

std::optional<cv::Point2d> SimulatedCamera::LedPixel(int robot_index, const core::Pose2& pose) const {
  const RobotPlacement at = Appearance(robot_index).Place(pose);
  return model_.ProjectToImage({at.led_m[0], at.led_m[1]}, at.led_m[2]);
}

std::optional<cv::Point2d> SimulatedCamera::SecondLedPixel(int robot_index, const core::Pose2& pose) const {
  const RobotPlacement at = Appearance(robot_index).Place(pose);
  if (!at.has_second_led) return std::nullopt;
  return model_.ProjectToImage({at.second_led_m[0], at.second_led_m[1]}, at.second_led_m[2]);
}

cv::Mat SimulatedCamera::Render(std::int64_t frame_key, double t_start_s, const PoseAt& pose_at,
                                RenderBuffers& buffers) const {
  // The electrons before read-out depend on the poses only. A still scene (the calibration
  // procedure: frame after frame of a robot placed by hand) reuses the last frame's; only the
  // read-out noise differs. Poses are asked for in a fixed order, so equal lists mean equal frames.
  std::vector<double> poses;
  const PoseAt recorded = [&pose_at, &poses](int robot, double t) {
    const core::Pose2 p = pose_at(robot, t);
    poses.insert(poses.end(), {static_cast<double>(robot), p.x_m, p.y_m, p.theta_rad});
    return p;
  };
  const double exposure = sensor_config_.exposure_s;
  const cv::Rect frame(0, 0, model_.width(), model_.height());
  std::vector<RobotSamples> robots;
  for (int i = 0; i < scene_.robots; ++i) {
    const RobotAppearance& look = Appearance(i);
    const RobotPlacement a = look.Place(recorded(i, t_start_s));
    const RobotPlacement b = look.Place(recorded(i, t_start_s + exposure));
    // Enough samples that the box corners and the LED move at most kMotionStepPx between them.
    cv::Vec3d ca[8], cb[8];
    look.Corners(a, ca);
    look.Corners(b, cb);
    double motion_px = 0.0;
    for (int k = 0; k < 8; ++k) {
      const auto pa = model_.ProjectPoint(ca[k]), pb = model_.ProjectPoint(cb[k]);
      if (pa && pb) motion_px = std::max(motion_px, std::hypot(pa->x - pb->x, pa->y - pb->y));
    }
    const int n = motion_px < 1e-3 ? 1
                                   : std::clamp(static_cast<int>(std::ceil(motion_px / kMotionStepPx)) + 1, 2,
                                                sensor_config_.max_motion_samples);
    RobotSamples rs;
    rs.look = &look;
    double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9;
    bool visible = true;
    for (int k = 0; k < n; ++k) {
      rs.at.push_back(look.Place(recorded(i, t_start_s + (k + 0.5) / n * exposure)));
      cv::Vec3d corners[8];
      look.Corners(rs.at.back(), corners);
      for (const cv::Vec3d& c : corners) {
        const auto p = model_.ProjectPoint(c);
        if (!p) {
          visible = false;
          break;
        }
        u0 = std::min(u0, p->x);
        u1 = std::max(u1, p->x);
        v0 = std::min(v0, p->y);
        v1 = std::max(v1, p->y);
      }
      if (!visible) break;
    }
    if (!visible) continue;
    rs.footprint = cv::Rect(cv::Point(int(std::floor(u0)) - 1, int(std::floor(v0)) - 1),
                            cv::Point(int(std::ceil(u1)) + 2, int(std::ceil(v1)) + 2));
    if ((rs.footprint & frame).empty()) continue;
    robots.push_back(std::move(rs));
  }
  cv::Mat out;
  const auto key = static_cast<std::uint64_t>(frame_key);
  if (buffers.valid && poses == buffers.last_poses) {
    sensor_.ReadOut(static_electrons_, static_sigma_, buffers.patches, out, key);
    return out;
  }
  buffers.valid = false;
  buffers.last_poses = std::move(poses);
  buffers.patches.clear();
  // Regions to write (footprint plus the optics' reach) and to compute (plus that again);
  // robots whose regions overlap are composited together.
  const int m = sensor_.BlurMarginPx();
  std::vector<std::vector<int>> groups;
  std::vector<cv::Rect> write;
  for (std::size_t i = 0; i < robots.size(); ++i) {
    groups.push_back({static_cast<int>(i)});
    const cv::Rect& f = robots[i].footprint;
    write.push_back(cv::Rect(f.x - m, f.y - m, f.width + 2 * m, f.height + 2 * m) & frame);
  }
  for (bool merged = true; merged;) {
    merged = false;
    for (std::size_t i = 0; i < write.size() && !merged; ++i)
      for (std::size_t j = i + 1; j < write.size() && !merged; ++j) {
        if ((write[i] & write[j]).empty()) continue;
        write[i] |= write[j];
        groups[i].insert(groups[i].end(), groups[j].begin(), groups[j].end());
        write.erase(write.begin() + static_cast<std::ptrdiff_t>(j));
        groups.erase(groups.begin() + static_cast<std::ptrdiff_t>(j));
        merged = true;
      }
  }
  for (std::size_t g = 0; g < groups.size(); ++g) {
    std::vector<RobotSamples> members;
    for (int i : groups[g]) members.push_back(robots[i]);
    const cv::Rect& wr = write[g];
    const cv::Rect compute = cv::Rect(wr.x - m, wr.y - m, wr.width + 2 * m, wr.height + 2 * m) & frame;
    buffers.patches.push_back(CompositeGroup(members, compute, wr));
  }
  buffers.valid = true;
  sensor_.ReadOut(static_electrons_, static_sigma_, buffers.patches, out, key);
  return out;
}

// How far the box and the pixel's sample rays may stray from the box at `mid` and the pixel's
// centre ray, on the floor plane, metres: the largest corner motion from `mid` over the
// exposure plus 0.96 pixel (0.71 for the sample offsets, the rest for the ray table's bilinear
// interpolation and rounding), measured at the floor where a pixel covers most.
double SimulatedCamera::BodyMarginM(const RobotSamples& r, const RobotPlacement& mid) const {
  cv::Vec3d mid_corners[8];
  r.look->Corners(mid, mid_corners);
  double motion = 0.0;
  for (const RobotPlacement& at : r.at) {
    cv::Vec3d corners[8];
    r.look->Corners(at, corners);
    for (int k = 0; k < 8; ++k)
      motion = std::max(motion, std::hypot(corners[k][0] - mid_corners[k][0], corners[k][1] - mid_corners[k][1]));
  }
  // Floor metres per pixel at the footprint's centre.
  const double uc = r.footprint.x + 0.5 * r.footprint.width, vc = r.footprint.y + 0.5 * r.footprint.height;
  const cv::Vec3d eye = model_.centre_in_floor();
  const auto on_floor = [&eye](const cv::Vec3d& ray) {
    const double t = -eye[2] / std::min(ray[2], -1e-9);
    return cv::Vec2d(eye[0] + t * ray[0], eye[1] + t * ray[1]);
  };
  const cv::Vec2d c = on_floor(RayAt(uc, vc));
  const double pixel_m =
      std::max(cv::norm(on_floor(RayAt(uc + 1.0, vc)) - c), cv::norm(on_floor(RayAt(uc, vc + 1.0)) - c));
  return motion + 0.96 * pixel_m + 1e-4;
}

// The moving part of one frame in one region: the box by ray casting at ns samples per pixel,
// each at its own sub-pixel offset and sub-frame time (antialiasing and motion blur at once),
// then the LED at every sub-frame time (its centre matters to 0.01 px).
ElectronPatch SimulatedCamera::CompositeGroup(const std::vector<RobotSamples>& robots, cv::Rect compute,
                                              cv::Rect write) const {
  cv::Mat patch = static_radiance_(compute).clone();
  int ns = 4;
  for (const RobotSamples& r : robots) ns = std::max(ns, static_cast<int>(r.at.size()));
  std::vector<cv::Point2d> offsets;
  for (int s = 0; s < ns; ++s) offsets.push_back(R2Offset(s));
  for (const RobotSamples& r : robots) {
    const cv::Rect f = r.footprint & compute;
    const int nt = static_cast<int>(r.at.size());
    // Pixels well inside the top face or well clear of the box over the whole exposure are
    // decided from their centre ray (RobotAppearance::Classify): the top's radiance there, or
    // the background. The margin covers the sub-pixel sample offsets (0.71 px, at the floor,
    // where a pixel is widest, plus a quarter for the bilinear ray table) and the box's motion
    // from its mid-exposure placement. Only the pixels near its edges are sampled ns times. The
    // top's radiance varies over a pixel by a fraction of a per cent (glossy highlights are
    // tens of pixels wide), so the average of the ns samples equals the centre value to ~1e-4.
    const RobotPlacement& mid = r.at[r.at.size() / 2];
    const double margin_m = fast_body_ ? BodyMarginM(r, mid) : -1.0;
    for (int v = f.y; v < f.y + f.height; ++v) {
      float* row = patch.ptr<float>(v - compute.y);
      for (int u = f.x; u < f.x + f.width; ++u) {
        const float background = row[u - compute.x];
        if (margin_m >= 0.0) {
          float top = 0.0f;
          const auto cover = r.look->Classify(RayAt(u, v), mid, margin_m, top);
          if (cover == RobotAppearance::RayCover::kMiss) continue;
          if (cover == RobotAppearance::RayCover::kTop) {
            row[u - compute.x] = top;
            continue;
          }
        }
        double sum = 0.0;
        int hits = 0;
        for (int s = 0; s < ns; ++s) {
          const cv::Point2d& o = offsets[static_cast<std::size_t>(s)];
          const cv::Vec3d ray = RayAt(u + o.x, v + o.y);
          float radiance = 0.0f;
          if (r.look->ShadeBody(ray, r.at[static_cast<std::size_t>(s * nt / ns)], radiance)) {
            sum += radiance;
            ++hits;
          } else {
            sum += background;
          }
        }
        if (hits > 0) row[u - compute.x] = static_cast<float>(sum / ns);
      }
    }
  }
  sensor_.Expose(patch, compute.tl());
  // The LEDs, after the body has been through the optics: a sub-pixel source must be blurred
  // by the lens BEFORE the pixels integrate it, or its centroid locks to pixel centres. Each
  // sub-frame sample adds the LED's flux as the disc's image (covariance J J^T r^2 / 4, J the
  // local image Jacobian of the LED plane) convolved with the defocus Gaussian, integrated over
  // each pixel on a q x q grid and normalised so the flux is conserved.
  const double sigma_d = sensor_config_.defocus_sigma_px;
  const double to_electrons = sensor_.electrons_per_radiance();
  const auto add_led = [&](const cv::Vec3d& led_m, double rad, double extra_radiance, double weight_t) {
    const auto c = model_.ProjectPoint(led_m);
    const auto cx = model_.ProjectPoint(led_m + cv::Vec3d(rad, 0, 0));
    const auto cy = model_.ProjectPoint(led_m + cv::Vec3d(0, rad, 0));
    if (!c || !cx || !cy) return;
    const cv::Point2d jx = *cx - *c, jy = *cy - *c;  // J * r
    const double area_px = std::numbers::pi * std::abs(jx.x * jy.y - jx.y * jy.x);
    const double sxx = sigma_d * sigma_d + (jx.x * jx.x + jy.x * jy.x) / 4.0;
    const double syy = sigma_d * sigma_d + (jx.y * jx.y + jy.y * jy.y) / 4.0;
    const double sxy = (jx.x * jx.y + jy.x * jy.y) / 4.0;
    const double det = sxx * syy - sxy * sxy;
    const double ixx = syy / det, iyy = sxx / det, ixy = -sxy / det;
    const double sigma_max = std::sqrt(std::max(sxx, syy));
    const double extra = extra_radiance * area_px * to_electrons * weight_t;
    const int q = std::clamp(static_cast<int>(std::ceil(2.0 / std::sqrt(std::min(sxx, syy)))), 4, 16);
    const int reach = static_cast<int>(std::ceil(4.0 * sigma_max)) + 1;
    const int u0 = std::max(compute.x, int(std::lround(c->x)) - reach);
    const int u1 = std::min(compute.br().x - 1, int(std::lround(c->x)) + reach);
    const int v0 = std::max(compute.y, int(std::lround(c->y)) - reach);
    const int v1 = std::min(compute.br().y - 1, int(std::lround(c->y)) + reach);
    if (u0 > u1 || v0 > v1) return;
    cv::Mat weights(v1 - v0 + 1, u1 - u0 + 1, CV_64FC1);
    double total = 0.0;
    for (int v = v0; v <= v1; ++v)
      for (int u = u0; u <= u1; ++u) {
        double sum = 0.0;
        for (int a = 0; a < q; ++a)
          for (int b = 0; b < q; ++b) {
            const double dx = u + (b + 0.5) / q - 0.5 - c->x, dy = v + (a + 0.5) / q - 0.5 - c->y;
            sum += std::exp(-0.5 * (ixx * dx * dx + 2.0 * ixy * dx * dy + iyy * dy * dy));
          }
        weights.at<double>(v - v0, u - u0) = sum;
        total += sum;
      }
    for (int v = v0; v <= v1; ++v)
      for (int u = u0; u <= u1; ++u) {
        patch.at<float>(v - compute.y, u - compute.x) += static_cast<float>(
            extra * weights.at<double>(v - v0, u - u0) / total * sensor_.vignetting().at<float>(v, u));
      }
  };
  for (const RobotSamples& r : robots) {
    const double weight_t = 1.0 / static_cast<double>(r.at.size());
    for (const RobotPlacement& at : r.at) {
      add_led(at.led_m, r.look->led_radius_m(), r.look->LedExtraRadiance(at), weight_t);
      if (at.has_second_led)
        add_led(at.second_led_m, r.look->second_led_radius_m(), r.look->LedExtraRadiance(at.second_led_m), weight_t);
    }
  }
  sensor_.Bloom(patch);
  return {write, patch(cv::Rect(write.tl() - compute.tl(), write.size())).clone()};
}

}  // namespace navcal::sim
