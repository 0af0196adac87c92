// From skeleton joint positions (motion capture, 3D keypoints) to the 14
// degrees of freedom of Eq. 5.1, analytically. The model's own proportions
// are kept: only the directions of the torso and arm segments transfer.
#pragma once

#include "body/model.hpp"

namespace vitruvian::body {

/// Joint centres in the model's world frame (x right, y down, z forward), mm.
struct SkeletonJoints {
  Eigen::Vector3d waist;  ///< the torso's origin
  Eigen::Vector3d neck;   ///< top of the torso axis
  Eigen::Vector3d shoulder_right, elbow_right, wrist_right;
  Eigen::Vector3d shoulder_left, elbow_left, wrist_left;
};

/// The state whose torso points from waist to neck with the shoulder line
/// across it, and whose arms point along shoulder->elbow and elbow->wrist.
/// The elbow flexes the forearm in the upper arm's y-z plane; for a straight
/// arm the humeral rotation theta is set to zero. Angles are clamped to the
/// model's limits.
State state_from_joints(const BodyModel& model, const SkeletonJoints& joints);

/// The same joints read back from a state (joint origins of the posed model).
SkeletonJoints joints_from_state(const BodyModel& model, const State& state);

}  // namespace vitruvian::body
