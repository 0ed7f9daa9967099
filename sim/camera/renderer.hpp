#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>

namespace navcal::sim {

/// An off-screen OpenGL 3.3 core context with nothing on screen. The only implementation today
/// is OSMesa (sim/camera/renderer.cpp, the one file that includes its headers); OSMesa is gone from
/// Mesa 25.1, and an EGL surfaceless context with a framebuffer object can implement this
/// interface without touching any caller: rendering always goes into a framebuffer object.
class GlContext {
 public:
  virtual ~GlContext() = default;
  /// Makes the context current on the calling thread.
  virtual void MakeCurrent() = 0;
  /// GL_RENDERER of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
  virtual const std::string& RendererName() const = 0;
};

/// Creates an off-screen context. The first call in a process prints the GL renderer string to
/// stderr once. Throws std::runtime_error with a clear message when no context can be created
/// (no OSMesa, no GL 3.3 core support). Creating one costs milliseconds; the first draw compiles
/// shaders (30-140 ms on llvmpipe): create one context per camera and keep it.
std::unique_ptr<GlContext> CreateOffscreenContext();

/// A specular glare lobe of one ceiling lamp on the glossy floor.
struct GlareLamp {
  cv::Vec3d position_m;      ///< lamp position, floor frame, metres
  double peak = 0.0;         ///< radiance of the mirror image, scene units
  double spread_rad = 0.05;  ///< Gaussian angular width of the lobe, radians
};

/// What the renderer draws: the floor plane z = 0 with a diffuse radiance texture, plus the
/// view-dependent glare of the lamps, through an ideal pinhole in the OpenCV pixel convention.
struct FloorView {
  int width_px = 0;    ///< render size, pixels
  int height_px = 0;   ///< render size, pixels
  double fx_px = 0.0;  ///< pinhole intrinsics of the render (OpenCV convention)
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  cv::Matx33d floor_from_camera;  ///< camera orientation (OpenCV camera axes) in the floor frame
  cv::Vec3d centre_in_floor_m;    ///< optical centre, floor frame, metres
  cv::Mat diffuse_radiance;       ///< CV_32FC1 texture; texel (i, j) centred at x0 + (j + 0.5) t, y0 + (i + 0.5) t
  double texture_x0_m = 0.0;      ///< floor x of the texture's left edge, metres
  double texture_y0_m = 0.0;      ///< floor y of the texture's first row edge, metres
  double texel_m = 0.002;         ///< texel size, metres
  std::vector<GlareLamp> lamps;   ///< at most 16
};

/// Renders the floor into a CV_32FC1 image of scene radiance, pixel (0, 0) the top-left pixel
/// centre (the OpenCV convention). Throws std::runtime_error on a GL error.
cv::Mat RenderFloor(GlContext& context, const FloorView& view);

}  // namespace navcal::sim
