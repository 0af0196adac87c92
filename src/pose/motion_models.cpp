#include "pose/motion_models.hpp"

#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "optim/kernels.hpp"
#include "optim/mean_shift.hpp"
#include "optim/point_blocks.hpp"

namespace vitruvian::pose {

namespace {
// Strategy slots (MotionStrategy) as indices of the share and drift tables.
constexpr int kNoise = static_cast<int>(MotionStrategy::kNoise);
constexpr int kLinear = static_cast<int>(MotionStrategy::kLinearVelocity);
constexpr int kTemplates = static_cast<int>(MotionStrategy::kVelocityTemplates);
constexpr int kRecovery = static_cast<int>(MotionStrategy::kSkinRecovery);
}  // namespace

const char* motion_strategy_name(MotionStrategy s) {
  switch (s) {
    case MotionStrategy::kNoise:
      return "noise";
    case MotionStrategy::kLinearVelocity:
      return "linear_velocity";
    case MotionStrategy::kVelocityTemplates:
      return "velocity_templates";
    case MotionStrategy::kSkinRecovery:
      return "skin_recovery";
  }
  return "?";
}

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
  // Eq. 3.31 over every pair (particle, predecessor), block by block: both
  // sets are grouped into blocks of near neighbours (in units of sigma, the
  // drifts' width) and a pair of blocks is skipped when its bounding boxes lie
  // beyond the kernel's reach (optim/point_blocks.hpp).
  // Blocks of at most 64: the prior of a 1000 x 3 step took 16.1 / 14.7 /
  // 12.6 / 16.8 ms per frame with 16 / 32 / 64 / 128 (the dense loop: 21).
  constexpr Eigen::Index kBlock = 64;
  const optim::PointBlocks xb(x, sigma_, kBlock), pb(prev, sigma_, kBlock);
  const Eigen::VectorXd pw = pb.reorder(w);
  const optim::StateMatrix& xp = xb.points();
  const optim::StateMatrix& pp = pb.points();
  const Eigen::Index rows = x.rows();
  Eigen::VectorXd acc = Eigen::VectorXd::Zero(rows);  // in xb's order

  if (options_.uniform_noise) {
    Eigen::VectorXd box = Eigen::VectorXd::Zero(rows);
    optim::add_box_sums(xb, pb, pw, noise_, box, pool);
    acc += (share_[kNoise] / (2 * noise_).prod()) * box;  // Eq. 5.28
  } else {
    Eigen::VectorXd part(rows);
    optim::kernel_density(optim::Kernel(optim::KernelType::kGaussian), pp, pw, noise_, xp, part,
                          pool);  // Eq. 5.27
    acc += share_[kNoise] * part;
  }

  // Drift strategies: Gaussians of width sigma around the moved predecessors.
  // One distance matrix per block of particles serves every drift v:
  // |x - p - v|^2 = |x - p|^2 - 2 x.v + 2 p.v + |v|^2 (in units of sigma).
  struct Drift {
    Eigen::VectorXd v;  // in state units
    double share;
    Eigen::VectorXd xv, pv;
    double vv;
  };
  std::vector<Drift> drifts;
  for (int k = kLinear; k < kMotionStrategyCount; ++k) {
    if (!active(k)) continue;
    const std::size_t n = drift_count(k);
    for (std::size_t c = 0; c < n; ++c)
      drifts.push_back(
          {drift_of(k, c), share_[static_cast<std::size_t>(k)] / double(n), {}, {}, 0});
  }
  if (!drifts.empty()) {
    constexpr double kFar = 60.0;  // exp(-30) < 1e-13
    const double norm = 1.0 / (std::sqrt(2 * std::numbers::pi) * sigma_.array()).prod();
    const Eigen::MatrixXd xs = xp * sigma_.cwiseInverse().asDiagonal();
    const Eigen::MatrixXd ps = pp * sigma_.cwiseInverse().asDiagonal();
    const Eigen::VectorXd xn = xs.rowwise().squaredNorm(), pn = ps.rowwise().squaredNorm();
    for (Drift& d : drifts) {
      const Eigen::VectorXd vs = d.v.cwiseQuotient(sigma_);
      d.xv = xs * vs;
      d.pv = ps * vs;
      d.vv = vs.squaredNorm();
    }
    pool.parallel_for(static_cast<std::size_t>(xb.count()), 1, [&](std::size_t b0, std::size_t b1) {
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> d2;
      Eigen::Array<double, 1, Eigen::Dynamic> q;
      for (auto t = static_cast<Eigen::Index>(b0); t < static_cast<Eigen::Index>(b1); ++t) {
        const Eigen::Index r0 = xb.begin(t), nr = xb.end(t) - r0;
        d2.noalias() = -2.0 * xs.middleRows(r0, nr) * ps.transpose();
        d2.colwise() += xn.segment(r0, nr);
        d2.rowwise() += pn.transpose();
        for (const Drift& d : drifts) {
          for (Eigen::Index s = 0; s < pb.count(); ++s) {
            if (optim::box_gap_squared(xb.lower(t), xb.upper(t), pb.lower(s), pb.upper(s), d.v,
                                       sigma_) >= kFar)
              continue;
            const Eigen::Index s0 = pb.begin(s), ns = pb.end(s) - s0;
            const auto pv2 = (2.0 * d.pv.segment(s0, ns)).transpose().array();
            const auto ws = pw.segment(s0, ns).transpose().array();
            for (Eigen::Index i = 0; i < nr; ++i) {
              // Over the block: pairs beyond kFar skip the exponential.
              q = d2.row(i).segment(s0, ns).array() + pv2 + (d.vv - 2.0 * d.xv[r0 + i]);
              const double sum = ((q < kFar).select((-0.5 * q).exp(), 0.0) * ws).sum();
              acc[r0 + i] += norm * d.share * sum;
            }
          }
        }
      }
    });
  }
  for (Eigen::Index r = 0; r < rows; ++r) out[xb.index(r)] = acc[r];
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
