// Point estimates from a weighted particle set (3.3.1, 5.4.2).
#pragma once

#include "optim/types.hpp"

namespace vitruvian::optim {

/// Weighted mean, Eq. 3.25.
Eigen::VectorXd weighted_mean(ConstStatesRef states, ConstVectorRef weights);
/// Index of the heaviest particle (the lowest index among ties).
Eigen::Index best_index(ConstVectorRef weights);
/// Dominant mode (5.4.2): weighted mean of the particles within the
/// ellipsoid ||(s - s_best) ./ window|| <= 1 around the heaviest particle.
Eigen::VectorXd dominant_mode(ConstStatesRef states, ConstVectorRef weights, ConstVectorRef window);

struct Estimates {
  Eigen::VectorXd mean;  ///< Eq. 3.25
  Eigen::VectorXd best;  ///< heaviest particle
  double best_weight = 0.0;
  Eigen::VectorXd mode;  ///< dominant mode around the best particle
};

Estimates estimate(ConstStatesRef states, ConstVectorRef weights, ConstVectorRef window);

}  // namespace vitruvian::optim
