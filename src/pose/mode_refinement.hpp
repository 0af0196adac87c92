// Refinement of the dominant mode (5.4.2) against the depth ambiguity of one
// view. The elbow of an arm pointing towards the camera may sit at either of
// the two points of its camera ray at the upper arm's length from the
// shoulder, the wrist likewise on its ray around the elbow; the poses project
// alike, so the filter's particles often settle on the wrong one and cannot
// cross the arm's length between the two with the motion model's noise.
// After each step, every arm of the estimate is polished by Nelder-Mead
// (thesis 3.2.1) over its four joints on the full likelihood, and an arm
// that lies behind the body (the pose people rarely take, and the filter's
// usual wrong branch) also from its depth flips; the better pose stands.
// The torso can be polished the same way over its six degrees of freedom
// (off by default: holding the arms' joint angles while the torso turns
// swings the hands away).
//
// Depth flips rather than the mirror image through the frontal plane: under
// perspective the mirror image projects elsewhere. Flips only for arms
// behind the body: where the likelihood cannot tell the twins apart,
// flipping every arm makes the estimate jump between them.
#pragma once

#include <vector>

#include "body/model.hpp"
#include "pose/likelihood.hpp"

namespace vitruvian::optim {
class ThreadPool;
}

namespace vitruvian::pose {

struct ModeRefinementOptions {
  /// Polish the dominant mode at all; off: the filter's mode is the pose.
  bool enabled = true;
  /// Also try the depth flips of an arm behind the body (on: the filter
  /// alone does not cross from the wrong branch to the right one).
  bool depth_flips = true;
  /// Depth flips only for an arm whose elbow or wrist lies farther than this
  /// behind its shoulder: the pose people rarely take, and the filter's
  /// usual wrong branch. Millimetres, >= 0; 100 mm leaves arms hanging at
  /// the body's side alone.
  double flip_behind_mm = 100.0;
  /// Nelder-Mead evaluations per arm and start, >= 0 (0: no polishing of
  /// the arms). 60 polishes four joints near a start for a small share of
  /// a frame's likelihood evaluations.
  int arm_evaluations = 60;
  /// Nelder-Mead evaluations for the torso's six degrees of freedom, >= 0;
  /// 0 (default): off (see above).
  int torso_evaluations = 0;
  /// Also start from the arm poses that put a hand onto a skin blob no
  /// tracked hand explains (pose/recovery.hpp), polished the same way: a
  /// hand the filter lost is found again on its blob.
  bool skin_starts = true;
  void check() const;
};

struct RefinedMode {
  body::State pose;
  double log_likelihood = 0.0;
  std::size_t evaluations = 0;
  int flipped_arms = 0;  ///< arms whose depth flip won
};

/// The arm poses one view confuses with the given one (thesis 5.3.1, the
/// depth ambiguity): the elbow moved to the other point of its camera ray at
/// the upper arm's length from the shoulder, the wrist to the other point of
/// its ray at the forearm's length from the elbow, or both; each reached by
/// inverse kinematics over the arm's four joints within the limits (the other
/// joints unchanged). Up to three poses; none where a ray grazes its sphere.
/// first_dof: body::dof::kShoulderRightPhi or kShoulderLeftPhi.
std::vector<body::State> depth_flips(const body::BodyModel& model, const body::Camera& camera,
                                     const body::State& pose, int first_dof);

/// `arm_moves`: further starts for the arms, each a move of one arm's four
/// joints (zero elsewhere) such as skin_recovery_drifts returns. With a
/// `pool`, an arm's starts are polished side by side (the same result).
RefinedMode refine_mode(const PoseLikelihood& likelihood, const body::State& estimate,
                        const ModeRefinementOptions& options,
                        const std::vector<Eigen::VectorXd>& arm_moves = {},
                        optim::ThreadPool* pool = nullptr);

}  // namespace vitruvian::pose
