#include "body/projection.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace vitruvian::body {

Eigen::Vector2d LimbPolygon::point(double a, double b) const {
  return (1 - a) * (1 - b) * corners[0] + a * (1 - b) * corners[1] + (1 - a) * b * corners[2] +
         a * b * corners[3];
}

double LimbPolygon::axis_length() const { return (point(0.5, 1.0) - point(0.5, 0.0)).norm(); }

namespace {

/// A limb's cross-section axes in its own frame.
std::pair<Eigen::Vector3d, Eigen::Vector3d> local_cross_section(const LimbShape& shape) {
  const Eigen::Vector3d axis = shape.axis;
  // Major axis: the limb frame's x, orthogonalised against the limb axis.
  Eigen::Vector3d u = Eigen::Vector3d::UnitX() - axis.dot(Eigen::Vector3d::UnitX()) * axis;
  if (u.norm() < 1e-6) u = Eigen::Vector3d::UnitZ() - axis.dot(Eigen::Vector3d::UnitZ()) * axis;
  u.normalize();
  return {u, axis.cross(u)};
}

}  // namespace

std::pair<Eigen::Vector3d, Eigen::Vector3d> cross_section_axes(const BodyModel& model,
                                                               const PosedBody& posed, LimbId id) {
  const auto [u, v] = local_cross_section(model.limb(id).shape);
  const Eigen::Matrix3d r = posed.frame(id).linear();
  return {r * u, r * v};
}

CrossSections cross_sections(const BodyModel& model) {
  CrossSections out;
  for (int i = 0; i < kLimbCount; ++i)
    out[static_cast<std::size_t>(i)] =
        local_cross_section(model.limb(static_cast<LimbId>(i)).shape);
  return out;
}

std::array<LimbPolygon, kLimbCount> project_limbs(const BodyModel& model, const PosedBody& posed,
                                                  const Camera& camera) {
  return project_limbs(model, posed, camera, cross_sections(model));
}

std::array<LimbPolygon, kLimbCount> project_limbs(const BodyModel& model, const PosedBody& posed,
                                                  const Camera& camera,
                                                  const CrossSections& sections) {
  std::array<LimbPolygon, kLimbCount> out;
  const Eigen::Vector3d eye = camera.center();
  for (int i = 0; i < kLimbCount; ++i) {
    const auto id = static_cast<LimbId>(i);
    const LimbShape& s = model.limb(id).shape;
    const auto [c0, c1] = limb_axis(model, posed, id);
    const Eigen::Matrix3d r = posed.frame(id).linear();
    const Eigen::Vector3d u = r * sections[static_cast<std::size_t>(i)].first,
                          v = r * sections[static_cast<std::size_t>(i)].second;
    const Eigen::Vector3d d = (c1 - c0).normalized();
    LimbPolygon& poly = out[static_cast<std::size_t>(i)];
    poly.limb = id;
    auto cap = [&](const Eigen::Vector3d& c, double major, double minor, Eigen::Vector2d& left,
                   Eigen::Vector2d& right) {
      Eigen::Vector3d p = d.cross(c - eye);
      if (p.norm() < 1e-9) p = u;  // looking straight down the axis
      p.normalize();
      // Support function of the ellipse (major along u, minor along v) in direction p.
      const double a = major * u.dot(p), b = minor * v.dot(p);
      const double half = std::sqrt(a * a + b * b);  // millimetres: no overflow to guard
      left = camera.project(c - half * p);
      right = camera.project(c + half * p);
      return (right - left).norm();
    };
    poly.width_start = cap(c0, s.major_start, s.minor_start, poly.corners[0], poly.corners[1]);
    poly.width_end = cap(c1, s.major_end, s.minor_end, poly.corners[2], poly.corners[3]);
    poly.depth = camera.to_camera(0.5 * (c0 + c1)).z();
    poly.in_front = camera.to_camera(c0).z() > 0 && camera.to_camera(c1).z() > 0;
  }
  return out;
}

std::vector<int> depth_order(const std::array<LimbPolygon, kLimbCount>& polygons) {
  std::vector<int> order(kLimbCount);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return polygons[static_cast<std::size_t>(a)].depth >
           polygons[static_cast<std::size_t>(b)].depth;
  });
  return order;
}

}  // namespace vitruvian::body
