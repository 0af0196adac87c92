#include "localize/footprint.hpp"

#include <algorithm>
#include <cmath>

namespace vitruvian::localize {

namespace {
/// Linearly interpolated quantile of v (reordered).
double quantile(std::vector<double>& v, double q) {
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(at), hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (at - static_cast<double>(lo));
}
}  // namespace

Footprint footprint(const std::vector<Eigen::Vector2d>& points,
                    const std::optional<Eigen::Vector2d>& sensor, const FootprintOptions& o) {
  if (points.empty()) return {};
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  double spread = 0;
  for (const auto& p : points) spread += (p - mean).squaredNorm();
  const Footprint fallback{mean, std::sqrt(2.0 * spread / static_cast<double>(points.size()))};
  if (!sensor || static_cast<int>(points.size()) < o.min_points) return fallback;
  const Eigen::Vector2d sight = mean - *sensor;
  if (sight.norm() < o.min_range) return fallback;
  // a: along the line of sight (away from the sensor), s: across it.
  const Eigen::Vector2d u = sight.normalized(), n(-u.y(), u.x());
  std::vector<double> a, s;
  a.reserve(points.size());
  s.reserve(points.size());
  for (const auto& p : points) {
    a.push_back((p - mean).dot(u));
    s.push_back((p - mean).dot(n));
  }
  std::vector<double> sorted_s = s;
  const double s_lo = quantile(sorted_s, o.width_quantile),
               s_hi = quantile(sorted_s, 1.0 - o.width_quantile);
  // The width as if the points spread evenly across it (as a side view's do:
  // uniform in the image across the silhouette).
  const double r = 0.5 * (s_hi - s_lo) / (1.0 - 2.0 * o.width_quantile),
               s_mid = 0.5 * (s_lo + s_hi);
  if (!(r > 0)) return fallback;
  std::vector<double> centres;
  std::vector<double> slice;
  for (int k = 0; k < o.slices; ++k) {
    const double lo = s_lo + (s_hi - s_lo) * k / o.slices,
                 hi = s_lo + (s_hi - s_lo) * (k + 1) / o.slices, sk = 0.5 * (lo + hi);
    // Near the sides the edge's depth changes fast with s: the middle slices only.
    if (std::abs(sk - s_mid) > 0.7 * r) continue;
    slice.clear();
    for (std::size_t i = 0; i < a.size(); ++i)
      if (s[i] >= lo && s[i] < hi) slice.push_back(a[i]);
    if (slice.size() < 5) continue;
    const double ds = sk - s_mid;
    centres.push_back(quantile(slice, o.near_quantile) + std::sqrt(r * r - ds * ds));
  }
  if (centres.empty()) return fallback;
  const double along = quantile(centres, 0.5);
  return {mean + along * u + s_mid * n, r};
}

}  // namespace vitruvian::localize
