// The cylinder as a weak object model (thesis 4.4.2, Fig. 4.7) and its
// observation rho, the quality of grouping clusters into one object (Eq. 4.7-4.10).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "localize/clustering.hpp"

namespace vitruvian::localize {

/// a = [x y v_theta v_r r]: ground position (m), direction of movement
/// (rad), speed (m/s), radius (m).
struct CylinderHypothesis {
  double x = 0, y = 0, v_theta = 0, v_r = 0, r = 0.3;
  Eigen::Vector2d position() const { return {x, y}; }
  Eigen::Vector2d velocity() const { return {v_r * std::cos(v_theta), v_r * std::sin(v_theta)}; }
  /// The filters' state: [x y vx vy r] (Cartesian velocity: no angle wrap, no
  /// undefined direction at rest).
  Eigen::Matrix<double, 5, 1> state() const;
  static CylinderHypothesis from_state(const Eigen::Ref<const Eigen::VectorXd>& s);
};

/// Kernel widths of Eq. 4.8-4.10 (thesis 6.1 values as defaults).
struct CylinderKernels {
  double h_r_max = 1.88;
  double h_r_min = 0.135;
  double h_d = 0.113;
  double h_v = 0.188;
  bool use_velocity = true;  ///< off: K_v = 1 (Table 6.1, "without velocity")
  void check() const;
};

/// How well cluster c fits the cylinder's centre and velocity: K_d(l, s)
/// K_v(l, s) (Eq. 4.9, 4.10), without its weight and whether it is inside.
double cluster_fit(const Eigen::Ref<const Eigen::VectorXd>& state, const Cluster& c,
                   const CylinderKernels& kernels);

/// Eq. 4.7: K_r(s) sum over the clusters l inside the cylinder of
/// w_l K_d(l, s) K_v(l, s), weighed by each cluster's weight w_l (4.4.1). A
/// cluster without a measured velocity has K_v = 1. State as in state().
double cylinder_rho(const Eigen::Ref<const Eigen::VectorXd>& state,
                    const std::vector<Cluster>& clusters, const CylinderKernels& kernels);

/// Whether cluster c belongs to the cylinder: inside it and, with
/// velocities, K_v >= min_kv (Eq. 4.10).
bool cylinder_contains(const Eigen::Ref<const Eigen::VectorXd>& state, const Cluster& c,
                       const CylinderKernels& kernels, double min_kv = 0.5);

}  // namespace vitruvian::localize
