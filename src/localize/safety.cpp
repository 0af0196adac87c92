#include "localize/safety.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace vitruvian::localize {

const char* to_string(SafetyState s) {
  switch (s) {
    case SafetyState::kOk:
      return "OK";
    case SafetyState::kWarn:
      return "WARN";
    case SafetyState::kStop:
      return "STOP";
  }
  return "?";
}

double SafetyZone::distance(const Eigen::Vector2d& p) const {
  if (radius > 0) return std::max(0.0, (p - centre).norm() - radius);
  // Even-odd inside test, else the distance to the nearest edge.
  bool inside = false;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
    const Eigen::Vector2d ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / std::max(1e-12, ab.squaredNorm()), 0.0, 1.0);
    best = std::min(best, (a + t * ab - p).norm());
  }
  return inside ? 0.0 : best;
}

void SafetyOptions::check() const {
  require(horizon_s >= 0, "safety.horizon_s", "must be >= 0");
  require(step_s > 0, "safety.step_s", "must be positive");
  require(stop_horizon_s >= 0 && stop_horizon_s <= horizon_s, "safety.stop_horizon_s",
          "must be in [0, horizon_s]");
  for (const auto& z : zones) {
    const std::string name = "safety.zones." + z.name;
    require(z.radius > 0 || z.polygon.size() >= 3, name.c_str(),
            "needs a radius > 0 or a polygon of at least 3 corners");
  }
}

SafetyVerdict assess_safety(const std::vector<TrackedObject>& objects, const SafetyOptions& o) {
  SafetyVerdict verdict;
  const int steps = static_cast<int>(std::ceil(o.horizon_s / o.step_s));
  for (const auto& obj : objects) {
    const Eigen::Vector2d p = obj.position, v = obj.cylinder.velocity();
    // The object's reach: its cylinder, or its hull where that reaches further.
    double reach = obj.cylinder.r;
    for (const auto& h : obj.hull) reach = std::max(reach, (h - p).norm());
    bool ignored = false;
    for (const auto& z : o.zones) ignored |= z.level == ZoneLevel::kIgnore && z.distance(p) == 0.0;
    if (ignored) continue;
    for (const auto& z : o.zones) {
      if (z.level == ZoneLevel::kIgnore) continue;
      const SafetyState zone_state =
          z.level == ZoneLevel::kStop ? SafetyState::kStop : SafetyState::kWarn;
      for (int k = 0; k <= steps; ++k) {
        const double t = std::min(o.horizon_s, k * o.step_s);
        if (z.distance(p + t * v) > reach) continue;
        const SafetyState level = t <= o.stop_horizon_s ? zone_state : SafetyState::kWarn;
        const bool worse =
            level > verdict.state || (level == verdict.state && t < verdict.time_to_contact);
        if (worse) {
          verdict.state = level;
          verdict.object_id = obj.id;
          verdict.zone = z.name;
          verdict.time_to_contact = t;
        }
        break;
      }
    }
  }
  return verdict;
}

}  // namespace vitruvian::localize
