// Selection step of particle filters and genetic algorithms (3.3.1, 3.3.3):
// draw M indices from normalised weights.
#pragma once

#include <string>
#include <vector>

#include "optim/random.hpp"
#include "optim/types.hpp"

namespace vitruvian::optim {

enum class ResamplingScheme {
  kMultinomial,  ///< roulette wheel / Monte Carlo sampling, Eq. 3.23
  kSystematic,   ///< one offset, M equidistant pointers (= stochastic universal sampling)
  kStratified,   ///< one uniform draw inside each of M equal strata
  kResidual,     ///< floor(M w) copies, the rest multinomial on the residuals
};

const char* to_string(ResamplingScheme scheme);
ResamplingScheme parse_resampling_scheme(const std::string& name, const char* option);

/// M indices into weights (which must be >= 0 with a positive sum; they need
/// not be normalised). Indices come out in ascending order for every scheme
/// but multinomial.
std::vector<int> resample(ConstVectorRef weights, int count, ResamplingScheme scheme, Rng& rng);

/// Effective sample size 1 / sum(w_n^2) of normalised weights.
double effective_sample_size(ConstVectorRef weights);

/// Scales weights to sum to one; returns false (and sets them uniform) when
/// their sum is zero.
bool normalize_weights(VectorRef weights);

}  // namespace vitruvian::optim
