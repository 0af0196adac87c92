// The prior density of Eq. 3.31 for a propagation model that mixes random
// noise with drifts (the pose tracker's mixed motion models, 5.4.3): each
// predecessor p_l of weight w_l moves by noise alone with the noise's share,
// and by drift v_k plus Gaussian noise of width sigma with drift k's share:
//
//   prior(x) = sum_l w_l [ s_0 K(x - p_l) + sum_k s_k N(x; p_l + v_k, diag(sigma^2)) ]
//
// with K the uniform box of half-width `noise` (Eq. 5.28) or the Gaussian of
// standard deviation `noise` (Eq. 5.27). Summed over every pair (state,
// predecessor) block by block, skipping pairs of blocks beyond the kernels'
// reach: the same sum as pair by pair up to the pair sums' float distances
// (1e-6 relative), at a cost that falls as the sets gather at their modes.
#pragma once

#include <vector>

#include "optim/parallel.hpp"
#include "optim/types.hpp"

namespace vitruvian::optim {

struct DriftMixture {
  /// The noise: a uniform box of half-width `noise` (Eq. 5.28), else a
  /// Gaussian of standard deviation `noise` (Eq. 5.27); per dimension, > 0.
  bool uniform_noise = true;
  Eigen::VectorXd noise;
  double noise_share = 1.0;  ///< s_0
  /// The drifts' Gaussian width per dimension (> 0), and each drift with its
  /// share s_k (the shares of noise and drifts summing to 1).
  Eigen::VectorXd sigma;
  struct Drift {
    double share;
    Eigen::VectorXd v;
  };
  std::vector<Drift> drifts;
};

/// out[i] = prior(x_i) above, for the states x (rows) and the predecessors
/// `prev` (rows) of weights w.
void drift_mixture_density(const DriftMixture& mixture, ConstStatesRef x, ConstStatesRef prev,
                           ConstVectorRef w, VectorRef out, ThreadPool& pool);

}  // namespace vitruvian::optim
