#include "optim/mean_shift.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <stdexcept>

#include "core/check_option.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "optim/detail/pair_sums.hpp"
#include "optim/detail/point_blocks.hpp"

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
  VITRUVIAN_CHECK_OPTION_GE(max_iterations, 1);
  VITRUVIAN_CHECK_OPTION_GE(tolerance, 0.0);
  VITRUVIAN_CHECK_OPTION_GE(consecutive, 1);
  VITRUVIAN_CHECK_OPTION_GT(merge_radius, 0.0);
  VITRUVIAN_CHECK_OPTION_GE(threads, 0, "0 = all hardware threads");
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

/// The pair-sum profile of a kernel (or of its shadow) and the factor that
/// makes it the kernel's profile k (or g): the Gaussian's shadow is exp(-r/2) / 2.
struct PairKernel {
  PairProfile profile;
  double support, factor;
};

PairKernel pair_kernel(const Kernel& kernel, bool shadow) {
  const Kernel k = shadow ? kernel.shadow() : kernel;
  const double support = k.support_sq();
  switch (k.type()) {
    case KernelType::kEpanechnikov:
      return {PairProfile::kEpanechnikov, support, 1.0};
    case KernelType::kGaussian:
    case KernelType::kTruncatedGaussian:
      return {PairProfile::kGaussian, support, shadow ? 0.5 : 1.0};
    case KernelType::kUnity:
      break;
  }
  return {PairProfile::kFlat, support, 1.0};
}

/// sums(f, n) = sum_i k(||(x_n - s_i) ./ h||^2) u(i, f) (with `shadow`, the
/// shadow profile g) for every point x_n (a column of the result, in the
/// points' order) over the samples s_i with their weight rows u(i, .).
/// Points and samples in bandwidth units, centred at the samples' mean, are
/// grouped into blocks of near neighbours; for a kernel of finite support,
/// only the pairs of blocks whose bounding boxes come within its reach are
/// summed (optim/detail/point_blocks.hpp). Blocks depend only on the sets, so the
/// result does not depend on the thread count.
RowMajorMatrix kernel_pair_sums(const Kernel& kernel, bool shadow, ConstStatesRef samples,
                                ConstVectorRef bandwidth, ConstStatesRef points,
                                const RowMajorMatrix& u, ThreadPool& pool) {
  constexpr Eigen::Index kBlock = 64;
  const PairKernel pk = pair_kernel(kernel, shadow);
  const bool finite = std::isfinite(pk.support);
  const Eigen::RowVectorXd inv_h = bandwidth.cwiseInverse().transpose();
  const Eigen::RowVectorXd centre = samples.colwise().mean();
  const StateMatrix s = (samples.rowwise() - centre).array().rowwise() * inv_h.array();
  const PointBlocks sb(s, {}, kBlock, finite);
  // The kernel particle filter shifts and rates a set against itself: one
  // set of blocks serves both sides then.
  const bool itself = points.data() == samples.data() && points.rows() == samples.rows() &&
                      points.outerStride() == samples.outerStride();
  std::optional<PointBlocks> own;
  if (!itself)
    own.emplace(StateMatrix((points.rowwise() - centre).array().rowwise() * inv_h.array()),
                Eigen::VectorXd{}, kBlock, finite);
  const PointBlocks& pb = itself ? sb : *own;
  // Operands in the layouts of optim/detail/pair_sums.hpp: samples and weights row by
  // row in block order.
  const FloatRows xt = dimension_major(pb.points()), sp = sample_rows(sb.points());
  const Eigen::Index dims = samples.cols(), n = points.rows(), nf = u.cols(), ld = xt.cols();
  RowMajorMatrix ub(u.rows(), nf);
  for (Eigen::Index r = 0; r < u.rows(); ++r) ub.row(r) = u.row(sb.index(r));
  RowMajorMatrix sums = RowMajorMatrix::Zero(nf, ld);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(dims), unit = Eigen::VectorXd::Ones(dims);
  pool.parallel_for(static_cast<std::size_t>(pb.count()), 1, [&](std::size_t b0, std::size_t b1) {
    for (auto t = static_cast<Eigen::Index>(b0); t < static_cast<Eigen::Index>(b1); ++t) {
      const Eigen::Index r0 = pb.begin(t), nr = pb.end(t) - r0;
      for (Eigen::Index b = 0; b < sb.count(); ++b) {
        if (finite && box_gap_squared(pb.lower(t), pb.upper(t), sb.lower(b), sb.upper(b), zero,
                                      unit) > pk.support)
          continue;
        const Eigen::Index s0 = sb.begin(b), ns = sb.end(b) - s0;
        add_pair_sums(pk.profile, pk.support,
                      {xt.data() + r0, ld, nr, dims, sp.data() + s0 * dims, ns, ub.data() + s0 * nf,
                       nf, sums.data() + r0, ld});
      }
    }
  });
  RowMajorMatrix out(nf, n);
  for (Eigen::Index r = 0; r < n; ++r) out.col(pb.index(r)) = pk.factor * sums.col(r);
  return out;
}

}  // namespace

double mean_shift_step(const Kernel& kernel, ConstStatesRef samples, ConstVectorRef weights,
                       ConstVectorRef bandwidth, ConstStatesRef points, StatesRef shifted,
                       ThreadPool& pool) {
  check_shapes(samples, weights, bandwidth, points);
  // Eq. 3.12 / 3.28: one weight row per sample, w_i s_i (numerators) and w_i,
  // padded with zeros to whole vectors of 4 columns for the pair sums.
  const Eigen::Index dims = samples.cols();
  RowMajorMatrix u = RowMajorMatrix::Zero(samples.rows(), (dims + 4) / 4 * 4);
  for (Eigen::Index i = 0; i < samples.rows(); ++i) {
    const double w = weights.size() ? weights[i] : 1.0;
    u.row(i).head(dims) = w * samples.row(i);
    u(i, dims) = w;
  }
  const RowMajorMatrix sums = kernel_pair_sums(kernel, true, samples, bandwidth, points, u, pool);
  const Eigen::RowVectorXd inv_h = bandwidth.cwiseInverse().transpose();
  double max_shift = 0.0;
  for (Eigen::Index r = 0; r < points.rows(); ++r) {
    const double denom = sums(dims, r);
    if (denom > 0.0)
      shifted.row(r) = sums.col(r).head(dims).transpose() / denom;
    else
      shifted.row(r) = points.row(r);  // no sample in the window: stay
    max_shift = std::max(max_shift, (shifted.row(r) - points.row(r)).cwiseProduct(inv_h).norm());
  }
  return max_shift;
}

void kernel_density(const Kernel& kernel, ConstStatesRef samples, ConstVectorRef weights,
                    ConstVectorRef bandwidth, ConstStatesRef points, VectorRef density,
                    ThreadPool& pool) {
  check_shapes(samples, weights, bandwidth, points);
  const double c = kernel.normalization(static_cast<int>(samples.cols())) / bandwidth.prod();
  RowMajorMatrix u(samples.rows(), 1);
  if (weights.size())
    u.col(0) = weights;  // Eq. 3.4, K_H
  else
    u.setOnes();
  density =
      c * kernel_pair_sums(kernel, false, samples, bandwidth, points, u, pool).row(0).transpose();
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

std::string MeanShiftReport::brief_report() const {
  return strprintf("mean shift: %d iterations, %zu kernel evaluations, last largest shift %.3g "
                   "bandwidths, %s",
                   iterations, kernel_evaluations, last_max_shift, to_string(reason));
}

std::string MeanShiftResult::full_report() const {
  std::string s = report.brief_report() + "\n";
  s += strprintf("%zu mode(s), heaviest first:\n", modes.size());
  for (const Mode& m : modes)
    s += strprintf("  weight %.4g, %zu members at %s\n", m.weight, m.members.size(),
                   bracketed(m.position).c_str());
  return s + "final bandwidth " + bracketed(final_bandwidth) + "\n";
}

}  // namespace vitruvian::optim
