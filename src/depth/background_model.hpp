// The static scene behind the objects, for the masking of 4.3.1 on real
// cameras: a running average of each pixel, updated where nothing moves (and
// slowly where something stays: what never moves becomes background), seen
// through the frame's exposure gain (the median ratio of frame to model), so
// that auto exposure and slow light changes do not turn the whole image into
// foreground.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace vitruvian::depth {

struct BackgroundModelOptions {
  /// Grey-level difference to the exposure-matched model that counts as foreground.
  double threshold = 15.0;
  /// Per-frame update rate where the frame matches the model (0: the first
  /// frame or the given reference stays; 0.05: a time constant of 20 frames).
  double rate = 0.05;
  /// Per-frame update rate where it does not: something that stays put for
  /// ~1 / rate frames becomes background (0: never).
  double absorb_rate = 0.004;
  /// Compensate the frame's overall exposure before comparing.
  bool exposure = true;
  /// When more than this share of the image differs from the model, the
  /// model is no model of this scene (a first frame blown out while auto
  /// exposure settles, a camera moved): it restarts from the frame. People
  /// cover far less of a view that is meant to see them.
  double restart_share = 0.5;
  void check() const;
};

class BackgroundModel {
 public:
  explicit BackgroundModel(BackgroundModelOptions options);
  /// Starts the model from an image of the static scene (8-bit grey).
  /// `fixed`: the user's image of the empty scene, kept as it is (no update,
  /// no restart; only the exposure gain is read against it).
  void set_reference(const cv::Mat& grey, bool fixed = false);
  bool empty() const { return model_.empty(); }
  /// The foreground mask of an 8-bit grey frame (255: differs from the
  /// static scene; dilated), then the model's update with it. The first
  /// frame without a reference becomes the model (all background), as does
  /// one that differs almost everywhere (restart_share).
  cv::Mat apply(const cv::Mat& grey);
  /// The exposure gain of the last frame (frame / model).
  double gain() const { return gain_; }
  const cv::Mat& model() const { return model_; }

 private:
  BackgroundModelOptions options_;
  cv::Mat model_;  ///< CV_32F grey levels at the model's exposure
  double gain_ = 1.0;
  int restarts_ = 0;
  bool fixed_ = false;

 public:
  /// How often the model restarted from a frame (restart_share).
  int restarts() const { return restarts_; }
};

}  // namespace vitruvian::depth

namespace vitruvian::depth {

struct StaticDepthOptions {
  /// A disparity within this many pixels of the static scene's (or behind it) is the static scene.
  double tolerance_px = 1.0;
  /// A disparity map of the whole image every this many seconds (the frames
  /// in between match only their foreground)...
  double interval_s = 1.0;
  /// ... and the static scene is the per-pixel median of the last this many:
  /// what stays put for half of them (4 s) becomes background.
  int maps = 8;
  void check() const;
};

/// The static scene's disparity per pixel: the running median of whole-image
/// disparity maps taken now and then. Where lighting changes the image
/// (moving shadows, a lamp) but not the geometry, what the intensity model
/// calls foreground is still the static scene here: a chair is no object.
class StaticDepthModel {
 public:
  explicit StaticDepthModel(StaticDepthOptions options);
  /// Whether a whole-image map is due at time `t` (seconds).
  bool due(double t) const { return last_ < 0 || t - last_ >= options_.interval_s - 1e-9; }
  /// A disparity map of the whole image (kNoDisparity where none) at time t.
  void learn(const cv::Mat& disparity, double t);
  /// Whether disparity d at (x, y) belongs to the static scene (a pixel needs
  /// a disparity in a third of the maps to have one).
  bool is_static(int x, int y, float d) const;
  bool empty() const { return median_.empty(); }

 private:
  StaticDepthOptions options_;
  std::vector<cv::Mat> maps_;
  cv::Mat median_;  ///< CV_32F, NaN where unknown
  double last_ = -1;
};

}  // namespace vitruvian::depth
