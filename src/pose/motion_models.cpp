#include "pose/motion_models.hpp"

#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "optim/kernels.hpp"
#include "optim/mean_shift.hpp"

namespace vitruvian::pose {

MixedMotionModel::MixedMotionModel(Eigen::VectorXd b, double noise_scale, double alpha,
                                   double velocity_sigma, double min_share)
    : half_width_(b * noise_scale),
      sigma_(b * velocity_sigma),
      velocity_(Eigen::VectorXd::Zero(b.size())),
      alpha_(alpha),
      min_share_(min_share) {
  require(alpha > 0 && alpha <= 1, "alpha", "must lie in ]0, 1]");
  require(min_share >= 0 && min_share <= 0.5, "min_share", "must lie in [0, 0.5]");
}

void MixedMotionModel::propagate(optim::StateRef s, std::size_t index, optim::Rng& rng) const {
  const bool by_velocity = rng.uniform() < velocity_share_;
  if (index < drawn_by_velocity_.size()) drawn_by_velocity_[index] = by_velocity;
  if (by_velocity) {
    for (Eigen::Index j = 0; j < s.size(); ++j)
      s[j] += velocity_[j] + sigma_[j] * rng.normal();  // Eq. 5.29, 5.27
  } else {
    for (Eigen::Index j = 0; j < s.size(); ++j)
      s[j] += half_width_[j] * (2 * rng.uniform() - 1);  // Eq. 5.28
  }
}

double MixedMotionModel::density(optim::ConstStateRef x, optim::ConstStateRef prev) const {
  // Normalised densities: the two models are mixed by their shares.
  double uni = 1.0, gauss = 1.0;
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    const double d = x[j] - prev[j];
    uni *= std::abs(d) <= half_width_[j] ? 1.0 / (2 * half_width_[j]) : 0.0;
    const double z = (d - velocity_[j]) / sigma_[j];
    gauss *= std::exp(-0.5 * z * z) / (std::sqrt(2 * std::numbers::pi) * sigma_[j]);
  }
  return (1 - velocity_share_) * uni + velocity_share_ * gauss;
}

void MixedMotionModel::prior_density(optim::ConstStatesRef x, optim::ConstStatesRef prev,
                                     optim::ConstVectorRef w, optim::VectorRef out,
                                     optim::ThreadPool& pool) const {
  // Uniform part: box test against every predecessor.
  const Eigen::MatrixXd pt = prev.transpose();
  const double box = 1.0 / (2 * half_width_).prod();
  Eigen::VectorXd uni(x.rows());
  pool.parallel_for(static_cast<std::size_t>(x.rows()), 32, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const auto r = static_cast<Eigen::Index>(k);
      const Eigen::ArrayXXd excess =
          (pt.colwise() - x.row(r).transpose()).array().abs().colwise() - half_width_.array();
      uni[r] = box * (excess.colwise().maxCoeff() <= 0.0).cast<double>().matrix().dot(w);
    }
  });
  // Velocity part: a Gaussian kernel density around the predecessors moved by v.
  optim::StateMatrix moved = prev;
  moved.rowwise() += velocity_.transpose();
  Eigen::VectorXd gauss(x.rows());
  optim::kernel_density(optim::Kernel(optim::KernelType::kGaussian), moved, w, sigma_, x, gauss,
                        pool);
  out = (1 - velocity_share_) * uni + velocity_share_ * gauss;
}

void MixedMotionModel::update_velocity(const Eigen::VectorXd& estimate) {
  if (has_last_)
    velocity_ = alpha_ * (estimate - last_) + (1 - alpha_) * velocity_;  // Eq. 5.29, dt = one frame
  last_ = estimate;
  has_last_ = true;
}

void MixedMotionModel::update_shares(const Eigen::VectorXd& weights) {
  if (drawn_by_velocity_.size() != static_cast<std::size_t>(weights.size())) return;
  double mass = 0.0, total = weights.sum();
  for (Eigen::Index i = 0; i < weights.size(); ++i)
    if (drawn_by_velocity_[static_cast<std::size_t>(i)]) mass += weights[i];
  if (!(total > 0)) return;
  velocity_share_ = std::clamp(mass / total, min_share_, 1.0 - min_share_);
}

}  // namespace vitruvian::pose
