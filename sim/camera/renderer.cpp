// The only file that includes OSMesa (and GL) headers: swapping OSMesa for EGL touches nothing else.
#define GL_GLEXT_PROTOTYPES 1
#include "sim/camera/renderer.hpp"

#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <cstdio>
#include <mutex>
#include <stdexcept>

namespace navcal::sim {
namespace {

class OsMesaContext final : public GlContext {
 public:
  OsMesaContext() {
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           0,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           3,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           3,
                           0};
    context_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (context_ == nullptr) {
      throw std::runtime_error(
          "cannot create an OpenGL 3.3 core context with OSMesa (is libosmesa6 installed and is libGL not "
          "linked as well?)");
    }
    MakeCurrent();
    OSMesaPixelStore(OSMESA_Y_UP, 0);
    const auto* name = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    renderer_ = name != nullptr ? name : "unknown";
  }
  ~OsMesaContext() override { OSMesaDestroyContext(context_); }
  OsMesaContext(const OsMesaContext&) = delete;
  OsMesaContext& operator=(const OsMesaContext&) = delete;

  void MakeCurrent() override {
    // The default buffer is a token 1x1 target: every draw goes into a framebuffer object,
    // exactly as it would with EGL surfaceless.
    if (!OSMesaMakeCurrent(context_, buffer_, GL_UNSIGNED_BYTE, 1, 1)) {
      throw std::runtime_error("OSMesaMakeCurrent failed");
    }
  }
  const std::string& RendererName() const override { return renderer_; }

 private:
  OSMesaContext context_ = nullptr;
  unsigned char buffer_[16] = {};
  std::string renderer_;
};

void CheckGl(const char* what) {
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR) {
    char msg[128];
    std::snprintf(msg, sizeof msg, "OpenGL error 0x%x during %s", static_cast<unsigned>(e), what);
    throw std::runtime_error(msg);
  }
}

GLuint Compile(GLenum type, const char* source) {
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("shader compilation failed: ") + log);
  }
  return shader;
}

// Floor vertices are floor-frame metres (z = 0). The clip position implements the OpenCV
// pinhole exactly: u = fx x/z + cx, and the NDC of pixel centre u is (2u + 1) / W - 1; the same
// for v, so that glReadPixels' first row is image row 0 (no flip, no half-pixel shift).
constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec2 floor_xy;
uniform mat3 camera_from_floor;
uniform vec3 centre;
uniform vec4 intrinsics;  // fx, fy, cx, cy
uniform vec2 size;        // W, H
uniform vec2 depth;       // near, far
out vec2 v_floor;
void main() {
  vec3 p = camera_from_floor * (vec3(floor_xy, 0.0) - centre);
  float z = p.z;
  float xu = intrinsics.x * p.x + intrinsics.z * z;  // u * z
  float yv = intrinsics.y * p.y + intrinsics.w * z;  // v * z
  float n = depth.x, f = depth.y;
  gl_Position = vec4((2.0 * xu + z) / size.x - z, (2.0 * yv + z) / size.y - z,
                     z * (f + n) / (f - n) - 2.0 * f * n / (f - n), z);
  v_floor = floor_xy;
}
)";

// Diffuse radiance from the texture plus a Gaussian lobe around each lamp's mirror direction.
// The angle between the reflected view ray R and the lamp direction D is 2 asin(|R - D| / 2),
// accurate in single precision for small angles (acos is not).
constexpr const char* kFragmentShader = R"(#version 330 core
in vec2 v_floor;
uniform sampler2D diffuse;
uniform vec4 extent;  // x0, y0, 1 / width_m, 1 / height_m
uniform vec3 centre;
uniform int lamp_count;
uniform vec4 lamp_position[16];  // xyz metres
uniform vec4 lamp_glare[16];     // peak, spread
out vec4 color;
void main() {
  vec2 uv = (v_floor - extent.xy) * extent.zw;
  float radiance = texture(diffuse, uv).r;
  vec3 p = vec3(v_floor, 0.0);
  vec3 v = normalize(centre - p);
  vec3 r = vec3(-v.x, -v.y, v.z);
  for (int i = 0; i < lamp_count; ++i) {
    vec3 d = normalize(lamp_position[i].xyz - p);
    float a = 2.0 * asin(min(1.0, 0.5 * length(r - d)));
    float s = a / lamp_glare[i].y;
    radiance += lamp_glare[i].x * exp(-0.5 * s * s);
  }
  color = vec4(radiance, 0.0, 0.0, 1.0);
}
)";

}  // namespace

std::unique_ptr<GlContext> CreateOffscreenContext() {
  auto context = std::make_unique<OsMesaContext>();
  static std::once_flag printed;
  std::call_once(printed, [&] { std::fprintf(stderr, "navcal: GL renderer: %s\n", context->RendererName().c_str()); });
  return context;
}

cv::Mat RenderFloor(GlContext& context, const FloorView& view) {
  if (view.width_px <= 0 || view.height_px <= 0 || view.diffuse_radiance.type() != CV_32FC1 ||
      view.diffuse_radiance.empty() || view.lamps.size() > 16) {
    throw std::runtime_error("RenderFloor: bad view (size, texture type or more than 16 lamps)");
  }
  context.MakeCurrent();
  const int w = view.width_px, h = view.height_px;

  GLuint fbo = 0, color_rb = 0, texture = 0, vao = 0, vbo = 0;
  glGenFramebuffers(1, &fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glGenRenderbuffers(1, &color_rb);
  glBindRenderbuffer(GL_RENDERBUFFER, color_rb);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_R32F, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_rb);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    throw std::runtime_error("RenderFloor: float framebuffer object incomplete");
  }
  glViewport(0, 0, w, h);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glClearColor(0.f, 0.f, 0.f, 0.f);
  glClear(GL_COLOR_BUFFER_BIT);

  const cv::Mat tex = view.diffuse_radiance.isContinuous() ? view.diffuse_radiance : view.diffuse_radiance.clone();
  glGenTextures(1, &texture);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, texture);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R32F, tex.cols, tex.rows, 0, GL_RED, GL_FLOAT, tex.ptr<float>());
  glGenerateMipmap(GL_TEXTURE_2D);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  CheckGl("texture upload");

  const GLuint vs = Compile(GL_VERTEX_SHADER, kVertexShader);
  const GLuint fs = Compile(GL_FRAGMENT_SHADER, kFragmentShader);
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  GLint linked = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &linked);
  if (!linked) throw std::runtime_error("RenderFloor: shader link failed");
  glUseProgram(program);

  const double x0 = view.texture_x0_m, y0 = view.texture_y0_m;
  const double x1 = x0 + tex.cols * view.texel_m, y1 = y0 + tex.rows * view.texel_m;
  const float quad[] = {float(x0), float(y0), float(x1), float(y0), float(x1), float(y1),
                        float(x0), float(y0), float(x1), float(y1), float(x0), float(y1)};
  glGenVertexArrays(1, &vao);
  glBindVertexArray(vao);
  glGenBuffers(1, &vbo);
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  glBufferData(GL_ARRAY_BUFFER, sizeof quad, quad, GL_STATIC_DRAW);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(0);

  // GLSL mat3 is column-major: column j holds row j of floor_from_camera (= camera_from_floor^T
  // columns), so uploading floor_from_camera row-major without transposition gives its transpose.
  float m[9];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[3 * i + j] = static_cast<float>(view.floor_from_camera(i, j));
  glUniformMatrix3fv(glGetUniformLocation(program, "camera_from_floor"), 1, GL_FALSE, m);
  const cv::Vec3d& c = view.centre_in_floor_m;
  glUniform3f(glGetUniformLocation(program, "centre"), float(c[0]), float(c[1]), float(c[2]));
  glUniform4f(glGetUniformLocation(program, "intrinsics"), float(view.fx_px), float(view.fy_px), float(view.cx_px),
              float(view.cy_px));
  glUniform2f(glGetUniformLocation(program, "size"), float(w), float(h));
  glUniform2f(glGetUniformLocation(program, "depth"), 0.05f, 100.0f);
  glUniform1i(glGetUniformLocation(program, "diffuse"), 0);
  glUniform4f(glGetUniformLocation(program, "extent"), float(x0), float(y0), float(1.0 / (x1 - x0)),
              float(1.0 / (y1 - y0)));
  const int lamp_count = static_cast<int>(view.lamps.size());
  glUniform1i(glGetUniformLocation(program, "lamp_count"), lamp_count);
  for (int i = 0; i < lamp_count; ++i) {
    const GlareLamp& lamp = view.lamps[i];
    const std::string idx = "[" + std::to_string(i) + "]";
    glUniform4f(glGetUniformLocation(program, ("lamp_position" + idx).c_str()), float(lamp.position_m[0]),
                float(lamp.position_m[1]), float(lamp.position_m[2]), 0.f);
    glUniform4f(glGetUniformLocation(program, ("lamp_glare" + idx).c_str()), float(lamp.peak), float(lamp.spread_rad),
                0.f, 0.f);
  }
  CheckGl("uniforms");
  glDrawArrays(GL_TRIANGLES, 0, 6);
  glFinish();
  CheckGl("draw");

  cv::Mat out(h, w, CV_32FC1);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, w, h, GL_RED, GL_FLOAT, out.ptr<float>());
  CheckGl("read back");

  glDeleteBuffers(1, &vbo);
  glDeleteVertexArrays(1, &vao);
  glDeleteProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  glDeleteTextures(1, &texture);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glDeleteRenderbuffers(1, &color_rb);
  glDeleteFramebuffers(1, &fbo);
  return out;
}

}  // namespace navcal::sim
