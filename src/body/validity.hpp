// Which states are poses a human can take (5.3.1): joint limits, and no hand
// or lower arm inside the torso.
#pragma once

#include "body/kinematics.hpp"

namespace vitruvian::body {

/// Whether a world point lies inside a limb's truncated elliptic cone.
bool inside_limb(const BodyModel& model, const PosedBody& posed, LimbId id,
                 const Eigen::Vector3d& world);

struct Validity {
  bool within_limits = true;
  bool self_intersecting = false;
  int violated_dof = -1;  ///< first degree of freedom outside its limits
  bool ok() const { return within_limits && !self_intersecting; }
};

/// The first degree of freedom outside its joint limits, or -1 (no kinematics needed).
int violated_limit(const BodyModel& model, const State& state);

Validity check_pose(const BodyModel& model, const State& state);
/// check_pose().ok(), without the kinematics for a state outside the limits.
inline bool is_valid(const BodyModel& model, const State& state) {
  return violated_limit(model, state) < 0 && check_pose(model, state).ok();
}

}  // namespace vitruvian::body
