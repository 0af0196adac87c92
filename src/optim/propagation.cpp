#include "optim/propagation.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>

#include "core/error.hpp"

namespace vitruvian::optim {

GaussianNoiseModel::GaussianNoiseModel(Eigen::VectorXd sigma) : sigma_(std::move(sigma)) {
  for (Eigen::Index j = 0; j < sigma_.size(); ++j)
    require(sigma_[j] >= 0.0 && std::isfinite(sigma_[j]), "sigma", "must be finite and >= 0");
}

void GaussianNoiseModel::propagate(StateRef state, std::size_t, Rng& rng) const {
  for (Eigen::Index j = 0; j < state.size(); ++j) state[j] += sigma_[j] * rng.normal();
}

double GaussianNoiseModel::density(ConstStateRef x, ConstStateRef prev) const {
  double e = 0.0;
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    if (sigma_[j] == 0.0) {
      if (x[j] != prev[j]) return 0.0;
      continue;
    }
    const double z = (x[j] - prev[j]) / sigma_[j];
    e += z * z;
  }
  return std::exp(-0.5 * e);
}

UniformNoiseModel::UniformNoiseModel(Eigen::VectorXd half_width)
    : half_width_(std::move(half_width)) {
  for (Eigen::Index j = 0; j < half_width_.size(); ++j)
    require(half_width_[j] >= 0.0 && std::isfinite(half_width_[j]), "half_width",
            "must be finite and >= 0");
}

void UniformNoiseModel::propagate(StateRef state, std::size_t, Rng& rng) const {
  for (Eigen::Index j = 0; j < state.size(); ++j)
    state[j] += half_width_[j] * (2.0 * rng.uniform() - 1.0);
}

double UniformNoiseModel::density(ConstStateRef x, ConstStateRef prev) const {
  for (Eigen::Index j = 0; j < x.size(); ++j)
    if (std::abs(x[j] - prev[j]) > half_width_[j]) return 0.0;
  return 1.0;
}

LinearGaussianModel::LinearGaussianModel(Eigen::MatrixXd transition, Eigen::MatrixXd covariance)
    : a_(std::move(transition)) {
  Eigen::LLT<Eigen::MatrixXd> llt(covariance);
  if (llt.info() != Eigen::Success)
    throw OptionError("covariance", "must be symmetric positive definite");
  chol_ = llt.matrixL();
  inv_cov_ = covariance.inverse();
}

void LinearGaussianModel::propagate(StateRef state, std::size_t, Rng& rng) const {
  Eigen::VectorXd z(state.size());
  for (Eigen::Index j = 0; j < z.size(); ++j) z[j] = rng.normal();
  const Eigen::VectorXd next = a_ * state.transpose() + chol_ * z;
  state = next.transpose();
}

double LinearGaussianModel::density(ConstStateRef x, ConstStateRef prev) const {
  const Eigen::VectorXd d = x.transpose() - a_ * prev.transpose();
  return std::exp(-0.5 * d.dot(inv_cov_ * d));
}

Proposal uniform_proposal(Bounds bounds) {
  return [b = std::move(bounds)](StateRef state, Rng& rng) {
    for (Eigen::Index j = 0; j < state.size(); ++j) state[j] = rng.uniform(b.lower[j], b.upper[j]);
  };
}

}  // namespace vitruvian::optim
