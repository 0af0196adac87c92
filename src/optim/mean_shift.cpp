#include "optim/mean_shift.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "core/error.hpp"
#include "optim/point_blocks.hpp"

namespace vitruvian::optim {

double BandwidthSchedule::scale(int iteration) const {
  switch (kind) {
    case Kind::kConstant:
      return 1.0;
    case Kind::kGeometric:
      return std::pow(factor, iteration);
    case Kind::kPower:
      return std::pow(iteration + 1.0, -lambda);
  }
  return 1.0;
}

void BandwidthSchedule::check(const std::string& prefix) const {
  if (kind == Kind::kGeometric && !(factor > 0.0 && factor <= 1.0))
    throw OptionError(prefix + "factor", "must lie in ]0, 1]");
  if (kind == Kind::kPower && !(lambda > 0.0 && lambda < 1.0))
    throw OptionError(prefix + "lambda", "must lie in ]0, 1[");
}

void MeanShiftOptions::check() const {
  if (!kernel.has_shadow())
    throw OptionError("kernel", "the unity kernel has no usable shadow; use epanechnikov");
  schedule.check("schedule.");
  require(max_iterations >= 1, "max_iterations", "must be >= 1");
  require(tolerance >= 0.0, "tolerance", "must be >= 0");
  require(consecutive >= 1, "consecutive", "must be >= 1");
  require(merge_radius > 0.0, "merge_radius", "must be > 0");
  require(threads >= 0, "threads", "must be >= 0 (0 = all hardware threads)");
}

namespace {

void check_shapes(ConstStatesRef samples, ConstVectorRef weights, ConstVectorRef bandwidth,
                  ConstStatesRef points) {
  if (samples.cols() != points.cols() || bandwidth.size() != samples.cols())
    throw std::invalid_argument("mean shift: samples, points and bandwidth differ in dimension");
  if (weights.size() != 0 && weights.size() != samples.rows())
    throw std::invalid_argument("mean shift: weights and samples differ in length");
  for (Eigen::Index j = 0; j < bandwidth.size(); ++j)
    if (!(bandwidth[j] > 0.0)) throw OptionError("bandwidth", "must be > 0 in every dimension");
}

/// Points and samples in bandwidth units, centred at the samples' mean (so
/// that the distances' cancellation, |x|^2 + |s|^2 - 2 x.s, stays far below
/// the kernels' scale), grouped into blocks of near neighbours.
struct ScaledSets {
  ScaledSets(ConstStatesRef samples, ConstVectorRef bandwidth, ConstStatesRef points, bool spatial)
      : inv_h(bandwidth.cwiseInverse().transpose()),
        center(samples.colwise().mean()),
        s((samples.rowwise() - center).array().rowwise() * inv_h.array()),
        p((points.rowwise() - center).array().rowwise() * inv_h.array()),
        sb(s, {}, kBlock, spatial),
        pb(p, {}, kBlock, spatial) {}
  static constexpr Eigen::Index kBlock = 64;
  Eigen::RowVectorXd inv_h, center;
  StateMatrix s, p;
  PointBlocks sb, pb;
};

/// Calls visit(rows, w, picked) for each block of points, with `rows`
/// the points' indices, `picked` the samples within the kernel's reach of the
/// block (all of them for a Gaussian; for a kernel of finite support the
/// samples of every block whose bounding box comes that close) and
/// w(r, i) the kernel profile (or, with `shadow`, the shadow profile) of
/// ||(x_{rows[r]} - s_{picked[i]}) ./ h||^2. Distances from one matrix product
/// per block. Blocks depend only on the sets, so results do not depend on the
/// thread count; each thread reuses its buffers.
template <class Visit>
void for_each_block(const Kernel& kernel, bool shadow, ConstStatesRef samples,
                    ConstVectorRef bandwidth, ConstStatesRef points, ThreadPool& pool,
                    Visit&& visit) {
  const double reach = (shadow ? kernel.shadow() : kernel).support_sq();
  const ScaledSets sets(samples, bandwidth, points, std::isfinite(reach));
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(samples.cols());
  const Eigen::VectorXd unit = Eigen::VectorXd::Ones(samples.cols());
  std::vector<Eigen::Index> every(static_cast<std::size_t>(samples.rows()));
  std::iota(every.begin(), every.end(), Eigen::Index{0});
  const Eigen::RowVectorXd every_sq = sets.s.rowwise().squaredNorm().transpose();
  pool.parallel_for(
      static_cast<std::size_t>(sets.pb.count()), 1, [&](std::size_t b0, std::size_t b1) {
        thread_local Eigen::MatrixXd s, w;
        thread_local std::vector<Eigen::Index> rows, picked;
        for (auto t = static_cast<Eigen::Index>(b0); t < static_cast<Eigen::Index>(b1); ++t) {
          const PointBlocks& pb = sets.pb;
          const PointBlocks& sb = sets.sb;
          picked.clear();
          for (Eigen::Index b = 0; b < sb.count(); ++b) {
            if (std::isfinite(reach) && box_gap_squared(pb.lower(t), pb.upper(t), sb.lower(b),
                                                        sb.upper(b), zero, unit) > reach)
              continue;
            for (Eigen::Index r = sb.begin(b); r < sb.end(b); ++r) picked.push_back(sb.index(r));
          }
          rows.clear();
          for (Eigen::Index r = pb.begin(t); r < pb.end(t); ++r) rows.push_back(pb.index(r));
          const auto p = pb.points().middleRows(pb.begin(t), pb.end(t) - pb.begin(t));
          // Every sample within reach (a Gaussian, a spread set): no copy.
          const bool all = picked.size() == every.size();
          const auto n = static_cast<Eigen::Index>(picked.size());
          w.resize(p.rows(), n);
          if (all) {
            w.noalias() = -2.0 * p * sets.s.transpose();
            w.rowwise() += every_sq;
          } else {
            s.resize(n, samples.cols());
            for (Eigen::Index i = 0; i < n; ++i) s.row(i) = sets.s.row(picked[std::size_t(i)]);
            w.noalias() = -2.0 * p * s.transpose();
            w.rowwise() += s.rowwise().squaredNorm().transpose();
          }
          w.colwise() += p.rowwise().squaredNorm();
          kernel.apply_profile(w.array(), shadow);
          visit(rows, w, all ? every : picked);
        }
      });
}

}  // namespace

double mean_shift_step(const Kernel& kernel, ConstStatesRef samples, ConstVectorRef weights,
                       ConstVectorRef bandwidth, ConstStatesRef points, StatesRef shifted,
                       ThreadPool& pool) {
  check_shapes(samples, weights, bandwidth, points);
  const Eigen::RowVectorXd inv_h = bandwidth.cwiseInverse().transpose();
  std::vector<double> max_shift(static_cast<std::size_t>(points.rows()), 0.0);
  for_each_block(kernel, true, samples, bandwidth, points, pool,
                 [&](const std::vector<Eigen::Index>& rows, Eigen::MatrixXd& g,
                     const std::vector<Eigen::Index>& picked) {
                   thread_local Eigen::MatrixXd s, num;
                   if (g.cols() == samples.rows()) {  // every sample, in order
                     if (weights.size()) g.array().rowwise() *= weights.transpose().array();
                     num.noalias() = g * samples;  // Eq. 3.12 / 3.28, numerators
                   } else {
                     s.resize(g.cols(), samples.cols());
                     for (Eigen::Index i = 0; i < g.cols(); ++i) {
                       const Eigen::Index k = picked[std::size_t(i)];
                       s.row(i) = samples.row(k);
                       if (weights.size()) g.col(i) *= weights[k];
                     }
                     num.noalias() = g * s;
                   }
                   for (Eigen::Index r = 0; r < g.rows(); ++r) {
                     const Eigen::Index row = rows[std::size_t(r)];
                     const double denom = g.row(r).sum();
                     if (denom > 0.0)
                       shifted.row(row) = num.row(r) / denom;
                     else
                       shifted.row(row) = points.row(row);  // no sample in the window: stay
                     max_shift[static_cast<std::size_t>(row)] =
                         (shifted.row(row) - points.row(row)).cwiseProduct(inv_h).norm();
                   }
                 });
  return max_shift.empty() ? 0.0 : *std::max_element(max_shift.begin(), max_shift.end());
}

void kernel_density(const Kernel& kernel, ConstStatesRef samples, ConstVectorRef weights,
                    ConstVectorRef bandwidth, ConstStatesRef points, VectorRef density,
                    ThreadPool& pool) {
  check_shapes(samples, weights, bandwidth, points);
  const double c = kernel.normalization(static_cast<int>(samples.cols())) / bandwidth.prod();
  for_each_block(kernel, false, samples, bandwidth, points, pool,
                 [&](const std::vector<Eigen::Index>& rows, Eigen::MatrixXd& k,
                     const std::vector<Eigen::Index>& picked) {
                   thread_local Eigen::VectorXd sums, w;
                   if (!weights.size()) {
                     sums = k.rowwise().sum();
                   } else if (k.cols() == samples.rows()) {  // every sample, in order
                     sums.noalias() = k * weights;           // Eq. 3.4, K_H
                   } else {
                     w.resize(k.cols());
                     for (Eigen::Index i = 0; i < k.cols(); ++i)
                       w[i] = weights[picked[std::size_t(i)]];
                     sums.noalias() = k * w;
                   }
                   for (Eigen::Index r = 0; r < k.rows(); ++r)
                     density[rows[std::size_t(r)]] = c * sums[r];
                 });
}

std::vector<Mode> group_modes(ConstStatesRef points, ConstVectorRef weights,
                              ConstVectorRef bandwidth, double radius) {
  std::vector<Mode> modes;
  std::vector<Eigen::VectorXd> sums;  // weighted position sums
  std::vector<double> counts;
  const Eigen::VectorXd inv_h = bandwidth.cwiseInverse();
  for (Eigen::Index n = 0; n < points.rows(); ++n) {
    const Eigen::VectorXd x = points.row(n).transpose();
    const double w = weights.size() ? weights[n] : 1.0;
    std::size_t found = modes.size();
    for (std::size_t m = 0; m < modes.size(); ++m) {
      if ((x - modes[m].position).cwiseProduct(inv_h).norm() <= radius) {
        found = m;
        break;
      }
    }
    if (found == modes.size()) {
      modes.push_back(Mode{x, 0.0, {}});
      sums.push_back(Eigen::VectorXd::Zero(x.size()));
      counts.push_back(0.0);
    }
    Mode& mode = modes[found];
    mode.members.push_back(static_cast<int>(n));
    mode.weight += w;
    // Equal-weight running mean keeps zero-weight members meaningful too.
    sums[found] += x;
    counts[found] += 1.0;
    mode.position = sums[found] / counts[found];
  }
  // Weighted mean of the members as the final position.
  for (auto& mode : modes) {
    double wsum = 0.0;
    Eigen::VectorXd acc = Eigen::VectorXd::Zero(points.cols());
    for (int idx : mode.members) {
      const double w = weights.size() ? weights[idx] : 1.0;
      acc += w * points.row(idx).transpose();
      wsum += w;
    }
    if (wsum > 0.0) mode.position = acc / wsum;
  }
  std::stable_sort(modes.begin(), modes.end(),
                   [](const Mode& a, const Mode& b) { return a.weight > b.weight; });
  return modes;
}

MeanShift::MeanShift(MeanShiftOptions options) : options_(std::move(options)) {
  options_.check();
  pool_ = std::make_unique<ThreadPool>(options_.threads);
}

MeanShiftResult MeanShift::run(ConstStatesRef samples, ConstVectorRef weights, ConstStatesRef start,
                               ConstVectorRef h0) const {
  MeanShiftResult result;
  result.points = start;
  StateMatrix next(start.rows(), start.cols());
  int below = 0;
  Eigen::VectorXd h = h0;
  for (int i = 0; i < options_.max_iterations; ++i) {
    h = h0 * options_.schedule.scale(i);
    const double shift =
        mean_shift_step(options_.kernel, samples, weights, h, result.points, next, *pool_);
    result.points.swap(next);
    result.report.iterations = i + 1;
    result.report.kernel_evaluations +=
        static_cast<std::size_t>(samples.rows()) * static_cast<std::size_t>(start.rows());
    result.report.last_max_shift = shift;
    below = shift < options_.tolerance ? below + 1 : 0;
    if (below >= options_.consecutive) {
      result.report.reason = StopReason::kConverged;
      break;
    }
  }
  result.final_bandwidth = h;
  // The points' own weight is the weight of the sample they started from when
  // the start set is the sample set; otherwise every point counts one.
  const bool same_set = start.rows() == samples.rows() && weights.size() == samples.rows();
  const Eigen::VectorXd mode_weights = same_set ? Eigen::VectorXd(weights) : Eigen::VectorXd();
  result.modes = group_modes(result.points, mode_weights, h, options_.merge_radius);
  return result;
}

}  // namespace vitruvian::optim
