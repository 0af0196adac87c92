// Per-frame image features for the pose cues (thesis 5.3.3), computed once per
// frame and shared read-only by every particle: a Gaussian pyramid, first and
// second partial derivatives per level with a nonlinear normalisation, and
// summed-area tables that make region means O(1).
#pragma once

#include <algorithm>
#include <array>
#include <cstring>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

namespace vitruvian::imaging {

struct FeatureOptions {
  /// Pyramid levels, the first at full resolution, each half the last; in
  /// [1, 8]. 4 reaches limbs 8 times wider than the ridge cue's 4 px (a
  /// torso close to a 640x480 camera).
  int levels = 4;
  /// Normalisation n(d) = tanh(d / s) with s = edge_scale times the median
  /// absolute derivative of the level: weak texture edges are damped, strong
  /// edges saturate near 1 ("presence, not magnitude", 5.3.3). > 0,
  /// dimensionless.
  double edge_scale = 4.0;
  void check() const;
};

/// Channels of PyramidLevel::gradient and PyramidLevel::curvature.
enum GradientChannel { kDx = 0, kDy = 1 };
enum CurvatureChannel { kDxx = 0, kDxy = 1, kDyy = 2 };

struct PyramidLevel {
  double scale = 1.0;  ///< level size / image size (0.5^level)
  cv::Mat gray;        ///< CV_32F, [0, 1]
  /// Normalised first derivatives (dx, dy), CV_32FC2 in ]-1, 1[, and second
  /// derivatives (dxx, dxy, dyy, unused), CV_32FC4: interleaved, so that a
  /// cue's bilinear sample reads every derivative from the same cache lines
  /// (separate planes cost one cache miss per map and sample).
  cv::Mat gradient, curvature;
  /// One derivative as its own plane (for tests and figures).
  cv::Mat dx() const { return channel(gradient, kDx); }
  cv::Mat dy() const { return channel(gradient, kDy); }
  cv::Mat dxx() const { return channel(curvature, kDxx); }
  cv::Mat dxy() const { return channel(curvature, kDxy); }
  cv::Mat dyy() const { return channel(curvature, kDyy); }

 private:
  static cv::Mat channel(const cv::Mat& m, int c);
};

class FeatureMaps {
 public:
  FeatureMaps() = default;
  /// From a BGR 8-bit frame.
  FeatureMaps(const cv::Mat& bgr, const FeatureOptions& options = {});
  /// Recomputes every map for a new frame, reusing the buffers of the last
  /// one (a tracker calls this per frame: fresh buffers cost page faults).
  void compute(const cv::Mat& bgr, const FeatureOptions& options = {});
  /// The same within `roi` of the frame only (a tracker's: where the person
  /// can be this frame), at a cost that follows the region's size, not the
  /// frame's. The maps keep the frame's size and read zero (no edge, no
  /// ridge) outside the region, which is grown to whole blocks of the
  /// coarsest level, at least kMinRegion px wide and high; the derivatives'
  /// normalisation (FeatureOptions::edge_scale) takes the region's median.
  /// An empty roi, or one covering more than half the frame, computes all.
  void compute(const cv::Mat& bgr, const FeatureOptions& options, cv::Rect roi);
  static constexpr int kMinRegion = 128;
  /// The region compute(bgr, options, roi) works in for a frame of `size`:
  /// `roi` grown and aligned, or the whole frame.
  static cv::Rect aligned_region(const cv::Size& size, cv::Rect roi, const FeatureOptions& options);
  /// Where the maps hold the frame's features: the whole frame, or the
  /// region of the last compute(bgr, options, roi).
  const cv::Rect& region() const { return region_; }

  int levels() const { return static_cast<int>(levels_.size()); }
  const PyramidLevel& level(int i) const { return levels_.at(static_cast<std::size_t>(i)); }
  const cv::Mat& color() const { return color_; }
  int width() const { return color_.cols; }
  int height() const { return color_.rows; }

  /// Bilinear sample of a CV_32F map at (x, y) in the map's own pixels,
  /// clamped to the border.
  static float sample(const cv::Mat& map, double x, double y) {
    return sample_channels<1>(map, x, y)[0];
  }
  /// The same for every channel of a CV_32FC(N) map.
  template <int N>
  static std::array<float, N> sample_channels(const cv::Mat& map, double x, double y) {
    const double fx = std::clamp(x, 0.0, map.cols - 1.001);
    const double fy = std::clamp(y, 0.0, map.rows - 1.001);
    const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
    const float ax = static_cast<float>(fx - x0), ay = static_cast<float>(fy - y0);
    const float* r0 = map.ptr<float>(y0) + N * x0;
    const float* r1 = map.ptr<float>(y0 + 1) + N * x0;
    std::array<float, N> out;
    if constexpr (N == 4) {
      // The four channels as one vector (SSE2 / NEON): the ridge cue's
      // curvature samples, the likelihood's most frequent read.
      typedef float V __attribute__((vector_size(16)));
      V a, b, c, d;
      std::memcpy(&a, r0, sizeof a);
      std::memcpy(&b, r0 + N, sizeof b);
      std::memcpy(&c, r1, sizeof c);
      std::memcpy(&d, r1 + N, sizeof d);
      const V v = (1 - ay) * ((1 - ax) * a + ax * b) + ay * ((1 - ax) * c + ax * d);
      std::memcpy(out.data(), &v, sizeof v);
    } else {
      for (int c = 0; c < N; ++c)
        out[static_cast<std::size_t>(c)] = (1 - ay) * ((1 - ax) * r0[c] + ax * r0[N + c]) +
                                           ay * ((1 - ax) * r1[c] + ax * r1[N + c]);
    }
    return out;
  }
  /// Mean BGR colour of the axis-aligned box [x0, x1) x [y0, y1) (full resolution).
  cv::Vec3d mean_color(int x0, int y0, int x1, int y1) const;

  /// The level, fractional in [0, levels() - 1], at whose resolution a
  /// structure `width_px` wide (at full resolution) is about `target_px`
  /// wide: log2(width / target) (the ridge cue's pyramid level, 5.3.3).
  double level_position(double width_px, double target_px = 6.0) const;

 private:
  cv::Mat color_;
  cv::Mat color_integral_;  ///< CV_32SC3, of the region
  cv::Rect region_;         ///< see region()
  /// The region's maps, computed as a frame of their own and copied into
  /// the frame-sized ones (shared: FeatureMaps stays copyable).
  std::shared_ptr<FeatureMaps> crop_;
  std::vector<PyramidLevel> levels_;
  cv::Mat gray_u8_, gray_;  ///< scratch, kept between frames
  /// Raw derivatives per level, kept between frames (new buffers of a
  /// megabyte cost page faults that took longer than the filtering).
  std::vector<std::array<cv::Mat, 5>> raw_;
};

/// s = edge_scale times the median absolute value of d (at least 1e-3).
double derivative_scale(const cv::Mat& d, double edge_scale);
/// tanh(d / s) with s from the median absolute value of d (see FeatureOptions).
cv::Mat normalize_derivative(const cv::Mat& d, double edge_scale);
/// The same into channel `channel` of `out`, a CV_32FC(n) map of d's size.
void normalize_derivative(const cv::Mat& d, double edge_scale, cv::Mat& out, int channel);
/// dst[x * stride] = tanh(src[x] * inv) for x < n, on vectors of floats
/// (within 2e-7 of tanh): with `vectors_256` the AVX2 + FMA build where the
/// processor has it (core/cpu.hpp), else the portable one.
void tanh_scaled(const float* src, float inv, int n, float* dst, int stride,
                 bool vectors_256 = true);

}  // namespace vitruvian::imaging
