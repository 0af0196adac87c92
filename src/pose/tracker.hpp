// Monocular upper-body tracking with the kernel particle filter (thesis 5.4):
// per frame the feature maps and skin mask are computed once, the KPF moves
// its particles over the fused cue likelihood, the dominant mode is the pose,
// and the best pose adapts the colour model.
#pragma once

#include <cstdint>
#include <memory>

#include "imaging/color_constancy.hpp"
#include "imaging/feature_maps.hpp"
#include "imaging/skin.hpp"
#include "optim/kernel_particle_filter.hpp"
#include "pose/likelihood.hpp"
#include "pose/mode_refinement.hpp"
#include "pose/motion_models.hpp"
#include "pose/recovery.hpp"
#include "pose/skin_learning.hpp"

namespace vitruvian::pose {

struct TrackerOptions {
  /// N. 1000 (Table 6.5's count) since the pair sums became vector loops
  /// (about 25 frames per second at 640x480 on two cores); 16 seeds of A / B:
  /// 59 / 58 mm against 71 / 66 at 300 (8 seeds; C / turn_step 150 / 136
  /// against 172 / 138), 750 particles 59 / 65, 1000 with two mean-shift
  /// iterations 64 / 67. `presets/realtime.toml` trades accuracy for speed.
  int particles = 1000;
  int mean_shift_iterations = 3;  ///< I
  double bandwidth_scale = 1.0;   ///< h of H = h B (5.4.1)
  /// The dominant mode averages the particles within window_scale * B of the
  /// best one (5.4.2); in 14-D a window of B alone holds little but the peak.
  double window_scale = 3.0;
  double recovery_fraction = 0.0;
  /// Predecessors in the KPF's prior (Eq. 3.31), 0: all (optim::KernelParticleFilterOptions).
  int prior_samples = 0;
  /// The mixed motion model (5.4.3-5.4.4); its noise half-width 0.5 B tracked
  /// the first rendered sequence better than B (82 vs 116 mm over 30 frames).
  MotionOptions motion{};
  SkinRecoveryOptions recovery{};
  /// Polishing of the dominant mode, with the depth flips of arms behind the body
  /// (pose/mode_refinement).
  ModeRefinementOptions refine{};
  /// Train the skin model on the initial pose's head and hands (5.5).
  bool learn_skin = true;
  /// Share of the background the learned threshold lets pass as skin.
  double skin_background_share = 0.02;
  /// The skin cue reads P(skin | colour) against the first frame's
  /// background (imaging::SkinPosterior) instead of the binary mask; the
  /// mask still finds the blobs for recovery.
  bool skin_posterior = true;
  /// Open the skin mask (3x3): removes isolated noise pixels. Off: on the
  /// rendered A and B at 640x480 (5 seeds) it cost 16 and 71 mm, though it
  /// helped at 320x240.
  bool skin_opening = false;
  std::uint64_t seed = 1;
  int threads = 0;
  CueParameters cues{};
  imaging::FeatureOptions features{};
  /// Colour constancy against the first frame (imaging/color_constancy.hpp):
  /// every frame's channels scaled so that its border keeps the first
  /// frame's mean colour, before features and skin.
  imaging::ColorConstancyOptions constancy{};
  void check() const;
};

struct TrackedFrame {
  body::State pose;
  double log_likelihood = 0.0;
  std::size_t evaluations = 0;
  int particles = 0;
  /// Milliseconds: feature maps and skin mask, skin-blob recovery, the filter,
  /// the mode refinement, all.
  double ms_features = 0.0, ms_recovery = 0.0, ms_filter = 0.0, ms_refine = 0.0, ms_total = 0.0;
  /// The filter's time by part (prediction, likelihood, mean shift, prior, proposal).
  optim::FilterStageTimes ms_filter_stages;
  int flipped_arms = 0;  ///< arms the refinement moved to a depth flip
  /// The colour-constancy gains (B, G, R) that mapped this frame onto the first one's light.
  cv::Vec3d color_gains{1, 1, 1};
  /// Share of particles each motion strategy draws for the next frame.
  std::array<double, kMotionStrategyCount> motion_shares{};
};

class PoseTracker {
 public:
  PoseTracker(body::BodyModel model, body::Camera camera, TrackerOptions options,
              imaging::SkinModel skin = imaging::SkinModel::default_model());

  /// Starts at a known pose in the first frame: learns the colours there.
  void initialize(const body::State& pose, const cv::Mat& first_frame);
  TrackedFrame track(const cv::Mat& frame);
  /// Poses the next track() moves some particles to, beside the skin blobs'
  /// (the recovery component of Eq. 5.33: samples of the initial density).
  void set_recovery_poses(std::vector<body::State> poses) { recovery_poses_ = std::move(poses); }

  const optim::KernelParticleFilter& filter() const { return *filter_; }
  const PoseLikelihood& likelihood() const { return likelihood_; }
  const imaging::SkinModel& skin_model() const { return skin_; }
  const SkinLearningReport& skin_learning() const { return skin_report_; }
  /// The current frame's skin mask and P(skin | colour) (empty without a posterior).
  const cv::Mat& skin_mask() const { return skin_mask_; }
  const cv::Mat& skin_probability() const { return skin_probability_; }

 private:
  void segment_skin(const cv::Mat& frame);

  TrackerOptions options_;
  PoseLikelihood likelihood_;
  imaging::SkinModel skin_;
  std::unique_ptr<optim::KernelParticleFilter> filter_;
  std::shared_ptr<MixedMotionModel> mixed_;
  imaging::ColorConstancy constancy_;
  imaging::FeatureMaps maps_;
  cv::Mat skin_mask_;
  imaging::SkinPosterior skin_posterior_;  ///< soft skin, learned with the skin model
  cv::Mat skin_probability_;
  SkinLearningReport skin_report_;
  body::State last_ = body::State::Zero();  ///< the last estimate
  /// The refinement's move of the last estimate: the next frame's recovery
  /// strategy carries particles along it, so the filter follows.
  Eigen::VectorXd refine_drift_;
  std::vector<body::State> recovery_poses_;
};

}  // namespace vitruvian::pose
