// Triangle meshes of the synthetic scenes: the rendered figure is built from
// smooth shapes of its own (lofted torso, capsules, ellipsoids), not from the
// tracker's cone model, so a benchmark on these images measures something.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

namespace vitruvian::synth {

struct Material {
  Eigen::Vector3f color{0.8f, 0.8f, 0.8f};  ///< RGB in [0, 1], multiplies the texture
  cv::Mat texture;                          ///< optional BGR image
  float shininess = 8.0f;
  float specular = 0.05f;
};

struct Mesh {
  std::vector<Eigen::Vector3f> positions;  ///< world coordinates, mm
  std::vector<Eigen::Vector3f> normals;
  std::vector<Eigen::Vector2f> uvs;
  std::vector<unsigned> indices;  ///< triangles
  int material = 0;               ///< index into the scene's materials

  void append(const Mesh& other);
  std::size_t triangles() const { return indices.size() / 3; }
};

/// Ellipsoid with semi-axes along the columns of `axes` (unit vectors).
/// polar_from/polar_to (radians from the +axes.col(2) pole) cut a cap.
Mesh ellipsoid(const Eigen::Vector3f& center, const Eigen::Matrix3f& axes,
               const Eigen::Vector3f& radii, int slices = 24, int stacks = 16,
               float polar_from = 0.0f, float polar_to = 3.14159265f);

/// A lofted tube through rings: ring k centred at centers[k], spanned by the
/// unit vectors u[k], v[k] with semi-axes a[k], b[k]. Open ends.
Mesh loft(const std::vector<Eigen::Vector3f>& centers, const std::vector<Eigen::Vector3f>& u,
          const std::vector<Eigen::Vector3f>& v, const std::vector<float>& a,
          const std::vector<float>& b, int slices = 28);

/// A tapered round tube from p0 (radius r0) to p1 (radius r1) with spherical
/// caps: limbs whose joints blend into their neighbours.
Mesh capsule(const Eigen::Vector3f& p0, const Eigen::Vector3f& p1, float r0, float r1,
             int slices = 20);

/// Axis-aligned box (in the frame given by `axes`) with per-face texture coordinates.
Mesh box(const Eigen::Vector3f& center, const Eigen::Matrix3f& axes, const Eigen::Vector3f& half,
         float uv_scale = 1.0f);

/// A rectangle spanned by edges ex, ey from `corner`; its normal is ex x ey.
Mesh quad(const Eigen::Vector3f& corner, const Eigen::Vector3f& ex, const Eigen::Vector3f& ey,
          int subdiv = 1);

/// Two unit vectors orthogonal to `d` (and to each other).
void orthonormal_basis(const Eigen::Vector3f& d, Eigen::Vector3f& u, Eigen::Vector3f& v);

}  // namespace vitruvian::synth
