#include "optim/point_blocks.hpp"

#include <algorithm>
#include <numeric>

#include "core/error.hpp"

namespace vitruvian::optim {

PointBlocks::PointBlocks(ConstStatesRef points, const Eigen::VectorXd& scale, Eigen::Index leaf) {
  require(leaf >= 1, "leaf", "must be >= 1");
  const Eigen::Index n = points.rows(), dims = points.cols();
  const Eigen::VectorXd unit = scale.size() == dims ? scale : Eigen::VectorXd::Ones(dims);
  order_.resize(static_cast<std::size_t>(n));
  std::iota(order_.begin(), order_.end(), Eigen::Index{0});
  begin_.push_back(0);
  if (n > 0) split(0, n, unit, leaf, points);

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
                        Eigen::Index leaf, ConstStatesRef points) {
  if (to - from <= leaf) {
    begin_.push_back(to);
    return;
  }
  // The widest dimension of this range, in units of `scale`, is cut at the
  // middle of its extent (not at the median: a cut through the middle keeps
  // clusters, the modes of a particle set, out of each other's blocks).
  Eigen::Index widest = 0;
  double width = -1.0, middle = 0.0;
  for (Eigen::Index j = 0; j < points.cols(); ++j) {
    double lo = points(order_[static_cast<std::size_t>(from)], j), hi = lo;
    for (Eigen::Index r = from + 1; r < to; ++r) {
      const double v = points(order_[static_cast<std::size_t>(r)], j);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    const double w = (hi - lo) / scale[j];
    if (w > width) width = w, widest = j, middle = 0.5 * (lo + hi);
  }
  const auto first = order_.begin() + from, last = order_.begin() + to;
  Eigen::Index mid = std::stable_partition(
                         first, last, [&](Eigen::Index i) { return points(i, widest) < middle; }) -
                     order_.begin();
  if (mid == from || mid == to) mid = from + (to - from) / 2;  // all equal: cut by count
  split(from, mid, scale, leaf, points);
  split(mid, to, scale, leaf, points);
}

Eigen::VectorXd PointBlocks::reorder(ConstVectorRef values) const {
  Eigen::VectorXd out(points_.rows());
  for (Eigen::Index r = 0; r < out.size(); ++r) out[r] = values[index(r)];
  return out;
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
