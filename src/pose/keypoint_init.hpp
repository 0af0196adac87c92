// Initial pose from 2D keypoints of the first frame (the automatic
// initialisation of 5.5 uses face and hands instead): COCO-17 keypoints as
// common 2D pose estimators write them, or points clicked by hand, to which
// the 14-DOF model is fitted by Nelder-Mead (3.2.1) in two stages: the torso
// from shoulders, hips and head, then every joint. The depth of each arm is
// ambiguous from one view; a weak prior towards the rest pose picks the
// smaller deviation.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "body/camera.hpp"
#include "body/model.hpp"
#include "pose/keypoints.hpp"

namespace vitruvian::pose {

struct KeypointFitOptions {
  double min_confidence = 0.2;  ///< keypoints below are ignored
  /// Weight of the rest-pose prior, px^2 per squared bandwidth of deviation.
  double prior_weight = 2.0;
  int restarts = 12;  ///< extra Nelder-Mead starts of the full fit
  /// Fit the person's proportions (body::Proportions: shoulder width, torso
  /// height, upper and lower arm) with the pose, each within
  /// [1 - proportion_range, 1 + proportion_range] of the model's, pulled to 1
  /// by a prior of proportion_prior px^2 per 0.1 of deviation (an arm held
  /// towards the camera looks short; the prior keeps it the model's length
  /// unless the other keypoints say otherwise).
  bool adapt_proportions = true;
  double proportion_range = 0.35;
  double proportion_prior = 4.0;
  std::uint64_t seed = 1;
  int threads = 0;
  void check() const;
};

struct KeypointFit {
  body::State pose;
  body::Proportions proportions;  ///< the person's, relative to the model's (1 when not adapted)
  body::BodyModel model;          ///< the model with those proportions: track with this one
  double rms_px = 0.0;            ///< reprojection error over the keypoints used
  int keypoints = 0;              ///< keypoints used
  std::size_t evaluations = 0;
};

/// Fits the model to the keypoints; OptionError unless both shoulders and
/// at least three further keypoints are seen (the torso needs them).
KeypointFit fit_to_keypoints(const body::BodyModel& model, const body::Camera& camera,
                             const Keypoints2D& keypoints, const body::State& rest,
                             const KeypointFitOptions& options = {});

/// An arm's four joints (first_dof ... first_dof + 3) that minimise `energy`
/// (of the full state; >= 1e12: infeasible), with the other joints as in
/// `base`: from every start of `grid` (fractions of each joint's range), each
/// polished by Nelder-Mead within the joint limits. An arm's two image points
/// fix it only up to the depth flips of its two segments; a grid holds a
/// start near each. The start `base` itself competes too. `evaluations`, when
/// given, counts the energy calls. The starts are polished on `threads`
/// threads (0: every hardware thread; `energy` must be safe to call
/// concurrently), with the same result for any number.
Eigen::Vector4d fit_arm(const body::BodyModel& model, const body::State& base, int first_dof,
                        const std::function<double(const body::State&)>& energy,
                        const std::vector<Eigen::Vector4d>& grid, int max_evaluations,
                        std::uint64_t seed, std::size_t* evaluations = nullptr, int threads = 0);

/// The grid of fit_arm's starts: every combination of the given fractions per joint.
std::vector<Eigen::Vector4d> arm_grid(const std::vector<double>& phi,
                                      const std::vector<double>& theta,
                                      const std::vector<double>& psi,
                                      const std::vector<double>& elbow);

}  // namespace vitruvian::pose
