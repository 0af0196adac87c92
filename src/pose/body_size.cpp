#include "pose/body_size.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace vitruvian::pose {

void BodySizeOptions::check() const {
  require(frames >= 0 && frames <= 100000, "size.frames", "must lie in [0, 100000]");
  require(every >= 1 && every <= 1000, "size.every", "must lie in [1, 1000]");
  require(max_change > 0 && max_change <= 0.5, "size.max_change", "must lie in ]0, 0.5]");
  require(prior_sigma > 0 && prior_sigma <= 10, "size.prior_sigma", "must lie in ]0, 10]");
  require(step > 0 && step <= 1, "size.step", "must lie in ]0, 1]");
  require(search_step > 0 && search_step <= 0.2, "size.search_step", "must lie in ]0, 0.2]");
  require(search_range >= search_step && search_range <= 0.5, "size.search_range",
          "must lie in [size.search_step, 0.5]");
  require(passes >= 1 && passes <= 10, "size.passes", "must lie in [1, 10]");
}

namespace {

Eigen::Vector4d as_vector(const body::Proportions& p) {
  return {p.shoulder_width, p.torso_height, p.upper_arm, p.forearm};
}
body::Proportions as_proportions(const Eigen::Ref<const Eigen::VectorXd>& x) {
  return {x[0], x[1], x[2], x[3]};
}
}  // namespace

body::Proportions blend(const body::Proportions& a, const body::Proportions& b, double t) {
  return as_proportions(as_vector(a) + t * (as_vector(b) - as_vector(a)));
}

BodySizeFit fit_body_size(PoseLikelihood& likelihood, const body::BodyModel& start,
                          const body::Proportions& from, const body::State& pose,
                          const BodySizeOptions& o) {
  const body::BodyModel kept = likelihood.model();
  BodySizeFit fit;
  // -log L of the pose under the start's model with proportions x, plus the
  // prior that holds each factor near the start's (1).
  const auto cost = [&](const Eigen::Ref<const Eigen::VectorXd>& x) {
    likelihood.set_model(start.with_proportions(as_proportions(x)));
    const double log_l = likelihood.log_likelihood(pose);
    const double prior = 0.5 * ((x.array() - 1.0) / o.prior_sigma).square().sum();
    return std::isfinite(log_l) ? -log_l + prior : 1e300;
  };
  // Coordinate search on a grid, factor by factor (the likelihood's edges
  // make the surface rough at the scale of a few per cent: a simplex stops
  // in the first dent), `passes` times over the four factors.
  Eigen::VectorXd x = as_vector(from).cwiseMax(1.0 - o.max_change).cwiseMin(1.0 + o.max_change);
  const double before = cost(x);
  double best = before;
  int evaluations = 1;
  const int half = std::max(1, static_cast<int>(std::lround(o.search_range / o.search_step)));
  for (int pass = 0; pass < o.passes; ++pass)
    for (int k = 0; k < 4; ++k) {
      const double centre = x[k];
      for (int g = -half; g <= half; ++g) {
        if (g == 0) continue;
        Eigen::VectorXd y = x;
        y[k] = centre + g * o.search_step;
        if (y[k] < 1.0 - o.max_change || y[k] > 1.0 + o.max_change) continue;
        const double c = cost(y);
        ++evaluations;
        if (c < best) {
          best = c;
          x = y;
        }
      }
    }
  likelihood.set_model(kept);
  fit.proportions = as_proportions(x);
  fit.log_likelihood_before = -before;
  fit.log_likelihood_after = -best;
  fit.evaluations = evaluations;
  return fit;
}

}  // namespace vitruvian::pose
