#include "body/validity.hpp"

#include "body/projection.hpp"

namespace vitruvian::body {

namespace {

/// Whether `world` lies inside the elliptic cone of `s` from c0 to c1 with
/// the cross-section axes u (major) and v (minor).
bool inside_cone(const LimbShape& s, const Eigen::Vector3d& c0, const Eigen::Vector3d& c1,
                 const Eigen::Vector3d& u, const Eigen::Vector3d& v, const Eigen::Vector3d& world) {
  const Eigen::Vector3d d = c1 - c0;
  const double t = (world - c0).dot(d) / d.squaredNorm();
  if (t < 0.0 || t > 1.0) return false;
  const Eigen::Vector3d radial = world - (c0 + t * d);
  const double major = s.major_start + t * (s.major_end - s.major_start);
  const double minor = s.minor_start + t * (s.minor_end - s.minor_start);
  const double pu = radial.dot(u) / major, pv = radial.dot(v) / minor;
  return pu * pu + pv * pv <= 1.0;
}

}  // namespace

bool inside_limb(const BodyModel& model, const PosedBody& posed, LimbId id,
                 const Eigen::Vector3d& world) {
  const auto [c0, c1] = limb_axis(model, posed, id);
  const auto [u, v] = cross_section_axes(model, posed, id);
  return inside_cone(model.limb(id).shape, c0, c1, u, v, world);
}

int violated_limit(const BodyModel& model, const State& state) {
  for (int d = 0; d < kDofCount; ++d) {
    const DofSpec& s = model.dofs[static_cast<std::size_t>(d)];
    if (!(state[d] >= s.min && state[d] <= s.max)) return d;
  }
  return -1;
}

Validity check_pose(const BodyModel& model, const State& state) {
  Validity v;
  v.violated_dof = violated_limit(model, state);
  v.within_limits = v.violated_dof < 0;
  const PosedBody posed = forward_kinematics(model, state);
  // Points along the lower arms and hands must stay out of the torso (its
  // cone and axes once for all 16).
  const auto [t0, t1] = limb_axis(model, posed, LimbId::kTorso);
  const auto [tu, tv] = cross_section_axes(model, posed, LimbId::kTorso);
  const LimbShape& torso = model.limb(LimbId::kTorso).shape;
  for (LimbId id :
       {LimbId::kLowerArmRight, LimbId::kHandRight, LimbId::kLowerArmLeft, LimbId::kHandLeft}) {
    const auto [c0, c1] = limb_axis(model, posed, id);
    for (double t : {0.25, 0.5, 0.75, 1.0})
      if (inside_cone(torso, t0, t1, tu, tv, c0 + t * (c1 - c0))) v.self_intersecting = true;
  }
  return v;
}

}  // namespace vitruvian::body
