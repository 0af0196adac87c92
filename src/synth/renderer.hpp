// Off-screen OpenGL rendering through Mesa's OSMesa (llvmpipe: on the CPU,
// with no GPU and no display). Smooth-shaded, z-buffered, textured meshes lit
// by a directional and an ambient light, supersampled for anti-aliasing.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "body/camera.hpp"
#include "synth/mesh.hpp"

namespace vitruvian::synth {

struct Lighting {
  Eigen::Vector3f direction{0.3f, 0.6f, 1.0f};  ///< towards which the light travels, camera frame
  float diffuse = 0.75f;
  float ambient = 0.35f;
  Eigen::Vector3f tint{1.0f, 1.0f, 1.0f};
};

struct RenderedFrame {
  cv::Mat color;  ///< CV_8UC3 BGR
  cv::Mat depth;  ///< CV_32F camera z in mm; +inf where nothing was drawn
};

class Renderer {
 public:
  /// supersample: rendered at this factor and averaged down (anti-aliasing).
  Renderer(int width, int height, int supersample = 2);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Draws the meshes seen by the camera (the camera's intrinsics and
  /// extrinsics; distortion is applied afterwards by the caller if wanted).
  RenderedFrame render(const std::vector<Mesh>& meshes, const std::vector<Material>& materials,
                       const body::Camera& camera, const Lighting& light,
                       const cv::Scalar& clear_bgr = cv::Scalar(0, 0, 0));

  int width() const { return width_; }
  int height() const { return height_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int width_, height_, supersample_;
};

}  // namespace vitruvian::synth
