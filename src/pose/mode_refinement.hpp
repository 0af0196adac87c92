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
// (off by default).
//
// Measured on the rendered A, B, C (6 seeds each, 300 particles): mu_seq
// 223/227/254 mm without, 181/170/254 with the arms polished; polishing the
// torso as well gave 271/197/286 (its lean drifts where the arms fit badly).
// Starting each arm also from the skin blobs no tracked hand explains (the
// recovery's inverse kinematics) gave A/B/C/turn_step 133/113/200/154 mm
// against 131/126/212/166 without (8 seeds, torso_scale 0.5). The depth
// flips of arms behind the body (instead of their mirror images through the
// frontal plane, which project elsewhere under perspective) gave A/B/C/
// turn_step 71/65/162/138 mm against 104/69/182/145 (8 seeds); flips for
// every arm, 104/102/138/137: where the likelihood cannot tell the twins
// apart the estimate jumped between them.
#pragma once

#include <vector>

#include "body/model.hpp"
#include "pose/likelihood.hpp"

namespace vitruvian::optim {
class ThreadPool;
}

namespace vitruvian::pose {

struct ModeRefinementOptions {
  bool enabled = true;
  bool depth_flips = true;  ///< also try the depth flips of an arm behind the body
  /// Depth flips only for an arm whose elbow or wrist lies farther than this
  /// behind its shoulder (mm): the pose people rarely take, and the filter's
  /// usual wrong branch.
  double flip_behind_mm = 100.0;
  int arm_evaluations = 60;   ///< Nelder-Mead evaluations per arm and start
  int torso_evaluations = 0;  ///< Nelder-Mead evaluations for the torso (0: off)
  /// Also start from the arm poses that put a hand onto a skin blob no
  /// tracked hand explains (pose/recovery.hpp), polished the same way.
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
