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
  /// Uniform noise (Eq. 5.28, the thesis' choice for the KPF), else
  /// Gaussian (Eq. 5.27).
  bool uniform_noise = true;
  /// The noise's half-width (uniform) or standard deviation (Gaussian), in
  /// units of B; > 0. 0.5 tracks the rendered corpus more accurately than
  /// a full B.
  double noise_scale = 0.5;
  /// The torso's B for the motion model relative to the arms' (the tracker
  /// scales the torso's six degrees of freedom before it builds the model);
  /// in ]0, 1]. A person facing the camera moves the arms much faster than
  /// the torso: at 1 the torso drifts in depth whenever an arm fits badly,
  /// at 0.25 it is too stiff to follow a person who turns and steps aside.
  double torso_scale = 0.5;
  /// The linear velocity strategy (Eq. 5.29).
  bool linear_velocity = true;
  /// alpha, the smoothing of Eq. 5.29: the velocity estimate keeps this
  /// share of the newest frame's motion; in ]0, 1].
  double alpha = 0.7;
  /// Gaussian spread around the pose the velocity predicts, in units of B;
  /// > 0. 0.25, as in the thesis (5.4.3).
  double velocity_sigma = 0.25;
  /// The velocity templates (Eq. 5.30) for the arm joints.
  bool velocity_templates = true;
  VelocityTemplateOptions templates{};
  /// Hands onto unexplained skin blobs (set_recovery_drifts).
  bool skin_recovery = true;
  /// Every active strategy keeps at least this share of the particles, so
  /// that each can take over when the motion changes (5.4.3); >= 0, and
  /// the active strategies' minima sum to at most 1.
  double min_share = 0.1;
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
