#include "optim/detail/point_blocks.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/check_option.hpp"
#include "core/error.hpp"

namespace vitruvian::optim {

PointBlocks::PointBlocks(ConstStatesRef points, const Eigen::VectorXd& scale, Eigen::Index leaf,
                         bool spatial) {
  VITRUVIAN_CHECK_OPTION_GE(leaf, 1);
  const Eigen::Index n = points.rows(), dims = points.cols();
  const Eigen::VectorXd unit = scale.size() == dims ? scale : Eigen::VectorXd::Ones(dims);
  order_.resize(static_cast<std::size_t>(n));
  std::iota(order_.begin(), order_.end(), Eigen::Index{0});
  begin_.push_back(0);
  if (n > 0 && spatial) {
    Eigen::VectorXd lo(dims), hi(dims);
    split(0, n, unit, leaf, points, lo, hi);
  }
  for (Eigen::Index b = leaf; !spatial && b < n + leaf; b += leaf) begin_.push_back(std::min(b, n));

  points_.resize(n, dims);
  for (Eigen::Index r = 0; r < n; ++r) points_.row(r) = points.row(index(r));
  lower_.resize(count(), dims);
  upper_.resize(count(), dims);
  for (Eigen::Index b = 0; b < count(); ++b) {
    const auto rows = points_.middleRows(begin(b), end(b) - begin(b));
    lower_.row(b) = rows.colwise().minCoeff();
    upper_.row(b) = rows.colwise().maxCoeff();
  }
}

void PointBlocks::split(Eigen::Index from, Eigen::Index to, const Eigen::VectorXd& scale,
                        Eigen::Index leaf, ConstStatesRef points, Eigen::VectorXd& lo,
                        Eigen::VectorXd& hi) {
  if (to - from <= leaf) {
    begin_.push_back(to);
    return;
  }
  // The widest dimension of this range, in units of `scale`, is cut at the
  // middle of its extent (not at the median: a cut through the middle keeps
  // clusters, the modes of a particle set, out of each other's blocks).
  const Eigen::Index dims = points.cols();
  lo = points.row(order_[static_cast<std::size_t>(from)]).transpose();
  hi = lo;
  for (Eigen::Index r = from + 1; r < to; ++r) {  // row by row: the rows are contiguous
    const double* p = points.row(order_[static_cast<std::size_t>(r)]).data();
    for (Eigen::Index j = 0; j < dims; ++j) {
      lo[j] = std::min(lo[j], p[j]);
      hi[j] = std::max(hi[j], p[j]);
    }
  }
  Eigen::Index widest = 0;
  double width = -1.0, middle = 0.0;
  for (Eigen::Index j = 0; j < dims; ++j) {
    const double w = (hi[j] - lo[j]) / scale[j];
    if (w > width) width = w, widest = j, middle = 0.5 * (lo[j] + hi[j]);
  }
  const auto first = order_.begin() + from, last = order_.begin() + to;
  Eigen::Index mid = std::stable_partition(
                         first, last, [&](Eigen::Index i) { return points(i, widest) < middle; }) -
                     order_.begin();
  if (mid == from || mid == to) mid = from + (to - from) / 2;  // all equal: cut by count
  split(from, mid, scale, leaf, points, lo, hi);
  split(mid, to, scale, leaf, points, lo, hi);
}

Eigen::VectorXd PointBlocks::reorder(ConstVectorRef values) const {
  Eigen::VectorXd out(points_.rows());
  for (Eigen::Index r = 0; r < out.size(); ++r) out[r] = values[index(r)];
  return out;
}

void add_box_sums(const PointBlocks& xb, const PointBlocks& pb, ConstVectorRef pw,
                  const Eigen::VectorXd& half, VectorRef acc, ThreadPool& pool) {
  const Eigen::Index dims = xb.points().cols();
  const StateMatrix& xp = xb.points();
  const StateMatrix& pp = pb.points();
  Eigen::VectorXd block_w(pb.count());
  for (Eigen::Index s = 0; s < pb.count(); ++s)
    block_w[s] = pw.segment(pb.begin(s), pb.end(s) - pb.begin(s)).sum();
  pool.parallel_for(static_cast<std::size_t>(xb.count()), 1, [&](std::size_t b0, std::size_t b1) {
    for (auto t = static_cast<Eigen::Index>(b0); t < static_cast<Eigen::Index>(b1); ++t) {
      for (Eigen::Index s = 0; s < pb.count(); ++s) {
        bool apart = false, inside = true;
        for (Eigen::Index j = 0; j < dims && !apart; ++j) {
          const double tl = xb.lower(t)[j], tu = xb.upper(t)[j];
          const double sl = pb.lower(s)[j], su = pb.upper(s)[j];
          apart = std::max(tl - su, sl - tu) > half[j];
          inside = inside && std::max(tu - sl, su - tl) <= half[j];
        }
        if (apart) continue;
        for (Eigen::Index i = xb.begin(t); i < xb.end(t); ++i) {
          if (inside) {
            acc[i] += block_w[s];
            continue;
          }
          const double* xr = xp.row(i).data();
          double sum = 0.0;
          for (Eigen::Index l = pb.begin(s); l < pb.end(s); ++l) {
            const double* pl = pp.row(l).data();
            Eigen::Index j = 0;
            while (j < dims && std::abs(xr[j] - pl[j]) <= half[j]) ++j;
            if (j == dims) sum += pw[l];
          }
          acc[i] += sum;
        }
      }
    }
  });
}

double box_gap_squared(ConstStateRef a_lo, ConstStateRef a_hi, ConstStateRef b_lo,
                       ConstStateRef b_hi, const Eigen::VectorXd& shift,
                       const Eigen::VectorXd& scale) {
  double sum = 0.0;
  for (Eigen::Index j = 0; j < a_lo.size(); ++j) {
    const double gap =
        std::max({0.0, a_lo[j] - (b_hi[j] + shift[j]), (b_lo[j] + shift[j]) - a_hi[j]});
    const double g = gap / scale[j];
    sum += g * g;
  }
  return sum;
}

}  // namespace vitruvian::optim
