// Monocular upper-body tracking with the kernel particle filter (thesis 5.4):
// per frame the feature maps and skin mask are computed once, the KPF moves
// its particles over the fused cue likelihood, the dominant mode is the pose,
// and the best pose adapts the colour model.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "imaging/color_constancy.hpp"
#include "imaging/feature_maps.hpp"
#include "imaging/skin.hpp"
#include "optim/kernel_particle_filter.hpp"
#include "pose/body_size.hpp"
#include "pose/likelihood.hpp"
#include "pose/mode_refinement.hpp"
#include "pose/motion_models.hpp"
#include "pose/recovery.hpp"
#include "pose/skin_learning.hpp"

namespace vitruvian::pose {

struct TrackerOptions {
  /// N, the particles; in [2, 100000]. 1000, Table 6.5's count: fewer are less
  /// accurate on the rendered corpus, more are not clearly better, and 1000
  /// with three iterations runs in real time at 640x480 on two cores.
  /// `presets/realtime.toml` trades accuracy for speed.
  int particles = 1000;
  /// The mean-shift iterations per frame (Alg. 3.9); >= 0; 0: plain
  /// CONDENSATION. 3, as in Table 6.5 (the thesis: 2-3).
  int mean_shift_iterations = 3;  ///< I
  /// The scale of the mean-shift bandwidth, B the model's bandwidth per
  /// degree of freedom; > 0. 1: the thesis' starting value (Table 6.7
  /// tunes it to 5.06 for one iteration).
  double bandwidth_scale = 1.0;  ///< h of H = h B (5.4.1)
  /// The dominant mode averages the particles within window_scale * B of the
  /// best one (5.4.2); > 0. In 14-D a window of B alone holds little but
  /// the peak.
  double window_scale = 3.0;
  /// Share of each frame's particles drawn from the filter's recovery
  /// proposal (uniform in the joint limits) instead of the motion model;
  /// in [0, 1[. 0: in 14 dimensions a uniform draw almost never lands near
  /// the pose; the motion model's skin-blob recovery does that job.
  double recovery_fraction = 0.0;
  /// Predecessors the KPF's prior (Eq. 3.31) sums over; >= 0; 0 (default):
  /// all, exactly (over the distinct ones). A subset drawn by systematic
  /// resampling is a Monte-Carlo estimate of the same sum: faster, less
  /// accurate (optim::KernelParticleFilterOptions).
  int prior_samples = 0;
  /// The mixed motion model (5.4.3-5.4.4, pose/motion_models.hpp).
  MotionOptions motion{};
  SkinRecoveryOptions recovery{};
  /// Polishing of the dominant mode, with the depth flips of arms behind the body
  /// (pose/mode_refinement).
  ModeRefinementOptions refine{};
  /// Body-size adaptation over the first tracked frames (pose/body_size.hpp).
  BodySizeOptions size{};
  /// Train the skin model on the initial pose's head and hands (5.5).
  bool learn_skin = true;
  /// Share of the background around the person the learned skin threshold
  /// lets pass as skin; in ]0, 0.5[. The mask's blobs are recovery targets,
  /// so background that passes as skin draws hands towards it.
  double skin_background_share = 0.02;
  /// The skin cue reads P(skin | colour) against the first frame's
  /// background (imaging::SkinPosterior) instead of the binary mask; the
  /// mask still finds the blobs for recovery.
  bool skin_posterior = true;
  /// Open the skin mask (3x3): removes isolated noise pixels. Off: less
  /// accurate on the rendered corpus at 640x480 (at 320x240 it helps).
  bool skin_opening = false;
  /// Compute the feature maps and the skin mask only where the person can
  /// be this frame: the last estimate's silhouette grown by an arm's reach
  /// on every side (what the particles, the recovery and the refinement can
  /// reach in a frame). A person small in a large frame then costs what a
  /// person filling a small one does; one filling the frame is unchanged
  /// (a region over half the frame computes all).
  bool person_region = true;
  /// Seed of every random stream: the same seed, the same poses.
  std::uint64_t seed = 1;
  /// Worker threads, >= 0; 0: all hardware threads. Never changes a result.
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
  /// The person's proportions relative to the start's model, after this
  /// frame's body-size step (pose/body_size.hpp); `size_refined`: one ran.
  body::Proportions proportions{};
  bool size_refined = false;
  /// The colour-constancy gains (B, G, R) that mapped this frame onto the first one's light.
  cv::Vec3d color_gains{1, 1, 1};
  /// Share of particles each motion strategy draws for the next frame.
  std::array<double, kMotionStrategyCount> motion_shares{};
  /// One line: "log L -812.3, 1000 particles, 2512 evaluations, 41.2 ms (...)".
  std::string brief_report() const;
  /// The line, the pose, the filter's stages, the motion shares and the colour gains.
  std::string full_report() const;
};

class PoseTracker {
 public:
  PoseTracker(body::BodyModel model, body::Camera camera, TrackerOptions options,
              imaging::SkinModel skin = imaging::SkinModel::default_model());

  /// Starts at a known pose in the first frame: learns the colours there.
  /// `maps`, when given, are that frame's feature maps computed already with
  /// options.features (the automatic start fits its pose on them): the
  /// whole frame's maps are not computed twice (50-140 ms on a first frame).
  void initialize(const body::State& pose, const cv::Mat& first_frame,
                  const imaging::FeatureMaps* maps = nullptr);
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
  void segment_skin(const cv::Mat& frame, const cv::Rect& roi);
  /// Where the person can be this frame (TrackerOptions::person_region);
  /// empty: the whole frame.
  cv::Rect person_region(const cv::Size& frame) const;
  void adapt_body_size(TrackedFrame& out);

  TrackerOptions options_;
  PoseLikelihood likelihood_;
  body::BodyModel start_model_;    ///< the model the tracker was made with
  body::Proportions proportions_;  ///< the person's, relative to start_model_
  int tracked_ = 0;                ///< frames tracked since initialize()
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
