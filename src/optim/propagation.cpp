#include "optim/propagation.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>

#include "core/error.hpp"
#include "optim/kernels.hpp"
#include "optim/mean_shift.hpp"

namespace vitruvian::optim {

void PropagationModel::prior_density(ConstStatesRef x, ConstStatesRef prev, ConstVectorRef prev_w,
                                     VectorRef out, ThreadPool& pool) const {
  pool.parallel_for(static_cast<std::size_t>(x.rows()), 16, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const auto r = static_cast<Eigen::Index>(k);
      double s = 0.0;
      for (Eigen::Index l = 0; l < prev.rows(); ++l)
        if (prev_w[l] > 0.0) s += density(x.row(r), prev.row(l)) * prev_w[l];
      out[r] = s;
    }
  });
}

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

void GaussianNoiseModel::prior_density(ConstStatesRef x, ConstStatesRef prev, ConstVectorRef prev_w,
                                       VectorRef out, ThreadPool& pool) const {
  if ((sigma_.array() <= 0.0).any())
    return PropagationModel::prior_density(x, prev, prev_w, out, pool);
  // sum_l w_l exp(-|(x - prev_l) ./ sigma|^2 / 2): a weighted Gaussian kernel density.
  kernel_density(Kernel(KernelType::kGaussian), prev, prev_w, sigma_, x, out, pool);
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

void UniformNoiseModel::prior_density(ConstStatesRef x, ConstStatesRef prev, ConstVectorRef prev_w,
                                      VectorRef out, ThreadPool& pool) const {
  // Column-major D x L copy: one vectorised box test per x against every prev.
  const Eigen::MatrixXd pt = prev.transpose();
  const Eigen::ArrayXd half = half_width_.array();
  pool.parallel_for(static_cast<std::size_t>(x.rows()), 32, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const auto r = static_cast<Eigen::Index>(k);
      const Eigen::VectorXd xr = x.row(r).transpose();
      // Inside the box of prev_l when no |x_j - prev_lj| exceeds half_j.
      const Eigen::ArrayXXd excess = (pt.colwise() - xr).array().abs().colwise() - half;
      const Eigen::RowVectorXd inside =
          (excess.colwise().maxCoeff() <= 0.0).cast<double>().matrix();
      out[r] = inside.dot(prev_w);
    }
  });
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
