#include "pose/motion_models.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/enum_names.hpp"
#include "core/error.hpp"
#include "optim/mixture_density.hpp"

namespace vitruvian::pose {

namespace {
// Strategy slots (MotionStrategy) as indices of the share and drift tables.
constexpr int kNoise = static_cast<int>(MotionStrategy::kNoise);
constexpr int kLinear = static_cast<int>(MotionStrategy::kLinearVelocity);
constexpr int kTemplates = static_cast<int>(MotionStrategy::kVelocityTemplates);
constexpr int kRecovery = static_cast<int>(MotionStrategy::kSkinRecovery);
}  // namespace

constexpr EnumNames<MotionStrategy, kMotionStrategyCount> kStrategyNames{
    {{MotionStrategy::kNoise, "noise"}, {MotionStrategy::kLinearVelocity, "linear_velocity"},
     {MotionStrategy::kVelocityTemplates, "velocity_templates"},
     {MotionStrategy::kSkinRecovery, "skin_recovery"}}};

const char* motion_strategy_name(MotionStrategy s) { return enum_name(kStrategyNames, s); }

void MotionOptions::check() const {
  require(noise_scale > 0, "motion.noise_scale", "must be > 0");
  require(alpha > 0 && alpha <= 1, "motion.alpha", "must lie in ]0, 1]");
  require(velocity_sigma > 0, "motion.velocity_sigma", "must be > 0");
  require(torso_scale > 0 && torso_scale <= 1, "motion.torso_scale", "must lie in ]0, 1]");
  const int active = 1 + int(linear_velocity) + int(velocity_templates) + int(skin_recovery);
  require(min_share >= 0 && min_share * active <= 1.0, "motion.min_share",
          "must lie in [0, 1 / number of active strategies]");
  if (velocity_templates) templates.check();
}

MixedMotionModel::MixedMotionModel(Eigen::VectorXd b, MotionOptions o,
                                   std::vector<int> template_joints)
    : options_((o.check(), o)), noise_(b * o.noise_scale), sigma_(b * o.velocity_sigma) {
  active_ = {true, o.linear_velocity, o.velocity_templates && !template_joints.empty(), false};
  int n = 0;
  for (int k = 0; k < kMotionStrategyCount; ++k) {
    drift_[static_cast<std::size_t>(k)] = Eigen::VectorXd::Zero(b.size());
    n += active(k);
  }
  for (int k = 0; k < kMotionStrategyCount; ++k)
    share_[static_cast<std::size_t>(k)] = active(k) ? 1.0 / n : 0.0;
  velocity_ = Eigen::VectorXd::Zero(b.size());
  if (active(kTemplates)) templates_.emplace(std::move(template_joints), b, o.templates);
}

void MixedMotionModel::propagate(optim::StateRef s, std::size_t index, optim::Rng& rng) const {
  double u = rng.uniform();
  int k = 0;
  while (k + 1 < kMotionStrategyCount && u >= share_[static_cast<std::size_t>(k)])
    u -= share_[static_cast<std::size_t>(k++)];
  while (!active(k)) --k;  // rounding at the end of the share table
  if (index < drawn_by_.size()) drawn_by_[index] = static_cast<unsigned char>(k);
  if (k == kNoise) {
    for (Eigen::Index j = 0; j < s.size(); ++j)
      s[j] += options_.uniform_noise ? noise_[j] * (2 * rng.uniform() - 1)  // Eq. 5.28
                                     : noise_[j] * rng.normal();            // Eq. 5.27
  } else {
    const Eigen::VectorXd& v =
        drift_of(k, k == kRecovery ? static_cast<std::size_t>(rng.below(recovery_.size())) : 0);
    for (Eigen::Index j = 0; j < s.size(); ++j)
      s[j] += v[j] + sigma_[j] * rng.normal();  // x_t + v_t, then Eq. 5.27 with 0.25 B
  }
}

double MixedMotionModel::density(optim::ConstStateRef x, optim::ConstStateRef prev) const {
  // Normalised densities, mixed by the shares.
  double total = 0.0;
  for (int k = 0; k < kMotionStrategyCount; ++k) {
    if (!active(k)) continue;
    const std::size_t n = drift_count(k);
    for (std::size_t c = 0; c < n; ++c) {
      double p = 1.0;
      for (Eigen::Index j = 0; j < x.size(); ++j) {
        const double d = x[j] - prev[j];
        if (k == kNoise && options_.uniform_noise) {
          p *= std::abs(d) <= noise_[j] ? 1.0 / (2 * noise_[j]) : 0.0;
        } else {
          const double sd = k == kNoise ? noise_[j] : sigma_[j];
          const double z = (d - drift_of(k, c)[j]) / sd;
          p *= std::exp(-0.5 * z * z) / (std::sqrt(2 * std::numbers::pi) * sd);
        }
      }
      total += share_[static_cast<std::size_t>(k)] * p / double(n);
    }
  }
  return total;
}

void MixedMotionModel::prior_density(optim::ConstStatesRef x, optim::ConstStatesRef prev,
                                     optim::ConstVectorRef w, optim::VectorRef out,
                                     optim::ThreadPool& pool) const {
  // Eq. 3.31 over every pair (particle, predecessor): the noise with its
  // share, each active drift strategy's drifts with theirs.
  optim::DriftMixture m;
  m.uniform_noise = options_.uniform_noise;
  m.noise = noise_;
  m.noise_share = share_[kNoise];
  m.sigma = sigma_;
  for (int k = kLinear; k < kMotionStrategyCount; ++k) {
    if (!active(k)) continue;
    const std::size_t n = drift_count(k);
    for (std::size_t c = 0; c < n; ++c)
      m.drifts.push_back({share_[static_cast<std::size_t>(k)] / double(n), drift_of(k, c)});
  }
  optim::drift_mixture_density(m, x, prev, w, out, pool);
}

void MixedMotionModel::update_velocity(const Eigen::VectorXd& estimate) {
  if (has_last_)
    velocity_ = options_.alpha * (estimate - last_) +
                (1 - options_.alpha) * velocity_;  // Eq. 5.29, dt = one frame
  last_ = estimate;
  has_last_ = true;
  drift_[kLinear] = velocity_;
  if (templates_) {
    // Templates for their joints, the linear velocity for the rest (5.4.3).
    templates_->observe(estimate);
    drift_[kTemplates] = velocity_;
    if (templates_->history_length() >= 2) {
      const Eigen::VectorXd v = templates_->predicted_velocity();
      for (int j : templates_->joints()) drift_[kTemplates][j] = v[j];
    }
  }
}

const Eigen::VectorXd& MixedMotionModel::drift_of(int k, std::size_t c) const {
  return k == kRecovery ? recovery_[c] : drift_[static_cast<std::size_t>(k)];
}

void MixedMotionModel::set_recovery_drifts(std::vector<Eigen::VectorXd> drifts) {
  if (!options_.skin_recovery) return;
  recovery_ = std::move(drifts);
  // The recovery strategy runs only while it has candidates; its share comes
  // from (and goes back to) the others in proportion.
  double& r = share_[kRecovery];
  const double before = r;
  r = recovery_.empty() ? 0.0 : std::max(r, options_.min_share);
  active_[kRecovery] = !recovery_.empty();
  const double rest = 1.0 - before, scale = rest > 0 ? (1.0 - r) / rest : 0.0;
  for (int k = 0; k < kRecovery; ++k) share_[static_cast<std::size_t>(k)] *= scale;
}

void MixedMotionModel::update_shares(const Eigen::VectorXd& weights) {
  if (drawn_by_.size() != static_cast<std::size_t>(weights.size())) return;
  std::array<double, kMotionStrategyCount> mass{};
  const double total = weights.sum();
  if (!(total > 0)) return;
  for (Eigen::Index i = 0; i < weights.size(); ++i)
    mass[drawn_by_[static_cast<std::size_t>(i)]] += weights[i] / total;
  // share_k = min + (1 - K min) * mass_k: the posterior mass decides, the
  // minimum keeps every strategy alive for recovery.
  int n = 0;
  for (int k = 0; k < kMotionStrategyCount; ++k) n += active(k);
  const double free = 1.0 - n * options_.min_share;
  for (int k = 0; k < kMotionStrategyCount; ++k)
    share_[static_cast<std::size_t>(k)] =
        active(k) ? options_.min_share + free * mass[static_cast<std::size_t>(k)] : 0.0;
}

}  // namespace vitruvian::pose
