// The static scene behind the objects, for the masking of 4.3.1 on real
// cameras: a running average of each pixel, updated where nothing moves (and
// slowly where something stays: what never moves becomes background), seen
// through the frame's exposure gain (the median ratio of frame to model), so
// that auto exposure and slow light changes do not turn the whole image into
// foreground.
#pragma once

#include <deque>
#include <opencv2/core.hpp>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "depth/point_cloud.hpp"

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

namespace vitruvian::depth {

/// The static scene of point-cloud input (clouds, 4.3.1's masking for
/// sensors that give points): the space it occupies, as voxels of
/// `distance` metres; a point in such a voxel or one of its 26 neighbours
/// (within about 1-2 voxels) is the static scene. A reference cloud (the empty
/// scene) fixes it; without one a voxel occupied in at least half of the
/// last `snapshots.maps` snapshots, one every `snapshots.interval_s` seconds,
/// is static: what never moves is background, not an object (a person who
/// stands still for half the window, 4 s by default, fades into it too, as
/// with StaticDepthModel).
class CloudBackground {
 public:
  CloudBackground(double distance, StaticDepthOptions snapshots);
  /// The empty scene (camera frame), kept as it is.
  void set_reference(const PointCloud& cloud);
  bool has_reference() const { return fixed_; }
  /// The points of `cloud` (camera frame, at time t seconds) that are not the
  /// static scene; without a reference the cloud is learnt when a snapshot is due.
  PointCloud apply(const PointCloud& cloud, double t);

 private:
  using VoxelSet = std::unordered_set<VoxelKey, VoxelKeyHash>;
  VoxelSet voxels(const PointCloud& cloud) const;
  bool is_static(const Eigen::Vector3d& p) const;
  double distance_;
  StaticDepthOptions snapshots_;
  std::deque<VoxelSet> taken_;  ///< the last snapshots
  std::unordered_map<VoxelKey, int, VoxelKeyHash> occupied_;  ///< snapshots holding each voxel
  VoxelSet static_;
  bool fixed_ = false;
  double last_ = -1;
};

}  // namespace vitruvian::depth
