// System (motion) models p(x_t | x_{t-1}) for the filters (Eq. 3.18) and the
// proposals that recovery particles are drawn from.
#pragma once

#include <cstddef>
#include <functional>

#include "optim/parallel.hpp"
#include "optim/random.hpp"
#include "optim/types.hpp"

namespace vitruvian::optim {

class PropagationModel {
 public:
  virtual ~PropagationModel() = default;
  /// Replaces state (a selected x_{t-1}) by a draw x_t ~ p(x_t | x_{t-1}).
  /// `index` is the particle's slot. Called concurrently for distinct particles.
  virtual void propagate(StateRef state, std::size_t index, Rng& rng) const = 0;
  /// Whether density() is available (the KPF then reweights with Eq. 3.31).
  virtual bool has_density() const { return false; }
  /// p(x | prev) up to a constant factor.
  virtual double density(ConstStateRef /*x*/, ConstStateRef /*prev*/) const { return 1.0; }
  /// The sample-based prior of Eq. 3.31 at every row of x:
  /// out[n] = sum_l density(x_n, prev_l) prev_w[l]. The default calls
  /// density() N x L times; models override it with a vectorised form.
  virtual void prior_density(ConstStatesRef x, ConstStatesRef prev, ConstVectorRef prev_w,
                             VectorRef out, ThreadPool& pool) const;
};

/// x_t = x_{t-1} + N(0, diag(sigma^2)).
class GaussianNoiseModel final : public PropagationModel {
 public:
  explicit GaussianNoiseModel(Eigen::VectorXd sigma);
  void propagate(StateRef state, std::size_t index, Rng& rng) const override;
  bool has_density() const override { return true; }
  double density(ConstStateRef x, ConstStateRef prev) const override;
  void prior_density(ConstStatesRef x, ConstStatesRef prev, ConstVectorRef prev_w, VectorRef out,
                     ThreadPool& pool) const override;
  const Eigen::VectorXd& sigma() const { return sigma_; }

 private:
  Eigen::VectorXd sigma_;
};

/// x_t = x_{t-1} + U(-half_width, +half_width), per dimension.
class UniformNoiseModel final : public PropagationModel {
 public:
  explicit UniformNoiseModel(Eigen::VectorXd half_width);
  void propagate(StateRef state, std::size_t index, Rng& rng) const override;
  bool has_density() const override { return true; }
  double density(ConstStateRef x, ConstStateRef prev) const override;
  void prior_density(ConstStatesRef x, ConstStatesRef prev, ConstVectorRef prev_w, VectorRef out,
                     ThreadPool& pool) const override;

 private:
  Eigen::VectorXd half_width_;
};

/// Linear-Gaussian model x_t = A x_{t-1} + N(0, Q) (for tests against a Kalman filter).
class LinearGaussianModel final : public PropagationModel {
 public:
  LinearGaussianModel(Eigen::MatrixXd transition, Eigen::MatrixXd covariance);
  void propagate(StateRef state, std::size_t index, Rng& rng) const override;
  bool has_density() const override { return true; }
  double density(ConstStateRef x, ConstStateRef prev) const override;

 private:
  Eigen::MatrixXd a_, chol_, inv_cov_;
};

/// Draws a state from scratch (initialisation, recovery particles).
using Proposal = std::function<void(StateRef state, Rng& rng)>;
/// A proposal uniform over a box.
Proposal uniform_proposal(Bounds bounds);
/// Whether a state is allowed (joint limits, collisions...).
using Feasibility = std::function<bool(ConstStateRef state)>;

}  // namespace vitruvian::optim
