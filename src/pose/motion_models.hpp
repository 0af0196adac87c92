// Motion models of the pose tracker (thesis 5.4.3-5.4.4), mixed: random noise
// around each particle (uniform, Eq. 5.28, or Gaussian of width B, Eq. 5.27),
// the linear velocity model (Eq. 5.29: the smoothed joint velocity, then
// Gaussian noise of 0.25 B) and the velocity templates (Eq. 5.30) for the arm
// joints, the linear velocity for the others; and recovery drifts that move an
// arm's hand onto an unexplained skin blob (pose/recovery.hpp). Each particle draws its model at
// random; the share of each model follows the posterior mass its particles
// earned in the last frame, never below a minimum share (5.4.3).
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "optim/propagation.hpp"
#include "pose/velocity_templates.hpp"

namespace vitruvian::pose {

enum class MotionStrategy {
  kNoise = 0,
  kLinearVelocity = 1,
  kVelocityTemplates = 2,
  kSkinRecovery = 3
};
constexpr int kMotionStrategyCount = 4;
const char* motion_strategy_name(MotionStrategy s);

struct MotionOptions {
  bool uniform_noise = true;  ///< Eq. 5.28 (the thesis' choice for the KPF), else Eq. 5.27
  double noise_scale = 0.5;   ///< the noise's half-width (uniform) or sd (Gaussian), times B
  /// The torso's B for the motion model relative to the arms' (the tracker
  /// scales the torso's six degrees of freedom before it builds the model): a
  /// person facing the camera moves the arms much faster than the torso.
  /// Measured (4-8 seeds, A/B/C/turn_step): 1.0 gave 188/169/243/178 mm, 0.5
  /// 133/113/200/154, 0.25 122/103/177 but 208 on turn_step (too stiff to
  /// follow a turning, stepping person).
  double torso_scale = 0.5;
  bool linear_velocity = true;
  double alpha = 0.7;            ///< smoothing of Eq. 5.29
  double velocity_sigma = 0.25;  ///< spread around the predicted pose, times B
  bool velocity_templates = true;
  VelocityTemplateOptions templates{};
  bool skin_recovery = true;  ///< hands onto unexplained skin blobs (set_recovery_drifts)
  double min_share = 0.1;     ///< every active strategy keeps at least this share
  void check() const;
};

class MixedMotionModel final : public optim::PropagationModel {
 public:
  /// B: the joint deviation vector; template_joints: the state indices the
  /// velocity templates model (the arms, in the tracker).
  MixedMotionModel(Eigen::VectorXd bandwidth, MotionOptions options,
                   std::vector<int> template_joints = {});

  void propagate(optim::StateRef state, std::size_t index, optim::Rng& rng) const override;
  bool has_density() const override { return true; }
  double density(optim::ConstStateRef x, optim::ConstStateRef prev) const override;
  void prior_density(optim::ConstStatesRef x, optim::ConstStatesRef prev,
                     optim::ConstVectorRef prev_w, optim::VectorRef out,
                     optim::ThreadPool& pool) const override;

  /// Eq. 5.29 and the template fits with the new estimate (once per frame, after the step).
  void update_velocity(const Eigen::VectorXd& estimate);
  /// Re-balances the shares from the posterior mass of the particles each
  /// strategy generated (weights of the slots, in slot order).
  void update_shares(const Eigen::VectorXd& weights);
  /// This frame's recovery drifts (each a move of the particles); none:
  /// the recovery strategy rests and the others share its particles.
  void set_recovery_drifts(std::vector<Eigen::VectorXd> drifts);
  /// Prepares the per-slot record of which strategy drew each particle.
  void reserve(std::size_t particles) { drawn_by_.assign(particles, 0); }

  double share(MotionStrategy s) const { return share_[static_cast<std::size_t>(s)]; }
  /// The drift a strategy adds before its noise (zero for the noise model;
  /// the recovery strategy's candidates are its recovery drifts).
  const Eigen::VectorXd& drift(MotionStrategy s) const {
    return drift_[static_cast<std::size_t>(s)];
  }
  const VelocityTemplateModel* templates() const { return templates_ ? &*templates_ : nullptr; }

 private:
  bool active(int k) const { return active_[static_cast<std::size_t>(k)]; }
  /// The drift vectors of strategy k (one, or the recovery candidates).
  const Eigen::VectorXd& drift_of(int k, std::size_t candidate) const;
  std::size_t drift_count(int k) const {
    return k == static_cast<int>(MotionStrategy::kSkinRecovery) ? recovery_.size() : 1;
  }

  MotionOptions options_;
  Eigen::VectorXd noise_, sigma_;
  std::array<Eigen::VectorXd, kMotionStrategyCount> drift_;
  std::array<double, kMotionStrategyCount> share_{};
  std::array<bool, kMotionStrategyCount> active_{};
  Eigen::VectorXd velocity_, last_;
  bool has_last_ = false;
  std::optional<VelocityTemplateModel> templates_;
  std::vector<Eigen::VectorXd> recovery_;
  mutable std::vector<unsigned char> drawn_by_;
};

}  // namespace vitruvian::pose
