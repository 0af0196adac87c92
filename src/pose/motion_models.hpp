// Motion models of the pose tracker (thesis 5.4.3-5.4.4): uniform noise of
// width B around each particle (Eq. 5.28) and the linear velocity model
// (Eq. 5.29: the smoothed joint velocity, then Gaussian noise of 0.25 B),
// mixed. Each particle draws its model at random; the share of each model
// follows the posterior mass its particles earned in the last frame, never
// below a minimum share.
#pragma once

#include <atomic>
#include <vector>

#include "optim/propagation.hpp"

namespace vitruvian::pose {

class MixedMotionModel final : public optim::PropagationModel {
 public:
  /// B: the joint deviation vector; noise_scale widens the uniform model.
  MixedMotionModel(Eigen::VectorXd bandwidth, double noise_scale, double alpha = 0.7,
                   double velocity_sigma = 0.25, double min_share = 0.2);

  void propagate(optim::StateRef state, std::size_t index, optim::Rng& rng) const override;
  bool has_density() const override { return true; }
  double density(optim::ConstStateRef x, optim::ConstStateRef prev) const override;
  void prior_density(optim::ConstStatesRef x, optim::ConstStatesRef prev,
                     optim::ConstVectorRef prev_w, optim::VectorRef out,
                     optim::ThreadPool& pool) const override;

  /// Eq. 5.29 with the new estimate (call once per frame, after the step).
  void update_velocity(const Eigen::VectorXd& estimate);
  /// Re-balances the shares from the posterior mass of the particles each
  /// model generated (weights of the slots, in slot order).
  void update_shares(const Eigen::VectorXd& weights);
  /// Prepares the per-slot record of which model drew each particle.
  void reserve(std::size_t particles) { drawn_by_velocity_.assign(particles, 0); }

  double velocity_share() const { return velocity_share_; }
  const Eigen::VectorXd& velocity() const { return velocity_; }

 private:
  Eigen::VectorXd half_width_, sigma_, velocity_, last_;
  double alpha_, min_share_, velocity_share_ = 0.5;
  bool has_last_ = false;
  mutable std::vector<unsigned char> drawn_by_velocity_;
};

}  // namespace vitruvian::pose
