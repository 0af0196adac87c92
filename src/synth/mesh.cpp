#include "synth/mesh.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace vitruvian::synth {

namespace {
constexpr float kPi = 3.14159265358979f;
}

void Mesh::append(const Mesh& o) {
  const auto base = static_cast<unsigned>(positions.size());
  positions.insert(positions.end(), o.positions.begin(), o.positions.end());
  normals.insert(normals.end(), o.normals.begin(), o.normals.end());
  uvs.insert(uvs.end(), o.uvs.begin(), o.uvs.end());
  for (unsigned i : o.indices) indices.push_back(base + i);
}

void orthonormal_basis(const Eigen::Vector3f& d, Eigen::Vector3f& u, Eigen::Vector3f& v) {
  const Eigen::Vector3f n = d.normalized();
  const Eigen::Vector3f helper =
      std::abs(n.x()) < 0.9f ? Eigen::Vector3f::UnitX() : Eigen::Vector3f::UnitY();
  u = (helper - helper.dot(n) * n).normalized();
  v = n.cross(u);
}

static void grid_indices(Mesh& m, unsigned base, int rows, int cols) {
  // (rows + 1) x (cols + 1) vertices, row-major.
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const unsigned a = base + static_cast<unsigned>(r * (cols + 1) + c), b = a + 1;
      const unsigned d = a + static_cast<unsigned>(cols + 1), e = d + 1;
      m.indices.insert(m.indices.end(), {a, d, b, b, d, e});
    }
}

Mesh ellipsoid(const Eigen::Vector3f& center, const Eigen::Matrix3f& axes,
               const Eigen::Vector3f& radii, int slices, int stacks, float polar_from,
               float polar_to) {
  Mesh m;
  for (int i = 0; i <= stacks; ++i) {
    const float th = polar_from + (polar_to - polar_from) * i / stacks;
    for (int j = 0; j <= slices; ++j) {
      const float ph = 2 * kPi * j / slices;
      const Eigen::Vector3f s(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph),
                              std::cos(th));
      m.positions.push_back(center + axes * s.cwiseProduct(radii));
      m.normals.push_back((axes * s.cwiseQuotient(radii)).normalized());
      m.uvs.emplace_back(static_cast<float>(j) / slices, static_cast<float>(i) / stacks);
    }
  }
  grid_indices(m, 0, stacks, slices);
  return m;
}

Mesh loft(const std::vector<Eigen::Vector3f>& centers, const std::vector<Eigen::Vector3f>& u,
          const std::vector<Eigen::Vector3f>& v, const std::vector<float>& a,
          const std::vector<float>& b, int slices) {
  Mesh m;
  const int rings = static_cast<int>(centers.size());
  float along = 0.0f;
  for (int k = 0; k < rings; ++k) {
    if (k > 0)
      along +=
          (centers[static_cast<std::size_t>(k)] - centers[static_cast<std::size_t>(k - 1)]).norm();
    const Eigen::Vector3f axis = (centers[static_cast<std::size_t>(std::min(k + 1, rings - 1))] -
                                  centers[static_cast<std::size_t>(std::max(k - 1, 0))])
                                     .normalized();
    for (int j = 0; j <= slices; ++j) {
      const float ph = 2 * kPi * j / slices;
      const auto kk = static_cast<std::size_t>(k);
      const Eigen::Vector3f p =
          centers[kk] + a[kk] * std::cos(ph) * u[kk] + b[kk] * std::sin(ph) * v[kk];
      Eigen::Vector3f n = (std::cos(ph) / a[kk]) * u[kk] + (std::sin(ph) / b[kk]) * v[kk];
      n = (n - n.dot(axis) * axis).normalized();
      m.positions.push_back(p);
      m.normals.push_back(n);
      m.uvs.emplace_back(static_cast<float>(j) / slices, along / 300.0f);
    }
  }
  grid_indices(m, 0, rings - 1, slices);
  return m;
}

Mesh capsule(const Eigen::Vector3f& p0, const Eigen::Vector3f& p1, float r0, float r1, int slices) {
  Eigen::Vector3f u, v;
  const Eigen::Vector3f d = p1 - p0;
  orthonormal_basis(d, u, v);
  Mesh m = loft({p0, p1}, {u, u}, {v, v}, {r0, r1}, {r0, r1}, slices);
  Eigen::Matrix3f axes;
  axes << u, v, d.normalized();
  m.append(ellipsoid(p0, axes, Eigen::Vector3f::Constant(r0), slices, 10));
  m.append(ellipsoid(p1, axes, Eigen::Vector3f::Constant(r1), slices, 10));
  return m;
}

Mesh quad(const Eigen::Vector3f& corner, const Eigen::Vector3f& ex, const Eigen::Vector3f& ey,
          int subdiv) {
  Mesh m;
  const Eigen::Vector3f n = ex.cross(ey).normalized();
  for (int i = 0; i <= subdiv; ++i)
    for (int j = 0; j <= subdiv; ++j) {
      const float s = static_cast<float>(j) / subdiv, t = static_cast<float>(i) / subdiv;
      m.positions.push_back(corner + s * ex + t * ey);
      m.normals.push_back(n);
      m.uvs.emplace_back(s, t);
    }
  grid_indices(m, 0, subdiv, subdiv);
  return m;
}

Mesh box(const Eigen::Vector3f& c, const Eigen::Matrix3f& axes, const Eigen::Vector3f& h,
         float uv_scale) {
  Mesh m;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {-1, 1}) {
      const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
      Eigen::Vector3f e1 = axes.col(a1) * (2 * h[a1]), e2 = axes.col(a2) * (2 * h[a2]);
      if (sign < 0) std::swap(e1, e2);  // keep the outward winding
      const Eigen::Vector3f corner = c + sign * h[axis] * axes.col(axis) - 0.5f * e1 - 0.5f * e2;
      Mesh f = quad(corner, e1, e2, 1);
      for (auto& uv : f.uvs) uv *= uv_scale;
      m.append(f);
    }
  return m;
}

}  // namespace vitruvian::synth
