#include "depth/ground.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace vitruvian::depth {

void GroundSearchOptions::check() const {
  require(frames >= 1, "ground_search.frames", "must be >= 1");
  require(points_per_frame >= 100, "ground_search.points_per_frame", "must be >= 100");
  ransac.check();
}

GroundSearch::GroundSearch(GroundSearchOptions options) : options_(std::move(options)) {
  options_.check();
}

std::optional<GroundEstimate> GroundSearch::add(const PointCloud& cloud) {
  if (done()) return last_;
  ++frames_;
  const std::size_t step =
      std::max<std::size_t>(1, cloud.size() / static_cast<std::size_t>(options_.points_per_frame));
  for (std::size_t i = 0; i < cloud.size(); i += step) pool_.push_back(cloud[i]);
  try {
    GroundEstimate e;
    e.plane = estimate_ground(pool_, options_.ransac, &e.inlier_share);
    e.points = static_cast<long>(pool_.size());
    e.frames = frames_;
    last_ = e;
  } catch (const Error& e) {
    if (frames_ >= options_.frames)
      throw Error(std::string(e.what()) + " in the first " + std::to_string(frames_) + " frames");
    return std::nullopt;
  }
  if (done()) PointCloud().swap(pool_);
  return last_;
}

DisparityRange band_disparity_range(const StereoRig& rig, const GroundPlane& g, double min_h,
                                    double max_h, int cap, int margin) {
  const cv::Size size = rig.rectified_size();
  const double fb = rig.focal() * rig.baseline(), h = g.translation.z();
  const double inf = std::numeric_limits<double>::infinity();
  double d_lo = inf, d_hi = 0;
  for (int v = 0; v < size.height + 7; v += 8)
    for (int u = 0; u < size.width + 7; u += 8) {
      const double uu = std::min(u, size.width - 1), vv = std::min(v, size.height - 1);
      // The ray at camera depth t: height h + t * rise.
      const Eigen::Vector3d ray((uu - rig.cx()) / rig.focal(), (vv - rig.cy()) / rig.focal(), 1.0);
      const double rise = (g.rotation * ray).z();
      // Depths t >= 0 at which the ray lies in the band [min_h, max_h].
      double t0 = 0, t1 = inf;
      if (std::abs(rise) < 1e-9) {
        if (h < min_h || h > max_h) continue;
      } else {
        double a = (min_h - h) / rise, b = (max_h - h) / rise;
        if (a > b) std::swap(a, b);
        t0 = std::max(0.0, a);
        t1 = b;
        if (t1 <= 0) continue;
      }
      d_lo = std::min(d_lo, std::isfinite(t1) ? fb / t1 : 0.0);
      d_hi = std::max(d_hi, t0 > 0 ? fb / t0 : inf);
    }
  DisparityRange r;
  if (!std::isfinite(d_lo)) {  // the band is nowhere in view
    r.lo = 0;
    r.hi = cap;
    return r;
  }
  r.lo = std::max(0, static_cast<int>(std::floor(d_lo)) - margin);
  r.hi = static_cast<int>(std::min<double>(cap, std::ceil(d_hi) + margin + 1));
  r.hi = std::max(r.hi, r.lo + 16);
  return r;
}

}  // namespace vitruvian::depth
