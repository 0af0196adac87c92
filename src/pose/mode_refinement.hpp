// Refinement of the dominant mode (5.4.2) against the depth ambiguity of one
// view. An arm pointing towards the camera and its mirror image through the
// shoulder's frontal plane project alike, so the filter's particles often
// settle on the wrong one and cannot cross the 2 rad between the two with
// the motion model's noise. After each step, every arm of the estimate and
// its mirror pose are polished by Nelder-Mead (thesis 3.2.1) over the arm's
// four joints on the full likelihood; the better pose stands. The torso can
// be polished the same way over its six degrees of freedom (off by default).
//
// Measured on the rendered A, B, C (6 seeds each, 300 particles): mu_seq
// 223/227/254 mm without, 181/170/254 with the arms polished; polishing the
// torso as well gave 271/197/286 (its lean drifts where the arms fit badly).
// Starting each arm also from the skin blobs no tracked hand explains (the
// recovery's inverse kinematics) gave A/B/C/turn_step 133/113/200/154 mm
// against 131/126/212/166 without (8 seeds, torso_scale 0.5).
#pragma once

#include <vector>

#include "body/model.hpp"
#include "pose/likelihood.hpp"

namespace vitruvian::pose {

struct ModeRefinementOptions {
  bool enabled = true;
  bool mirror = true;         ///< also try each arm's mirror pose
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
  int mirrored_arms = 0;  ///< arms whose mirror pose won
};

/// The arm's pose whose elbow and wrist are the mirror images of the given
/// pose's through the frontal plane of the torso at the shoulder (inverse
/// kinematics over the arm's four joints; the other joints unchanged).
/// first_dof: body::dof::kShoulderRightPhi or kShoulderLeftPhi.
body::State mirror_arm(const body::BodyModel& model, const body::State& pose, int first_dof);

/// `arm_moves`: further starts for the arms, each a move of one arm's four
/// joints (zero elsewhere) such as skin_recovery_drifts returns.
RefinedMode refine_mode(const PoseLikelihood& likelihood, const body::State& estimate,
                        const ModeRefinementOptions& options,
                        const std::vector<Eigen::VectorXd>& arm_moves = {});

}  // namespace vitruvian::pose
