#include "optim/estimates.hpp"

#include <stdexcept>

namespace vitruvian::optim {

Eigen::VectorXd weighted_mean(ConstStatesRef states, ConstVectorRef weights) {
  const double s = weights.sum();
  if (!(s > 0.0)) return states.colwise().mean().transpose();
  return (weights.transpose() * states).transpose() / s;
}

Eigen::Index best_index(ConstVectorRef weights) {
  Eigen::Index best = 0;
  for (Eigen::Index i = 1; i < weights.size(); ++i)
    if (weights[i] > weights[best]) best = i;
  return best;
}

Eigen::VectorXd dominant_mode(ConstStatesRef states, ConstVectorRef weights,
                              ConstVectorRef window) {
  if (window.size() != states.cols())
    throw std::invalid_argument("dominant_mode: window and states differ in dimension");
  const Eigen::Index b = best_index(weights);
  const Eigen::RowVectorXd center = states.row(b);
  const Eigen::RowVectorXd inv = window.cwiseInverse().transpose();
  Eigen::RowVectorXd acc = Eigen::RowVectorXd::Zero(states.cols());
  double wsum = 0.0;
  for (Eigen::Index i = 0; i < states.rows(); ++i) {
    if ((states.row(i) - center).cwiseProduct(inv).squaredNorm() > 1.0) continue;
    acc += weights[i] * states.row(i);
    wsum += weights[i];
  }
  return wsum > 0.0 ? Eigen::VectorXd((acc / wsum).transpose())
                    : Eigen::VectorXd(center.transpose());
}

Estimates estimate(ConstStatesRef states, ConstVectorRef weights, ConstVectorRef window) {
  Estimates e;
  e.mean = weighted_mean(states, weights);
  const Eigen::Index b = best_index(weights);
  e.best = states.row(b).transpose();
  e.best_weight = weights[b];
  e.mode = dominant_mode(states, weights, window);
  return e;
}

}  // namespace vitruvian::optim
