#include "pose/motion_models.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.hpp"
#include "optim/kernels.hpp"
#include "optim/mean_shift.hpp"
#include "optim/pair_sums.hpp"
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
  // Blocks of at most 64: smaller blocks cost more bookkeeping than they
  // skip, larger ones skip too few pairs.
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

  // Drift strategies: Gaussians of width sigma around the moved predecessors,
  // sum_l w_l N(x; p_l + v, sigma). In units of sigma, with both sets centred
  // on the predecessors' mean:
  //   exp(-|x - p - v|^2 / 2) = exp(-|x - p|^2 / 2) * exp(x.v - |v|^2 / 2) * exp(-p.v),
  // so one exponential per pair, exp(-|x - p|^2 / 2), serves every drift whose
  // factors stay within the range of a double ("shared" drifts: the linear
  // velocity and the templates, a few sigma): each one's pair sum weighs the
  // predecessors by w exp(-p.v) and is scaled by exp(x.v - |v|^2 / 2) after.
  // A long drift (a fast motion's velocity, or a recovery drift that moves a
  // hand by some 30 sigma and whose factors would reach exp(1000)) sums the
  // points moved back, x - v, against the predecessors instead (the pairs
  // that count then lie near the centre, where the floats of the distances
  // are finest). The pair sums (optim/pair_sums.hpp) skip every pair of
  // blocks beyond the reach of the drifts they serve.
  struct Drift {
    double share;
    Eigen::VectorXd v;      // in state units
    Eigen::RowVectorXd vs;  // in units of sigma
    Eigen::VectorXd xv;     // x.v - |v|^2 / 2 (in units of sigma, centred)
    Eigen::VectorXd pv;     // p.v
  };
  std::vector<Drift> drifts;
  for (int k = kLinear; k < kMotionStrategyCount; ++k) {
    if (!active(k)) continue;
    const std::size_t n = drift_count(k);
    for (std::size_t c = 0; c < n; ++c)
      drifts.push_back(
          {share_[static_cast<std::size_t>(k)] / double(n), drift_of(k, c), {}, {}, {}});
  }
  if (!drifts.empty()) {
    using RowMajor = optim::RowMajorMatrix;
    constexpr double kFar = 60.0;     // a block pair farther than exp(-30) apart adds nothing
    constexpr double kRange = 300.0;  // |exponent| of a shared drift's factors; exp(300) ~ 1e130
    // |v| / sigma of a shared drift: the shared profile is 0 beyond |x - p|^2 =
    // 174 (optim/pair_sums.hpp), so the pairs a drift of 5 sigma loses lie
    // farther than sqrt(60) from it, beyond kFar too.
    constexpr double kLongDrift = 5.0;
    const double norm = 1.0 / (std::sqrt(2 * std::numbers::pi) * sigma_.array()).prod();
    RowMajor xs = xp * sigma_.cwiseInverse().asDiagonal();
    RowMajor ps = pp * sigma_.cwiseInverse().asDiagonal();
    const Eigen::RowVectorXd centre = ps.colwise().mean();
    xs.rowwise() -= centre;
    ps.rowwise() -= centre;
    std::vector<Drift> shared, single;
    for (Drift& d : drifts) {
      d.vs = d.v.cwiseQuotient(sigma_).transpose();
      d.xv = (xs * d.vs.transpose()).array() - 0.5 * d.vs.squaredNorm();
      d.pv = ps * d.vs.transpose();
      const bool in_range = d.vs.norm() <= kLongDrift && d.xv.cwiseAbs().maxCoeff() <= kRange &&
                            d.pv.cwiseAbs().maxCoeff() <= kRange;
      (in_range ? shared : single).push_back(std::move(d));
    }
    // Operands in optim/pair_sums.hpp's layouts; one row of sums per shared
    // drift, then one per single drift.
    const auto ns_shared = static_cast<Eigen::Index>(shared.size());
    const auto n_single = static_cast<Eigen::Index>(single.size());
    const optim::FloatRows xt = optim::dimension_major(xs), psf = optim::sample_rows(ps);
    const Eigen::Index dims = xs.cols(), ld = xt.cols();
    RowMajor u(pp.rows(), ns_shared), sums = RowMajor::Zero(ns_shared + n_single, ld);
    Eigen::MatrixXd scale(rows, ns_shared + n_single);
    for (Eigen::Index f = 0; f < ns_shared; ++f) {
      const Drift& d = shared[static_cast<std::size_t>(f)];
      u.col(f) = pw.array() * (-d.pv.array()).exp();
      scale.col(f) = (norm * d.share) * d.xv.array().exp();
    }
    std::vector<optim::FloatRows> moved;  // x - v of each single drift, dimension-major
    for (Eigen::Index f = 0; f < n_single; ++f) {
      const Drift& d = single[static_cast<std::size_t>(f)];
      moved.push_back(optim::dimension_major(xs.rowwise() - d.vs));
      scale.col(ns_shared + f).setConstant(norm * d.share);
    }
    constexpr auto kGauss = optim::PairProfile::kGaussian;
    constexpr double kNoSupport = std::numeric_limits<double>::infinity();
    const auto reaches = [&](const Drift& d, Eigen::Index t, Eigen::Index s) {
      return optim::box_gap_squared(xb.lower(t), xb.upper(t), pb.lower(s), pb.upper(s), d.v,
                                    sigma_) < kFar;
    };
    pool.parallel_for(static_cast<std::size_t>(xb.count()), 1, [&](std::size_t b0, std::size_t b1) {
      for (auto t = static_cast<Eigen::Index>(b0); t < static_cast<Eigen::Index>(b1); ++t) {
        const Eigen::Index r0 = xb.begin(t), nr = xb.end(t) - r0;
        for (Eigen::Index s = 0; s < pb.count(); ++s) {
          const Eigen::Index s0 = pb.begin(s), ns = pb.end(s) - s0;
          // A block pair within the reach of one shared drift is summed for all
          // of them: the extra pairs are exact too, merely small.
          if (std::any_of(shared.begin(), shared.end(),
                          [&](const Drift& d) { return reaches(d, t, s); }))
            optim::add_pair_sums(kGauss, kNoSupport,
                                 {xt.data() + r0, ld, nr, dims, psf.data() + s0 * dims, ns,
                                  u.data() + s0 * ns_shared, ns_shared, sums.data() + r0, ld});
          for (Eigen::Index f = 0; f < n_single; ++f)
            if (reaches(single[static_cast<std::size_t>(f)], t, s))
              optim::add_pair_sums(kGauss, kNoSupport,
                                   {moved[static_cast<std::size_t>(f)].data() + r0, ld, nr, dims,
                                    psf.data() + s0 * dims, ns, pw.data() + s0, 1,
                                    sums.row(ns_shared + f).data() + r0, ld});
        }
      }
    });
    acc += (sums.leftCols(rows).transpose().array() * scale.array()).rowwise().sum().matrix();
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
