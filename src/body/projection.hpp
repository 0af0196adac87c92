// Projection of the posed model into the image (5.3.1, Fig. 5.4): each limb
// becomes a 2D quadrilateral addressed by polygon-local (a, b) in [0, 1]^2,
// a across the limb (0: one border, 1: the other, 0.5: the axis) and b along
// it (0: start cap, 1: end cap).
#pragma once

#include <array>
#include <vector>

#include "body/camera.hpp"
#include "body/kinematics.hpp"

namespace vitruvian::body {

struct LimbPolygon {
  LimbId limb = LimbId::kTorso;
  /// Image corners: [0] (a=0, b=0), [1] (a=1, b=0), [2] (a=0, b=1), [3] (a=1, b=1).
  std::array<Eigen::Vector2d, 4> corners;
  double depth = 0.0;        ///< camera z of the axis midpoint, mm
  double width_start = 0.0;  ///< image width of the start cap, px
  double width_end = 0.0;    ///< image width of the end cap, px
  bool in_front = true;      ///< both caps in front of the camera

  /// The image point at polygon-local (a, b) (bilinear, Fig. 5.4b).
  Eigen::Vector2d point(double a, double b) const;
  /// Image length of the axis, px.
  double axis_length() const;
};

/// The silhouette quadrilateral of every limb. A cap's half-width is the
/// extent of its ellipse perpendicular to both the limb axis and the viewing
/// ray, so perspective and the elliptic cross-section are respected.
std::array<LimbPolygon, kLimbCount> project_limbs(const BodyModel& model, const PosedBody& posed,
                                                  const Camera& camera);

/// Every limb's cross-section axes (major, minor) in its own frame: constants
/// of a model, which a caller that projects many poses computes once.
using CrossSections = std::array<std::pair<Eigen::Vector3d, Eigen::Vector3d>, kLimbCount>;
CrossSections cross_sections(const BodyModel& model);
/// project_limbs with the model's cross_sections().
std::array<LimbPolygon, kLimbCount> project_limbs(const BodyModel& model, const PosedBody& posed,
                                                  const Camera& camera,
                                                  const CrossSections& sections);

/// Limb indices from the farthest to the nearest (painter's order).
std::vector<int> depth_order(const std::array<LimbPolygon, kLimbCount>& polygons);

/// World-space cross-section axes (major, minor) of a limb for its posed frame.
std::pair<Eigen::Vector3d, Eigen::Vector3d> cross_section_axes(const BodyModel& model,
                                                               const PosedBody& posed, LimbId id);

}  // namespace vitruvian::body
