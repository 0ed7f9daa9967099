#include "sim/camera/scene.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "sim/base/random.hpp"

namespace navcal::sim {
namespace {

constexpr double kTopStepM = 0.008;  // resolution of the robot-top radiance table, metres
constexpr double kTopMarginM = 0.6;  // the table covers the field and this much around it

// Smooth 0..1 edge over `soft` metres around the interval [lo, hi].
double SoftInside(double v, double lo, double hi, double soft) {
  const auto step = [soft](double d) { return std::clamp(0.5 + d / soft, 0.0, 1.0); };
  return step(v - lo) * step(hi - v);
}

}  // namespace

double Irradiance(const SceneConfig& scene, const cv::Vec3d& p, const cv::Vec3d& n) {
  double e = scene.ambient;
  for (const LampConfig& lamp : scene.lamps) {
    const cv::Vec3d d = cv::Vec3d(lamp.x_mm, lamp.y_mm, lamp.z_mm) / 1000.0 - p;
    const double r2 = d.dot(d);
    const double c = n.dot(d) / std::sqrt(r2);
    if (c > 0.0) e += lamp.power * c / r2;
  }
  if (scene.window && n[2] > 0.5) {
    const double hx = scene.window_length_mm / 2000.0, hy = scene.window_width_mm / 2000.0;
    const double cx = scene.window_x_mm / 1000.0, cy = scene.window_y_mm / 1000.0;
    e += scene.window_irradiance * SoftInside(p[0], cx - hx, cx + hx, 0.04) * SoftInside(p[1], cy - hy, cy + hy, 0.04);
  }
  return e;
}

// Mirror direction r of the view vector about the normal; angle to the lamp by 2 asin(|r-d|/2).
double LampGlare(const SceneConfig& scene, const cv::Vec3d& p, const cv::Vec3d& n, const cv::Vec3d& eye,
                 double peak_scale, double spread_rad) {
  const cv::Vec3d v = cv::normalize(eye - p);
  const cv::Vec3d r = 2.0 * n.dot(v) * n - v;
  double g = 0.0;
  for (const LampConfig& lamp : scene.lamps) {
    const cv::Vec3d d = cv::normalize(cv::Vec3d(lamp.x_mm, lamp.y_mm, lamp.z_mm) / 1000.0 - p);
    const double a = 2.0 * std::asin(std::min(1.0, 0.5 * cv::norm(r - d)));
    const double s = a / spread_rad;
    if (s < 6.0) g += peak_scale * lamp.glare * std::exp(-0.5 * s * s);
  }
  return g;
}

cv::Mat MakeFloorTexture(const SceneConfig& scene, double x0, double y0, int cols, int rows, double texel,
                         std::uint64_t seed) {
  RandomStream tiles_rng(seed, "scene.tiles");
  RandomStream stains_rng(seed, "scene.stains");
  RandomStream grain_rng(seed, "scene.grain");
  const double tile = scene.tile_mm / 1000.0, seam = scene.seam_mm / 1000.0;
  // One albedo factor per tile, on a grid anchored at the floor origin.
  const int tx0 = static_cast<int>(std::floor(x0 / tile)) - 1, ty0 = static_cast<int>(std::floor(y0 / tile)) - 1;
  const int ntx = static_cast<int>(std::ceil(cols * texel / tile)) + 3;
  const int nty = static_cast<int>(std::ceil(rows * texel / tile)) + 3;
  std::vector<double> tile_factor(static_cast<std::size_t>(ntx * nty));
  for (double& f : tile_factor) f = 1.0 + scene.tile_variation * tiles_rng.Normal();
  struct Stain {
    double x, y, r, depth;
  };
  std::vector<Stain> stains;
  for (int i = 0; i < scene.stains; ++i) {
    const double sx = stains_rng.Uniform(x0, x0 + cols * texel), sy = stains_rng.Uniform(y0, y0 + rows * texel);
    const double sr = scene.stain_size_mm / 1000.0 * stains_rng.Uniform(0.3, 1.5);
    stains.push_back({sx, sy, sr, stains_rng.Uniform(-0.25, 0.15)});
  }
  // Fine grain: white noise blurred to about 3 texels, normalised to unit variance.
  cv::Mat grain(rows, cols, CV_32FC1);
  for (int i = 0; i < rows; ++i) {
    float* g = grain.ptr<float>(i);
    for (int j = 0; j < cols; ++j) g[j] = static_cast<float>(grain_rng.Normal());
  }
  cv::GaussianBlur(grain, grain, cv::Size(0, 0), 1.5);
  grain *= 1.5 * 2.0 * std::sqrt(std::numbers::pi);  // blur of sigma s divides the std by 2 s sqrt(pi)

  const double fx0 = 0.0, fy0 = 0.0, fx1 = scene.field_length_mm / 1000.0, fy1 = scene.field_width_mm / 1000.0;
  const double bw = scene.boundary_width_mm / 1000.0;
  cv::Mat out(rows, cols, CV_32FC1);
  const cv::Vec3d up(0, 0, 1);
  for (int i = 0; i < rows; ++i) {
    float* o = out.ptr<float>(i);
    const float* g = grain.ptr<float>(i);
    const double y = y0 + (i + 0.5) * texel;
    for (int j = 0; j < cols; ++j) {
      const double x = x0 + (j + 0.5) * texel;
      const int ti = static_cast<int>(std::floor(x / tile)) - tx0, tj = static_cast<int>(std::floor(y / tile)) - ty0;
      double albedo =
          scene.floor_albedo *
          tile_factor[static_cast<std::size_t>(std::clamp(tj, 0, nty - 1) * ntx + std::clamp(ti, 0, ntx - 1))];
      // Seams: distance to the nearest tile edge, anti-aliased over one texel.
      const double ex = std::abs(x - tile * std::round(x / tile)), ey = std::abs(y - tile * std::round(y / tile));
      const double seam_cover = std::clamp((seam / 2 - std::min(ex, ey)) / texel + 0.5, 0.0, 1.0);
      albedo = albedo * (1.0 - seam_cover) + scene.seam_albedo * seam_cover;
      for (const Stain& s : stains) {
        const double d2 = ((x - s.x) * (x - s.x) + (y - s.y) * (y - s.y)) / (s.r * s.r);
        if (d2 < 9.0) albedo *= 1.0 + s.depth * std::exp(-0.5 * d2);
      }
      albedo *= 1.0 + scene.grain * g[j];
      // The boundary tape: a band of width bw centred on the field edge.
      if (bw > 0.0) {
        const double in_outer =
            SoftInside(x, fx0 - bw / 2, fx1 + bw / 2, texel) * SoftInside(y, fy0 - bw / 2, fy1 + bw / 2, texel);
        const double in_inner =
            SoftInside(x, fx0 + bw / 2, fx1 - bw / 2, texel) * SoftInside(y, fy0 + bw / 2, fy1 - bw / 2, texel);
        const double tape = std::clamp(in_outer - in_inner, 0.0, 1.0);
        albedo = albedo * (1.0 - tape) + scene.boundary_albedo * tape;
      }
      o[j] = static_cast<float>(std::max(0.0, albedo) * Irradiance(scene, {x, y, 0.0}, up));
    }
  }
  return out;
}

RobotAppearance::RobotAppearance(const SceneConfig& scene, const cv::Vec3d& eye_m)
    : RobotAppearance(scene, scene.Look(static_cast<int>(scene.robot_looks.size())), eye_m) {}

RobotAppearance::RobotAppearance(const SceneConfig& scene, const RobotLook& look, const cv::Vec3d& eye_m)
    : scene_(scene),
      look_(look),
      eye_m_(eye_m),
      half_length_m_(look.body_length_m / 2),
      half_width_m_(look.body_width_m / 2),
      height_m_(look.body_height_m),
      led_radius_m_(look.led_diameter_mm / 2000.0),
      second_led_radius_m_(look.second_led_diameter_mm / 2000.0) {
  const double half_beam = scene.led_beam_deg / 2.0 * std::numbers::pi / 180.0;
  beam_exponent_ = std::log(0.5) / std::log(std::cos(half_beam));
  top_x0_m_ = -kTopMarginM;
  top_y0_m_ = -kTopMarginM;
  const int cols = static_cast<int>(std::ceil((scene.field_length_mm / 1000.0 + 2 * kTopMarginM) / kTopStepM)) + 1;
  const int rows = static_cast<int>(std::ceil((scene.field_width_mm / 1000.0 + 2 * kTopMarginM) / kTopStepM)) + 1;
  top_radiance_.create(rows, cols, CV_32FC1);
  const cv::Vec3d up(0, 0, 1);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) {
      const cv::Vec3d p(top_x0_m_ + j * kTopStepM, top_y0_m_ + i * kTopStepM, height_m_);
      top_radiance_.at<float>(i, j) =
          static_cast<float>(scene.top_albedo * Irradiance(scene, p, up) +
                             LampGlare(scene, p, up, eye_m, scene.top_glare, scene.top_glare_spread_rad));
    }
}

double RobotAppearance::TopRadiance(double x, double y) const {
  const double fu = (x - top_x0_m_) / kTopStepM, fv = (y - top_y0_m_) / kTopStepM;
  if (fu < 0.0 || fv < 0.0 || fu >= top_radiance_.cols - 1 || fv >= top_radiance_.rows - 1) {
    const cv::Vec3d p(x, y, height_m_), up(0, 0, 1);
    return scene_.top_albedo * Irradiance(scene_, p, up) +
           LampGlare(scene_, p, up, eye_m_, scene_.top_glare, scene_.top_glare_spread_rad);
  }
  const int j = static_cast<int>(fu), i = static_cast<int>(fv);
  const double a = fu - j, b = fv - i;
  const float* r0 = top_radiance_.ptr<float>(i);
  const float* r1 = top_radiance_.ptr<float>(i + 1);
  return (1 - b) * ((1 - a) * r0[j] + a * r0[j + 1]) + b * ((1 - a) * r1[j] + a * r1[j + 1]);
}

RobotPlacement RobotAppearance::Place(const core::Pose2& pose) const {
  RobotPlacement at;
  at.cos_theta = std::cos(pose.theta_rad);
  at.sin_theta = std::sin(pose.theta_rad);
  at.box_x_m = pose.x_m - look_.axle_offset_x_m * at.cos_theta;
  at.box_y_m = pose.y_m - look_.axle_offset_x_m * at.sin_theta;
  const double lx = look_.led_offset_x_m, ly = look_.led_offset_y_m;
  at.led_m = {pose.x_m + at.cos_theta * lx - at.sin_theta * ly, pose.y_m + at.sin_theta * lx + at.cos_theta * ly,
              look_.led_height_m};
  if (look_.HasSecondLed()) {
    const double sx = look_.second_led_offset_m[0], sy = look_.second_led_offset_m[1];
    at.has_second_led = true;
    at.second_led_m = {pose.x_m + at.cos_theta * sx - at.sin_theta * sy,
                       pose.y_m + at.sin_theta * sx + at.cos_theta * sy, look_.led_height_m};
  }
  const double ox = eye_m_[0] - at.box_x_m, oy = eye_m_[1] - at.box_y_m;
  at.eye_in_box_m[0] = at.cos_theta * ox + at.sin_theta * oy;
  at.eye_in_box_m[1] = -at.sin_theta * ox + at.cos_theta * oy;
  at.eye_in_box_m[2] = eye_m_[2];
  return at;
}

void RobotAppearance::Corners(const RobotPlacement& at, cv::Vec3d corners[8]) const {
  int k = 0;
  for (const double z : {0.0, height_m_})
    for (const double a : {-half_length_m_, half_length_m_})
      for (const double b : {-half_width_m_, half_width_m_}) {
        corners[k++] = {at.box_x_m + at.cos_theta * a - at.sin_theta * b,
                        at.box_y_m + at.sin_theta * a + at.cos_theta * b, z};
      }
}

// Slab test in the box frame (x forward, y left, z up, centred on the box footprint).
bool RobotAppearance::ShadeBody(const cv::Vec3d& dir, const RobotPlacement& at, float& radiance) const {
  const double* o = at.eye_in_box_m;
  const double d[3] = {at.cos_theta * dir[0] + at.sin_theta * dir[1], -at.sin_theta * dir[0] + at.cos_theta * dir[1],
                       dir[2]};
  const double lo[3] = {-half_length_m_, -half_width_m_, 0.0}, hi[3] = {half_length_m_, half_width_m_, height_m_};
  double t_in = 0.0, t_out = 1e30;
  int axis = -1;
  double sign = 0.0;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    const double inverse = 1.0 / d[a];
    double t0 = (lo[a] - o[a]) * inverse, t1 = (hi[a] - o[a]) * inverse;
    double s = -1.0;
    if (t0 > t1) {
      std::swap(t0, t1);
      s = 1.0;
    }
    if (t0 > t_in) {
      t_in = t0;
      axis = a;
      sign = s;
    }
    t_out = std::min(t_out, t1);
    if (t_in > t_out) return false;
  }
  if (axis < 0) return false;
  const cv::Vec3d p = eye_m_ + t_in * dir;
  if (axis == 2) {  // the top: diffuse plus the glossy reflection of the lamps, which moves with the robot
    radiance = static_cast<float>(TopRadiance(p[0], p[1]));
    return true;
  }
  // A side face: its normal in the floor frame.
  const double nx = axis == 0 ? sign : 0.0, ny = axis == 1 ? sign : 0.0;
  const cv::Vec3d n(at.cos_theta * nx - at.sin_theta * ny, at.sin_theta * nx + at.cos_theta * ny, 0.0);
  radiance = static_cast<float>(scene_.side_albedo * Irradiance(scene_, p, n));
  return true;
}

RobotAppearance::RayCover RobotAppearance::Classify(const cv::Vec3d& dir, const RobotPlacement& at, double margin_m,
                                                    float& radiance) const {
  if (dir[2] >= -1e-9 || eye_m_[2] <= height_m_) return RayCover::kEdge;
  // Where the ray crosses the top plane (P) and the floor (Q), in the box frame.
  const auto in_box = [&at](double x, double y, double out[2]) {
    const double dx = x - at.box_x_m, dy = y - at.box_y_m;
    out[0] = at.cos_theta * dx + at.sin_theta * dy;
    out[1] = -at.sin_theta * dx + at.cos_theta * dy;
  };
  const double t_top = (height_m_ - eye_m_[2]) / dir[2], t_floor = -eye_m_[2] / dir[2];
  const double px = eye_m_[0] + t_top * dir[0], py = eye_m_[1] + t_top * dir[1];
  double p[2], q[2];
  in_box(px, py, p);
  in_box(eye_m_[0] + t_floor * dir[0], eye_m_[1] + t_floor * dir[1], q);
  if (std::abs(p[0]) <= half_length_m_ - margin_m && std::abs(p[1]) <= half_width_m_ - margin_m) {
    radiance = static_cast<float>(TopRadiance(px, py));
    return RayCover::kTop;
  }
  // The box is the prism over its footprint: the ray meets it iff the segment PQ meets the
  // footprint (Liang-Barsky clipping against the footprint grown by the margin).
  const double lo[2] = {-half_length_m_ - margin_m, -half_width_m_ - margin_m};
  const double hi[2] = {half_length_m_ + margin_m, half_width_m_ + margin_m};
  double t0 = 0.0, t1 = 1.0;
  for (int a = 0; a < 2; ++a) {
    const double d = q[a] - p[a];
    if (std::abs(d) < 1e-15) {
      if (p[a] < lo[a] || p[a] > hi[a]) return RayCover::kMiss;
      continue;
    }
    double ta = (lo[a] - p[a]) / d, tb = (hi[a] - p[a]) / d;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return RayCover::kMiss;
  }
  return RayCover::kEdge;
}

double RobotAppearance::LedExtraRadiance(const cv::Vec3d& led_m) const {
  const cv::Vec3d view = eye_m_ - led_m;
  const double cos_view = view[2] / cv::norm(view);
  if (cos_view <= 0.0) return 0.0;
  const double led = scene_.led_radiance * std::pow(cos_view, beam_exponent_ - 1.0);
  return led - TopRadiance(led_m[0], led_m[1]);
}

}  // namespace navcal::sim
