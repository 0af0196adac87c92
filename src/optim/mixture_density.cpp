#include "optim/mixture_density.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "optim/detail/pair_sums.hpp"
#include "optim/detail/point_blocks.hpp"
#include "optim/kernels.hpp"
#include "optim/mean_shift.hpp"

namespace vitruvian::optim {

namespace {

// Blocks of at most 64: smaller blocks cost more bookkeeping than they skip,
// larger ones skip too few pairs.
constexpr Eigen::Index kBlock = 64;
constexpr double kFar = 60.0;     // a block pair farther than exp(-30) apart adds nothing
constexpr double kRange = 300.0;  // |exponent| of a shared drift's factors; exp(300) ~ 1e130
// |v| / sigma of a shared drift: the shared profile is 0 beyond |x - p|^2 =
// 174 (optim/detail/pair_sums.hpp), so the pairs a drift of 5 sigma loses lie
// farther than sqrt(60) from it, beyond kFar too.
constexpr double kLongDrift = 5.0;

/// A drift in the units of sigma, with the factors of its pair sums.
struct ScaledDrift {
  double share;
  Eigen::VectorXd v;      // in state units
  Eigen::RowVectorXd vs;  // in units of sigma
  Eigen::VectorXd xv;     // x.v - |v|^2 / 2 (in units of sigma, centred)
  Eigen::VectorXd pv;     // p.v
};

/// The noise's part, s_0 sum_l w_l K(x - p_l), in xb's order.
Eigen::VectorXd noise_part(const DriftMixture& m, const PointBlocks& xb, const PointBlocks& pb,
                           const Eigen::VectorXd& pw, ThreadPool& pool) {
  const Eigen::Index rows = xb.points().rows();
  if (m.uniform_noise) {
    Eigen::VectorXd box = Eigen::VectorXd::Zero(rows);
    add_box_sums(xb, pb, pw, m.noise, box, pool);
    return (m.noise_share / (2 * m.noise).prod()) * box;  // Eq. 5.28
  }
  Eigen::VectorXd part(rows);
  kernel_density(Kernel(KernelType::kGaussian), pb.points(), pw, m.noise, xb.points(), part,
                 pool);  // Eq. 5.27
  return m.noise_share * part;
}

/// The drifts' operands: both sets in units of sigma, centred on the
/// predecessors' mean; each drift "shared" (its factors within a double's
/// range: the pair sums of all of them share one exponential per pair) or
/// "single" (summed on its own, the points moved back by it).
struct DriftOperands {
  RowMajorMatrix xs, ps;
  std::vector<ScaledDrift> shared, single;
};

DriftOperands drift_operands(const DriftMixture& m, const StateMatrix& xp,
                             const StateMatrix& pp) {
  DriftOperands o;
  o.xs = xp * m.sigma.cwiseInverse().asDiagonal();
  o.ps = pp * m.sigma.cwiseInverse().asDiagonal();
  const Eigen::RowVectorXd centre = o.ps.colwise().mean();
  o.xs.rowwise() -= centre;
  o.ps.rowwise() -= centre;
  for (const auto& drift : m.drifts) {
    ScaledDrift d{drift.share, drift.v, {}, {}, {}};
    d.vs = d.v.cwiseQuotient(m.sigma).transpose();
    d.xv = (o.xs * d.vs.transpose()).array() - 0.5 * d.vs.squaredNorm();
    d.pv = o.ps * d.vs.transpose();
    const bool in_range = d.vs.norm() <= kLongDrift && d.xv.cwiseAbs().maxCoeff() <= kRange &&
                          d.pv.cwiseAbs().maxCoeff() <= kRange;
    (in_range ? o.shared : o.single).push_back(std::move(d));
  }
  return o;
}

/// The drifts' part, sum_k s_k sum_l w_l N(x; p_l + v_k, sigma), in xb's order.
Eigen::VectorXd drift_part(const DriftMixture& m, const PointBlocks& xb, const PointBlocks& pb,
                           const Eigen::VectorXd& pw, ThreadPool& pool) {
  const StateMatrix& xp = xb.points();
  const StateMatrix& pp = pb.points();
  const Eigen::Index rows = xp.rows();
  const double norm = 1.0 / (std::sqrt(2 * std::numbers::pi) * m.sigma.array()).prod();
  const DriftOperands o = drift_operands(m, xp, pp);
  // Operands in pair_sums.hpp's layouts; one row of sums per shared drift,
  // then one per single drift.
  const auto ns_shared = static_cast<Eigen::Index>(o.shared.size());
  const auto n_single = static_cast<Eigen::Index>(o.single.size());
  const FloatRows xt = dimension_major(o.xs), psf = sample_rows(o.ps);
  const Eigen::Index dims = o.xs.cols(), ld = xt.cols();
  RowMajorMatrix u(pp.rows(), ns_shared), sums = RowMajorMatrix::Zero(ns_shared + n_single, ld);
  Eigen::MatrixXd scale(rows, ns_shared + n_single);
  for (Eigen::Index f = 0; f < ns_shared; ++f) {
    const ScaledDrift& d = o.shared[static_cast<std::size_t>(f)];
    u.col(f) = pw.array() * (-d.pv.array()).exp();
    scale.col(f) = (norm * d.share) * d.xv.array().exp();
  }
  std::vector<FloatRows> moved;  // x - v of each single drift, dimension-major
  for (Eigen::Index f = 0; f < n_single; ++f) {
    const ScaledDrift& d = o.single[static_cast<std::size_t>(f)];
    moved.push_back(dimension_major(o.xs.rowwise() - d.vs));
    scale.col(ns_shared + f).setConstant(norm * d.share);
  }
  constexpr auto kGauss = PairProfile::kGaussian;
  constexpr double kNoSupport = std::numeric_limits<double>::infinity();
  const auto reaches = [&](const ScaledDrift& d, Eigen::Index t, Eigen::Index s) {
    return box_gap_squared(xb.lower(t), xb.upper(t), pb.lower(s), pb.upper(s), d.v, m.sigma) <
           kFar;
  };
  pool.parallel_for(static_cast<std::size_t>(xb.count()), 1, [&](std::size_t b0, std::size_t b1) {
    for (auto t = static_cast<Eigen::Index>(b0); t < static_cast<Eigen::Index>(b1); ++t) {
      const Eigen::Index r0 = xb.begin(t), nr = xb.end(t) - r0;
      for (Eigen::Index s = 0; s < pb.count(); ++s) {
        const Eigen::Index s0 = pb.begin(s), ns = pb.end(s) - s0;
        // A block pair within the reach of one shared drift is summed for all
        // of them: the extra pairs are exact too, merely small.
        if (std::any_of(o.shared.begin(), o.shared.end(),
                        [&](const ScaledDrift& d) { return reaches(d, t, s); }))
          add_pair_sums(kGauss, kNoSupport,
                        {xt.data() + r0, ld, nr, dims, psf.data() + s0 * dims, ns,
                         u.data() + s0 * ns_shared, ns_shared, sums.data() + r0, ld});
        for (Eigen::Index f = 0; f < n_single; ++f)
          if (reaches(o.single[static_cast<std::size_t>(f)], t, s))
            add_pair_sums(kGauss, kNoSupport,
                          {moved[static_cast<std::size_t>(f)].data() + r0, ld, nr, dims,
                           psf.data() + s0 * dims, ns, pw.data() + s0, 1,
                           sums.row(ns_shared + f).data() + r0, ld});
      }
    }
  });
  return (sums.leftCols(rows).transpose().array() * scale.array()).rowwise().sum().matrix();
}

}  // namespace

void drift_mixture_density(const DriftMixture& m, ConstStatesRef x, ConstStatesRef prev,
                           ConstVectorRef w, VectorRef out, ThreadPool& pool) {
  // Both sets grouped into blocks of near neighbours (in units of sigma, the
  // drifts' width); a pair of blocks is skipped when its bounding boxes lie
  // beyond the kernel's reach (optim/detail/point_blocks.hpp).
  const PointBlocks xb(x, m.sigma, kBlock), pb(prev, m.sigma, kBlock);
  const Eigen::VectorXd pw = pb.reorder(w);
  Eigen::VectorXd acc = Eigen::VectorXd::Zero(x.rows());  // in xb's order
  acc += noise_part(m, xb, pb, pw, pool);
  // The drifts: Gaussians of width sigma around the moved predecessors,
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
  // are finest). The pair sums skip every pair of blocks beyond the reach of
  // the drifts they serve.
  if (!m.drifts.empty()) acc += drift_part(m, xb, pb, pw, pool);
  for (Eigen::Index r = 0; r < x.rows(); ++r) out[xb.index(r)] = acc[r];
}

}  // namespace vitruvian::optim
