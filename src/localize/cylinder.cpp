#include "localize/cylinder.hpp"

#include <cmath>

#include "core/error.hpp"

namespace vitruvian::localize {

Eigen::Matrix<double, 5, 1> CylinderHypothesis::state() const {
  const Eigen::Vector2d v = velocity();
  Eigen::Matrix<double, 5, 1> s;
  s << x, y, v.x(), v.y(), r;
  return s;
}

CylinderHypothesis CylinderHypothesis::from_state(const Eigen::Ref<const Eigen::VectorXd>& s) {
  CylinderHypothesis c;
  c.x = s[0];
  c.y = s[1];
  c.v_r = std::hypot(s[2], s[3]);
  c.v_theta = c.v_r > 0 ? std::atan2(s[3], s[2]) : 0.0;
  c.r = s[4];
  return c;
}

void CylinderKernels::check() const {
  require(h_r_min > 0, "cylinder.h_r_min", "must be positive");
  require(h_r_max > h_r_min, "cylinder.h_r_max", "must exceed h_r_min");
  require(h_d > 0, "cylinder.h_d", "must be positive");
  require(h_v > 0, "cylinder.h_v", "must be positive");
}

namespace {
inline double k_v(const Eigen::Ref<const Eigen::VectorXd>& s, const Cluster& c,
                  const CylinderKernels& k) {
  if (!k.use_velocity || !c.has_velocity) return 1.0;
  const double dvx = c.velocity.x() - s[2], dvy = c.velocity.y() - s[3];
  return std::exp(-(dvx * dvx + dvy * dvy) / (2 * k.h_v * k.h_v));  // Eq. 4.10
}
}  // namespace

double cluster_fit(const Eigen::Ref<const Eigen::VectorXd>& s, const Cluster& c,
                   const CylinderKernels& k) {
  const double d2 = (c.centroid - s.head<2>()).squaredNorm();
  return std::exp(-d2 / (2 * k.h_d * k.h_d)) * k_v(s, c, k);  // Eq. 4.9, 4.10
}

double cylinder_rho(const Eigen::Ref<const Eigen::VectorXd>& s,
                    const std::vector<Cluster>& clusters, const CylinderKernels& k) {
  const double r = s[4];
  if (!(r > 0)) return 0.0;
  const double r2 = r * r;
  // Eq. 4.8: keeps the radius in a realistic range.
  const double kr =
      std::exp(-r2 / (2 * k.h_r_max * k.h_r_max)) - std::exp(-r2 / (2 * k.h_r_min * k.h_r_min));
  double sum = 0;
  for (const Cluster& c : clusters) {
    const double dx = c.centroid.x() - s[0], dy = c.centroid.y() - s[1];
    const double d2 = dx * dx + dy * dy;
    if (d2 > r2) continue;  // l in s: inside the cylinder
    sum += c.weight * cluster_fit(s, c, k);
  }
  return kr * sum;  // Eq. 4.7
}

bool cylinder_contains(const Eigen::Ref<const Eigen::VectorXd>& s, const Cluster& c,
                       const CylinderKernels& k, double min_kv) {
  const double dx = c.centroid.x() - s[0], dy = c.centroid.y() - s[1];
  return dx * dx + dy * dy <= s[4] * s[4] && k_v(s, c, k) >= min_kv;
}

}  // namespace vitruvian::localize
