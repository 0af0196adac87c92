// Disparity maps: Middlebury's PFM format, ground truth in PFM or scaled PNG,
// the bad-pixel measures of the stereo benchmark, OpenCV's StereoBM and
// StereoSGBM beside the thesis' block matcher, and a colour rendering.
//
// A disparity map is a CV_32F image in pixels (left image x minus right image
// x); pixels without a disparity hold +infinity, as Middlebury's PFM files do.
#pragma once

#include <filesystem>
#include <limits>
#include <opencv2/core.hpp>
#include <string>

namespace vitruvian::depth {

inline constexpr float kNoDisparity = std::numeric_limits<float>::infinity();
inline bool has_disparity(float d) { return d < kNoDisparity && d == d; }

/// Writes a one-channel float image as PFM (little-endian, bottom row first).
void write_pfm(const std::filesystem::path& path, const cv::Mat& disparity);
/// Reads a PFM file (one channel; a three-channel file keeps its first);
/// FileError on a bad header or a file shorter than its header's width x
/// height (checked before the image is allocated).
cv::Mat read_pfm(const std::filesystem::path& path);

/// True disparity from a PFM file, or from a PNG whose values are disparity x
/// `png_scale` (Middlebury 2003: 4, 2006 full size: 1) and 0 where unknown.
cv::Mat read_disparity_truth(const std::filesystem::path& path, double png_scale);

struct DisparityScore {
  double bad1 = 0.0;     ///< share of estimated pixels with |error| > 1 px
  double bad2 = 0.0;     ///< ... > 2 px
  double density = 0.0;  ///< share of pixels with known truth that got an estimate
  double mean_abs_error = 0.0;
  long known = 0;      ///< pixels with known truth (inside the evaluated border)
  long estimated = 0;  ///< of those, pixels with an estimate
};

/// Scores an estimate against the truth over the pixels whose truth is known,
/// ignoring `border` pixels at each side (where no window fits).
DisparityScore score_disparity(const cv::Mat& estimate, const cv::Mat& truth, int border = 0);

enum class OpenCvMatcher { kBM, kSGBM };
struct OpenCvMatcherOptions {
  int min_disparity = 0;
  int num_disparities = 64;  ///< rounded up to a multiple of 16
  int block_size = 7;
  int uniqueness = 10;
  bool lr_check = true;  ///< disp12MaxDiff = 1
  /// SGBM: OpenCV's 3-way variant (five directions instead of eight: about
  /// twice as fast, a little less accurate).
  bool three_way = false;
  void check() const;
};
/// OpenCV's matchers, converted to the convention above.
cv::Mat opencv_disparity(const cv::Mat& left, const cv::Mat& right, OpenCvMatcher matcher,
                         const OpenCvMatcherOptions& options);

/// Clears (kNoDisparity) the disparities within one pixel of either end of a
/// search over [lo, hi): a minimum at the end of the search may be one
/// beyond it, and a textureless patch's flat cost often ends there.
void drop_range_ends(cv::Mat& disparity, int lo, int hi);

/// A colour image of a disparity map (jet over [0, max]; black without disparity).
cv::Mat colorize_disparity(const cv::Mat& disparity, double max_disparity);

/// 8-bit grey from any 8-bit image (BGR or grey); OptionError(name) otherwise.
cv::Mat to_gray8(const cv::Mat& image, const std::string& name);

}  // namespace vitruvian::depth
