// The correlation block matcher of thesis 4.3.1 (after Franke & Joos [47]):
// interest pixels by intensity gradient, SSD along the epipolar line of a
// rectified pair, a parabola through the minimum for sub-pixel disparity, and
// a left-right consistency check. Only well-localised matches are kept.
#pragma once

#include <opencv2/core.hpp>

namespace vitruvian::depth {

struct BlockMatcherOptions {
  int min_disparity = 0;
  int max_disparity = 64;  ///< exclusive upper end of the search
  int radius = 3;          ///< window (2 radius + 1)^2
  /// Interest pixels: mean |dI/dx| over the window at least this (grey levels per pixel).
  double min_gradient = 3.0;
  /// The best SSD must beat every non-adjacent one by this share (0: off).
  double uniqueness = 0.05;
  /// Left-right check: |d_L(x) - d_R(x - d_L)| at most this (negative: off).
  double lr_tolerance = 1.0;
  /// Shiftable windows (Scharstein & Szeliski's min-filter, not in the thesis):
  /// each pixel's cost is the least over the windows that contain it, shifted
  /// by up to this many pixels, so that near an object's border some window
  /// lies on one surface only; this curbs "foreground fattening", the object's
  /// disparity spread into the background (0: centred windows only).
  int shift = 2;
  void check() const;
};

struct BlockMatchReport {
  long interest_pixels = 0;
  long matched = 0;  ///< after uniqueness, parabola and left-right checks
};

/// Disparity of every left pixel (CV_32F, kNoDisparity where none) of a
/// rectified pair of 8-bit images of equal size. With a mask (8-bit, the
/// images' size) only the masked pixels get one: the others' costs are
/// computed only as far as the masked pixels' windows and left-right checks
/// need them (rows without a masked pixel not at all).
cv::Mat block_match(const cv::Mat& left, const cv::Mat& right, const BlockMatcherOptions& options,
                    BlockMatchReport* report = nullptr, const cv::Mat& mask = cv::Mat());

/// Sub-pixel offset of the parabola through (-1, c_minus), (0, c0), (1, c_plus),
/// in [-0.5, 0.5] for a proper minimum; NaN when the three are not convex.
double parabola_offset(double c_minus, double c0, double c_plus);

}  // namespace vitruvian::depth
