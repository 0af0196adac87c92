// Internal to evaluation (its benchmark suites).
// Benchmark functions and synthetic problems for the optimization engines.
#pragma once

#include <vector>

#include "optim/types.hpp"

namespace vitruvian::evaluation {

/// Levy No. 5 (Eq. 6.11).
double levy5(double x1, double x2);
/// The scaled fitness f_sc = -f + 220 (Eq. 6.12); maximum 396.14 near (-1.31, -1.42)
/// in [-2, 2]^2.
double levy5_scaled(double x1, double x2);
constexpr double kLevy5Maximum = 396.14;

/// A Gaussian mixture with isotropic components (for mean-shift mode finding).
struct GaussianMixture {
  std::vector<Eigen::VectorXd> means;
  std::vector<double> weights;  ///< sum to one
  double sigma = 1.0;
  /// Components placed uniformly in [-extent, extent]^dims, at least
  /// min_separation apart; weights uniform in [0.5, 1.5], normalised.
  static GaussianMixture random(int dims, int components, double extent, double min_separation,
                                std::uint64_t seed);
  /// `count` samples, each component contributing in proportion to its weight.
  optim::StateMatrix sample(int count, std::uint64_t seed) const;
};

/// The synthetic 14-D tracking problem of `bench optim` (kpf_vs_pf): a true
/// state moving smoothly through the box [-pi, pi]^D, observed through a
/// multimodal likelihood with false peaks that travel alongside it.
struct MultimodalTrack {
  int dims = 14;
  int frames = 60;
  double peak_sigma = 0.12;  ///< width of every peak, per dimension
  double speed = 0.04;       ///< amplitude of the per-frame motion per dimension
  std::vector<double> false_peak_heights{0.7, 0.5};
  std::vector<Eigen::VectorXd> false_peak_offsets;  ///< one per false peak
  std::uint64_t seed = 1;

  explicit MultimodalTrack(int dims = 14, std::uint64_t seed = 1);
  Eigen::VectorXd truth(int frame) const;
  /// Likelihood of a batch of states at `frame`.
  void likelihood(int frame, optim::ConstStatesRef states, optim::VectorRef out) const;

 private:
  std::vector<double> phase_, freq_;
};

}  // namespace vitruvian::evaluation
