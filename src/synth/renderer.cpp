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

}  // namespace

RenderedFrame Renderer::render(const std::vector<Mesh>& meshes,
                               const std::vector<Material>& materials, const body::Camera& camera,
                               const Lighting& light, const cv::Scalar& clear) {
  Impl& im = *impl_;
  if (!OSMesaMakeCurrent(im.context, im.buffer.data(), GL_UNSIGNED_BYTE, im.w, im.h))
    throw Error("OSMesa: cannot make the context current");
  OSMesaPixelStore(OSMESA_Y_UP, 0);
  const double near_mm = 50.0, far_mm = 50000.0;
  glViewport(0, 0, im.w, im.h);
  glClearColor(static_cast<float>(clear[2] / 255), static_cast<float>(clear[1] / 255),
               static_cast<float>(clear[0] / 255), 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glShadeModel(GL_SMOOTH);
  glEnable(GL_NORMALIZE);

  Eigen::Matrix3d kk = camera.intrinsics;
  kk.row(0) *= supersample_;
  kk.row(1) *= supersample_;
  kk(0, 2) = supersample_ * (camera.intrinsics(0, 2) + 0.5) - 0.5;
  kk(1, 2) = supersample_ * (camera.intrinsics(1, 2) + 0.5) - 0.5;
  kk(2, 2) = 1.0;
  load_projection(kk, im.w, im.h, near_mm, far_mm);

  // Modelview: world -> OpenCV camera -> OpenGL eye (y and z flipped).
  glMatrixMode(GL_MODELVIEW);
  const double flip[16] = {1, 0, 0, 0, 0, -1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1};
  glLoadMatrixd(flip);
  // The light is given in camera coordinates: set it under the flip only.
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
  double rt[16] = {0};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) rt[c * 4 + r] = camera.rotation(r, c);
    rt[12 + r] = camera.translation[r];
  }
  rt[15] = 1;
  glMultMatrixd(rt);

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
    const bool textured = !mat.texture.empty() && m.uvs.size() == m.positions.size();
    if (textured) {
      auto it = textures.find(m.material);
      if (it == textures.end()) {
        GLuint id = 0;
        glGenTextures(1, &id);
        glBindTexture(GL_TEXTURE_2D, id);
        // Texture coordinate t = 0 is the image's first row (the meshes'
        // uv follow image conventions, so no flip).
        cv::Mat tex = mat.texture.isContinuous() ? mat.texture : mat.texture.clone();
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB, tex.cols, tex.rows, 0, GL_BGR, GL_UNSIGNED_BYTE,
                     tex.data);
        it = textures.emplace(m.material, id).first;
      }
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

  // Colour: RGBA rows from the top; depth: window depth -> camera z.
  cv::Mat rgba(im.h, im.w, CV_8UC4, im.buffer.data());
  cv::Mat bgr;
  cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
  std::vector<float> d(static_cast<std::size_t>(im.w) * static_cast<std::size_t>(im.h));
  glReadPixels(0, 0, im.w, im.h, GL_DEPTH_COMPONENT, GL_FLOAT, d.data());
  cv::Mat depth(im.h, im.w, CV_32F);
  // glReadPixels honours the Y_UP setting of the colour buffer only, so read rows bottom-up.
  for (int y = 0; y < im.h; ++y) {
    const float* src =
        d.data() + static_cast<std::size_t>(im.h - 1 - y) * static_cast<std::size_t>(im.w);
    float* dst = depth.ptr<float>(y);
    for (int x = 0; x < im.w; ++x) {
      const double zn = 2.0 * src[x] - 1.0;
      dst[x] = src[x] >= 1.0f ? std::numeric_limits<float>::infinity()
                              : static_cast<float>(2.0 * far_mm * near_mm /
                                                   ((far_mm + near_mm) - zn * (far_mm - near_mm)));
    }
  }
  RenderedFrame out;
  if (supersample_ == 1) {
    out.color = bgr;
    out.depth = depth;
  } else {
    cv::resize(bgr, out.color, cv::Size(width_, height_), 0, 0, cv::INTER_AREA);
    // Depth: the nearest sample of each block (a marker on the figure's edge stays on it).
    out.depth.create(height_, width_, CV_32F);
    for (int y = 0; y < height_; ++y)
      for (int x = 0; x < width_; ++x) {
        float best = std::numeric_limits<float>::infinity();
        for (int dy = 0; dy < supersample_; ++dy)
          for (int dx = 0; dx < supersample_; ++dx)
            best = std::min(best, depth.at<float>(y * supersample_ + dy, x * supersample_ + dx));
        out.depth.at<float>(y, x) = best;
      }
  }
  return out;
}

}  // namespace vitruvian::synth
