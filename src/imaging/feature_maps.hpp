// Per-frame image features for the pose cues (thesis 5.3.3), computed once per
// frame and shared read-only by every particle: a Gaussian pyramid, first and
// second partial derivatives per level with a nonlinear normalisation, and
// summed-area tables that make region means O(1).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace vitruvian::imaging {

struct FeatureOptions {
  int levels = 4;  ///< pyramid levels, the first at full resolution
  /// Normalisation n(d) = tanh(d / s) with s = edge_scale times the median
  /// absolute derivative of the level: weak texture edges are damped, strong
  /// edges saturate near 1 ("presence, not magnitude", 5.3.3).
  double edge_scale = 4.0;
  void check() const;
};

struct PyramidLevel {
  double scale = 1.0;     ///< level size / image size (0.5^level)
  cv::Mat gray;           ///< CV_32F, [0, 1]
  cv::Mat dx, dy;         ///< normalised first derivatives, CV_32F in ]-1, 1[
  cv::Mat dxx, dxy, dyy;  ///< normalised second derivatives
};

class FeatureMaps {
 public:
  FeatureMaps() = default;
  /// From a BGR 8-bit frame.
  FeatureMaps(const cv::Mat& bgr, const FeatureOptions& options = {});
  /// Recomputes every map for a new frame, reusing the buffers of the last
  /// one (a tracker calls this per frame: fresh buffers cost page faults).
  void compute(const cv::Mat& bgr, const FeatureOptions& options = {});

  int levels() const { return static_cast<int>(levels_.size()); }
  const PyramidLevel& level(int i) const { return levels_.at(static_cast<std::size_t>(i)); }
  const cv::Mat& color() const { return color_; }
  int width() const { return color_.cols; }
  int height() const { return color_.rows; }

  /// Bilinear sample of a level's map at full-resolution pixel coordinates.
  static float sample(const cv::Mat& map, double x, double y);
  /// Mean BGR colour of the axis-aligned box [x0, x1) x [y0, y1) (full resolution).
  cv::Vec3d mean_color(int x0, int y0, int x1, int y1) const;

  /// The level, fractional in [0, levels() - 1], at whose resolution a
  /// structure `width_px` wide (at full resolution) is about `target_px`
  /// wide: log2(width / target) (the ridge cue's pyramid level, 5.3.3).
  double level_position(double width_px, double target_px = 6.0) const;

 private:
  cv::Mat color_;
  cv::Mat color_integral_;  ///< CV_64FC3
  std::vector<PyramidLevel> levels_;
  cv::Mat gray_u8_, gray_, raw_;  ///< scratch, kept between frames
};

/// tanh(d / s) with s from the median absolute value of d (see FeatureOptions).
cv::Mat normalize_derivative(const cv::Mat& d, double edge_scale);
/// The same into `out` (reallocated only when its size or type differ).
void normalize_derivative(const cv::Mat& d, double edge_scale, cv::Mat& out);

}  // namespace vitruvian::imaging
