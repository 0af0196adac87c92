// Body-size adaptation while tracking (the limit the thesis names in 6.4:
// "the body model is not adapted to the person"); off by default (see
// `enabled`). The start gives the person's proportions from keypoints
// (keypoint_init) or none (the automatic start: the generic model at the
// face's distance); over the first tracked frames the tracker refines them on
// the image itself: every `every` frames, the proportions (body::Proportions:
// shoulder width, torso height, upper arm, forearm) that maximise the
// likelihood of the frame's tracked pose, under a prior that pulls them to
// the start's, and the tracker's model moves part of the way there.
#pragma once

#include "body/model.hpp"
#include "pose/likelihood.hpp"

namespace vitruvian::pose {

struct BodySizeOptions {
  /// On: refine while tracking. Off by default: measured on the real clips
  /// (`bench real`, seeds 1-5, poses projected with the adapted model), it is
  /// within the runs' spread: ntu-drink from the reference 0.262 sw (0.24 to
  /// 0.29) against 0.269 (0.22 to 0.33) off, automatically 0.377 against
  /// 0.382; soup unchanged (0.12 / 0.44). The tracked pose trades shoulder
  /// width for depth, so the frame's fit at that pose finds little to change.
  /// The rendered corpus (`bench track`) cannot show a gain: it starts from
  /// each subject's own model (and scores with it).
  bool enabled = false;
  /// Refine over the first `frames` tracked frames, in [0, 100000]: long
  /// enough for the arms to move (each frame's pose fixes a different
  /// limb's length), short enough that a later failure cannot warp the body.
  int frames = 60;
  /// Every `every` tracked frames, in [1, 1000].
  int every = 5;
  /// Each factor stays within this share of the start's, in ]0, 0.5]: the
  /// keypoint start's bound (35 %) spans a child's and a tall adult's
  /// proportions on the generic model.
  double max_change = 0.35;
  /// The prior's width on each factor (relative), in ]0, 10]: the log
  /// likelihood of a pose changes by a few units between a model 15 % off
  /// and the right one (rendered people), which a width of 0.25 lets win; a
  /// frame whose cues say little keeps the start's.
  double prior_sigma = 0.25;
  /// The model moves this share of the way to each frame's fit, in ]0, 1]:
  /// several frames' fits average, one bad frame moves it little.
  double step = 0.5;
  /// The search per refinement: each factor in turn over a grid of
  /// `search_step` within `search_range` of its value, `passes` times
  /// (2 x 4 x 12 = 96 likelihood evaluations by default, a few ms).
  double search_step = 0.025, search_range = 0.15;
  int passes = 2;
  void check() const;
};

struct BodySizeFit {
  body::Proportions proportions;  ///< the fit, relative to the start's model
  double log_likelihood_before = 0.0, log_likelihood_after = 0.0;
  int evaluations = 0;
};

/// The proportions of `start` (the start's model) that best explain `pose` in
/// the likelihood's current frame, searched from `from`. The likelihood's
/// model is restored before it returns.
BodySizeFit fit_body_size(PoseLikelihood& likelihood, const body::BodyModel& start,
                          const body::Proportions& from, const body::State& pose,
                          const BodySizeOptions& options);

/// a + t (b - a), factor by factor.
body::Proportions blend(const body::Proportions& a, const body::Proportions& b, double t);

}  // namespace vitruvian::pose
