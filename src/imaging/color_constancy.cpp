#include "imaging/color_constancy.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace vitruvian::imaging {

namespace {

/// Mean colour (B, G, R) of the border band of width `border` (share of the size).
cv::Vec3d border_mean(const cv::Mat& frame, double border) {
  const int bw = std::max(1, static_cast<int>(std::lround(border * frame.cols)));
  const int bh = std::max(1, static_cast<int>(std::lround(border * frame.rows)));
  // Top and bottom bands over the full width, left and right between them.
  const cv::Rect bands[4] = {{0, 0, frame.cols, bh},
                             {0, frame.rows - bh, frame.cols, bh},
                             {0, bh, bw, frame.rows - 2 * bh},
                             {frame.cols - bw, bh, bw, frame.rows - 2 * bh}};
  cv::Vec3d sum(0, 0, 0);
  double pixels = 0;
  for (const cv::Rect& r : bands) {
    if (r.area() <= 0) continue;
    const cv::Scalar m = cv::mean(frame(r));
    for (int c = 0; c < 3; ++c) sum[c] += m[c] * r.area();
    pixels += r.area();
  }
  return pixels > 0 ? sum / pixels : cv::Vec3d(0, 0, 0);
}

}  // namespace

void ColorConstancyOptions::check() const {
  require(border > 0 && border < 0.5, "features.constancy_border", "must lie in ]0, 0.5[");
  require(max_gain >= 1, "features.constancy_max_gain", "must be >= 1");
}

ColorConstancy::ColorConstancy(ColorConstancyOptions options)
    : options_((options.check(), options)) {}

void ColorConstancy::set_reference(const cv::Mat& frame) {
  if (!options_.enabled || frame.empty() || frame.type() != CV_8UC3) return;
  reference_ = border_mean(frame, options_.border);
  has_reference_ = true;
}

cv::Vec3d ColorConstancy::gains(const cv::Mat& frame) const {
  cv::Vec3d g(1, 1, 1);
  if (!options_.enabled || !has_reference_ || frame.empty() || frame.type() != CV_8UC3) return g;
  const cv::Vec3d now = border_mean(frame, options_.border);
  for (int c = 0; c < 3; ++c) {
    // A channel dark in either frame (a black border) tells nothing.
    if (now[c] < 8.0 || reference_[c] < 8.0) continue;
    g[c] = std::clamp(reference_[c] / now[c], 1.0 / options_.max_gain, options_.max_gain);
  }
  return g;
}

cv::Mat ColorConstancy::apply(const cv::Mat& frame, cv::Vec3d* used) const {
  const cv::Vec3d g = gains(frame);
  if (used) *used = g;
  if (std::abs(g[0] - 1) < 0.005 && std::abs(g[1] - 1) < 0.005 && std::abs(g[2] - 1) < 0.005)
    return frame;
  cv::Mat out;
  cv::multiply(frame, cv::Scalar(g[0], g[1], g[2]), out);  // saturating, per channel
  return out;
}

}  // namespace vitruvian::imaging
