// The body pose observation model (thesis 5.3.4): every active cue of every
// limb turned into a likelihood (Eq. 5.17) and fused (Eq. 5.24-5.26), with the
// mean colours learned from a pose and adapted from the best pose (Eq. 5.22).
#pragma once

#include <array>
#include <vector>

#include "body/camera.hpp"
#include "body/kinematics.hpp"
#include "body/model.hpp"
#include "optim/types.hpp"
#include "pose/cues.hpp"

namespace vitruvian::pose {

/// The per-limb, per-cue likelihoods of one pose (for diagnostics and plots).
using CueTable = std::array<std::array<double, kCueCount>, body::kLimbCount>;

/// How far one arm's elbow and wrist lie behind its shoulder, along the
/// torso's facing direction (mm; 0 in front). first_dof: the arm's
/// body::dof::kShoulderRightPhi or kShoulderLeftPhi.
std::array<double, 2> behind_body_depths(const body::BodyModel& model, const body::PosedBody& posed,
                                         int first_dof);
/// The soft prior against arms behind the body (CueParameters::behind_body_sigma).
double log_behind_body_prior(const body::BodyModel& model, const body::PosedBody& posed,
                             double sigma_mm);

class PoseLikelihood {
 public:
  PoseLikelihood(body::BodyModel model, body::Camera camera, CueParameters params);

  /// The current frame's features (kept by pointer: they must outlive the
  /// calls). The skin cue reads `skin_probability` (CV_32F in [0, 1]) when
  /// given, else the binary mask.
  /// `region` (empty: the whole frame): where the skin is non-zero (the
  /// tracker's person region), the only part its soft map is computed in.
  void set_frame(const imaging::FeatureMaps* maps, const cv::Mat* skin_mask,
                 const cv::Mat* skin_probability = nullptr, const cv::Rect& region = {});
  /// Replaces the body model (the same limbs, other lengths: body-size
  /// adaptation); the learned colours stay.
  void set_model(body::BodyModel model);
  /// Learns the mean colours of every limb's regions from `pose` in the current frame.
  void learn_colors(const body::State& pose);
  /// Eq. 5.22: C <- beta C(best) + (1 - beta) C.
  void adapt_colors(const body::State& best);

  /// log p(y | x) of Eq. 5.24; -inf for a pose outside the joint limits or
  /// behind the camera. `table` receives each p(c, l) when given.
  double log_likelihood(const body::State& state, CueTable* table = nullptr) const;
  /// p(y | x) for a batch of states (rows), for the filters.
  optim::BatchObservation batch() const;

  const CueParameters& parameters() const { return params_; }
  const body::BodyModel& model() const { return model_; }
  const body::Camera& camera() const { return camera_; }

 private:
  /// The limbs hiding parts of `limb` (none when self-occlusion is off).
  Occluders occluders(const std::array<body::LimbPolygon, body::kLimbCount>& polys, int limb,
                      const Occluders::Boxes* boxes = nullptr) const;

  body::BodyModel model_;
  body::Camera camera_;
  body::CrossSections sections_;  ///< the model's, for every projection
  CueParameters params_;
  const imaging::FeatureMaps* maps_ = nullptr;
  const cv::Mat* skin_ = nullptr;
  cv::Mat skin_soft_;  ///< the skin mask as a soft map (soft_skin_map)
  std::array<std::vector<cv::Vec3d>, body::kLimbCount> colors_;
};

}  // namespace vitruvian::pose
