#include "synth/renderer.hpp"

#include <GL/gl.h>
#include <GL/osmesa.h>

#include <cmath>
#include <limits>
#include <map>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "core/error.hpp"

#ifndef GL_BGR
#define GL_BGR 0x80E0
#endif

namespace vitruvian::synth {

struct Renderer::Impl {
  OSMesaContext context = nullptr;
  std::vector<unsigned char> buffer;  // RGBA
  int w = 0, h = 0;
};

Renderer::Renderer(int width, int height, int supersample)
    : impl_(std::make_unique<Impl>()), width_(width), height_(height), supersample_(supersample) {
  require(width > 0 && height > 0, "size", "must be positive");
  require(supersample >= 1 && supersample <= 4, "supersample", "must lie in [1, 4]");
  impl_->w = width * supersample;
  impl_->h = height * supersample;
  impl_->context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (!impl_->context) throw Error("OSMesa: cannot create an off-screen OpenGL context");
  impl_->buffer.resize(static_cast<std::size_t>(impl_->w) * static_cast<std::size_t>(impl_->h) * 4);
}

Renderer::~Renderer() {
  if (impl_ && impl_->context) OSMesaDestroyContext(impl_->context);
}

namespace {

/// OpenGL projection from OpenCV intrinsics (pixel centres at integers, image
/// rows downwards; the buffer's first row is the image's top).
void load_projection(const Eigen::Matrix3d& k, int w, int h, double n, double f) {
  const double fx = k(0, 0), fy = k(1, 1), cx = k(0, 2), cy = k(1, 2), s = k(0, 1);
  // Column-major 4x4.
  double p[16] = {0};
  p[0] = 2 * fx / w;
  p[4] = -2 * s / w;  // skew: x depends on y_gl = -y
  p[8] = 1 - 2 * (cx + 0.5) / w;
  p[5] = 2 * fy / h;
  p[9] = 2 * (cy + 0.5) / h - 1;
  p[10] = -(f + n) / (f - n);
  p[14] = -2 * f * n / (f - n);
  p[11] = -1;
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixd(p);
}


// The depth range drawn (mm in front of the camera): from a hand almost at the
// lens to a backdrop far beyond any scene (the 24-bit z-buffer's step is then
// some 0.03 mm at 5 m).
constexpr double kNearMm = 50.0, kFarMm = 50000.0;

/// Clears the buffer and sets the fixed state (depth test, smooth shading).
void begin_frame(int w, int h, const cv::Scalar& clear) {
  OSMesaPixelStore(OSMESA_Y_UP, 0);
  glViewport(0, 0, w, h);
  glClearColor(static_cast<float>(clear[2] / 255), static_cast<float>(clear[1] / 255),
               static_cast<float>(clear[0] / 255), 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glShadeModel(GL_SMOOTH);
  glEnable(GL_NORMALIZE);
}

/// The camera's intrinsics at the supersampled size.
Eigen::Matrix3d supersampled(const Eigen::Matrix3d& k, int s) {
  Eigen::Matrix3d kk = k;
  kk.row(0) *= s;
  kk.row(1) *= s;
  kk(0, 2) = s * (k(0, 2) + 0.5) - 0.5;
  kk(1, 2) = s * (k(1, 2) + 0.5) - 0.5;
  kk(2, 2) = 1.0;
  return kk;
}

/// The light, given in camera coordinates: set under the y/z flip only.
void set_light(const Lighting& light) {
  glEnable(GL_LIGHTING);
  glEnable(GL_LIGHT0);
  const Eigen::Vector3f to_light = -light.direction.normalized();
  const float pos[4] = {to_light.x(), to_light.y(), to_light.z(), 0.0f};
  const float dif[4] = {light.diffuse * light.tint.x(), light.diffuse * light.tint.y(),
                        light.diffuse * light.tint.z(), 1};
  const float amb[4] = {light.ambient * light.tint.x(), light.ambient * light.tint.y(),
                        light.ambient * light.tint.z(), 1};
  const float spec[4] = {1, 1, 1, 1};
  const float zero[4] = {0, 0, 0, 1};
  glLightfv(GL_LIGHT0, GL_POSITION, pos);
  glLightfv(GL_LIGHT0, GL_DIFFUSE, dif);
  glLightfv(GL_LIGHT0, GL_SPECULAR, spec);
  glLightfv(GL_LIGHT0, GL_AMBIENT, zero);
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, amb);
}

/// Modelview: world -> OpenCV camera -> OpenGL eye (y and z flipped); the
/// light is set in between.
void set_view(const body::Camera& camera, const Lighting& light) {
  glMatrixMode(GL_MODELVIEW);
  const double flip[16] = {1, 0, 0, 0, 0, -1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1};
  glLoadMatrixd(flip);
  set_light(light);
  double rt[16] = {0};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) rt[c * 4 + r] = camera.rotation(r, c);
    rt[12 + r] = camera.translation[r];
  }
  rt[15] = 1;
  glMultMatrixd(rt);
}

/// An OpenGL texture of the material's image. Texture coordinate t = 0 is
/// the image's first row (the meshes' uv follow image conventions, so no flip).
GLuint upload_texture(const cv::Mat& texture) {
  GLuint id = 0;
  glGenTextures(1, &id);
  glBindTexture(GL_TEXTURE_2D, id);
  cv::Mat tex = texture.isContinuous() ? texture : texture.clone();
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB, tex.cols, tex.rows, 0, GL_BGR, GL_UNSIGNED_BYTE,
               tex.data);
  return id;
}

/// Draws the meshes with their materials (each texture uploaded once).
void draw_meshes(const std::vector<Mesh>& meshes, const std::vector<Material>& materials) {
  std::map<int, GLuint> textures;
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_NORMAL_ARRAY);
  for (const Mesh& m : meshes) {
    if (m.indices.empty()) continue;
    const Material& mat = materials.at(static_cast<std::size_t>(m.material));
    const float color[4] = {mat.color.x(), mat.color.y(), mat.color.z(), 1};
    const float specular[4] = {mat.specular, mat.specular, mat.specular, 1};
    glMaterialfv(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE, color);
    glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, specular);
    glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, mat.shininess);
    if (!mat.texture.empty() && m.uvs.size() == m.positions.size()) {
      auto it = textures.find(m.material);
      if (it == textures.end()) it = textures.emplace(m.material, upload_texture(mat.texture)).first;
      glEnable(GL_TEXTURE_2D);
      glBindTexture(GL_TEXTURE_2D, it->second);
      glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
      glEnableClientState(GL_TEXTURE_COORD_ARRAY);
      glTexCoordPointer(2, GL_FLOAT, 0, m.uvs.data());
    } else {
      glDisable(GL_TEXTURE_2D);
      glDisableClientState(GL_TEXTURE_COORD_ARRAY);
    }
    glVertexPointer(3, GL_FLOAT, 0, m.positions.data());
    glNormalPointer(GL_FLOAT, 0, m.normals.data());
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(m.indices.size()), GL_UNSIGNED_INT,
                   m.indices.data());
  }
  glFinish();
  for (auto& [k, id] : textures) glDeleteTextures(1, &id);
  glDisable(GL_TEXTURE_2D);
  glDisableClientState(GL_TEXTURE_COORD_ARRAY);
}

/// The z-buffer as camera z (mm; +inf where nothing was drawn), rows from the top.
cv::Mat read_depth(int w, int h) {
  std::vector<float> d(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  glReadPixels(0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, d.data());
  cv::Mat depth(h, w, CV_32F);
  // glReadPixels honours the Y_UP setting of the colour buffer only, so read rows bottom-up.
  for (int y = 0; y < h; ++y) {
    const float* src = d.data() + static_cast<std::size_t>(h - 1 - y) * static_cast<std::size_t>(w);
    float* dst = depth.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const double zn = 2.0 * src[x] - 1.0;
      dst[x] = src[x] >= 1.0f ? std::numeric_limits<float>::infinity()
                              : static_cast<float>(2.0 * kFarMm * kNearMm /
                                                   ((kFarMm + kNearMm) - zn * (kFarMm - kNearMm)));
    }
  }
  return depth;
}

/// The depth at the output size: the nearest sample of each s x s block (a
/// marker on the figure's edge stays on it).
cv::Mat nearest_of_blocks(const cv::Mat& depth, int width, int height, int s) {
  cv::Mat out(height, width, CV_32F);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      float best = std::numeric_limits<float>::infinity();
      for (int dy = 0; dy < s; ++dy)
        for (int dx = 0; dx < s; ++dx) best = std::min(best, depth.at<float>(y * s + dy, x * s + dx));
      out.at<float>(y, x) = best;
    }
  return out;
}

}  // namespace

RenderedFrame Renderer::render(const std::vector<Mesh>& meshes,
                               const std::vector<Material>& materials, const body::Camera& camera,
                               const Lighting& light, const cv::Scalar& clear) {
  Impl& im = *impl_;
  if (!OSMesaMakeCurrent(im.context, im.buffer.data(), GL_UNSIGNED_BYTE, im.w, im.h))
    throw Error("OSMesa: cannot make the context current");
  begin_frame(im.w, im.h, clear);
  load_projection(supersampled(camera.intrinsics, supersample_), im.w, im.h, kNearMm, kFarMm);
  set_view(camera, light);
  draw_meshes(meshes, materials);
  // Colour: RGBA rows from the top.
  cv::Mat rgba(im.h, im.w, CV_8UC4, im.buffer.data());
  cv::Mat bgr;
  cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
  const cv::Mat depth = read_depth(im.w, im.h);
  RenderedFrame out;
  if (supersample_ == 1) {
    out.color = bgr;
    out.depth = depth;
  } else {
    cv::resize(bgr, out.color, cv::Size(width_, height_), 0, 0, cv::INTER_AREA);
    out.depth = nearest_of_blocks(depth, width_, height_, supersample_);
  }
  return out;
}

}  // namespace vitruvian::synth
