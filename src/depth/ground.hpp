// The ground plane of a sensor that nobody measured: RANSAC (4.3.1) over the
// points of the first frames pooled together, so that a person in one frame
// or a noisy frame does not decide it; and the disparity range that the band
// of heights above that floor spans in a stereo camera's image.
#pragma once

#include <optional>

#include "depth/point_cloud.hpp"
#include "depth/stereo_rig.hpp"

namespace vitruvian::depth {

struct GroundSearchOptions {
  /// Frames pooled before the plane is fixed (1 s at 15 fps; a plane is
  /// estimated from the pool at every one of them).
  int frames = 15;
  /// Points kept of each frame (evenly spread), so that each frame weighs alike.
  int points_per_frame = 4000;
  RansacOptions ransac{};
  void check() const;
};

struct GroundEstimate {
  GroundPlane plane;
  double inlier_share = 0;  ///< of the pooled points
  long points = 0;          ///< pooled points
  int frames = 0;           ///< frames pooled
};

/// Pools camera-frame clouds frame by frame and estimates the floor from them.
class GroundSearch {
 public:
  explicit GroundSearch(GroundSearchOptions options);
  /// Adds one frame's cloud and estimates from the pool. Empty while no plane
  /// holds enough points and frames remain; Error naming the largest share
  /// once `frames` frames gave none.
  std::optional<GroundEstimate> add(const PointCloud& camera_cloud);
  /// The plane is fixed (`frames` frames pooled).
  bool done() const { return frames_ >= options_.frames && last_.has_value(); }
  const std::optional<GroundEstimate>& estimate() const { return last_; }

 private:
  GroundSearchOptions options_;
  PointCloud pool_;
  int frames_ = 0;
  std::optional<GroundEstimate> last_;
};

/// The disparities (pixels) that points between min_height and max_height
/// above `ground` can have in `rig`'s rectified left image: [lo, hi) over
/// every pixel's ray (sampled every 8 pixels), with `margin` pixels either
/// side; hi is at most `cap` (rays that start inside the band, a camera
/// below max_height).
struct DisparityRange {
  int lo = 0, hi = 64;
};
DisparityRange band_disparity_range(const StereoRig& rig, const GroundPlane& ground,
                                    double min_height, double max_height, int cap,
                                    int margin = 2);

}  // namespace vitruvian::depth
