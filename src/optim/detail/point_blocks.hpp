// Internal to optim (its mean shift, kernel densities and optim/mixture_density.hpp);
// other modules use those.
// Points grouped into blocks of near neighbours, for pair sums over two sets
// of particles (the prior of Eq. 3.31, kernel densities): the blocks are the
// leaves of a k-d tree (cuts through the middle of the widest dimension), each with
// its bounding box, so that a sum over all pairs can skip every pair of blocks
// whose boxes lie farther apart than the kernel reaches, and can add a whole
// block at once when every pair in it lies inside a box kernel. With particle
// sets concentrated at a few modes (after mean shift) most block pairs are
// skipped; the result is the same sum, in a fixed order (thread-invariant).
#pragma once

#include <vector>

#include "optim/parallel.hpp"
#include "optim/types.hpp"

namespace vitruvian::optim {

class PointBlocks {
 public:
  /// `scale`: the unit of each dimension for choosing the widest one (the
  /// kernel's width; empty: all 1). `leaf`: the most points in a block.
  /// `spatial` false: blocks of consecutive rows instead (for a kernel that
  /// reaches every pair, where grouping would cost and save nothing).
  explicit PointBlocks(ConstStatesRef points, const Eigen::VectorXd& scale = {},
                       Eigen::Index leaf = 32, bool spatial = true);

  Eigen::Index count() const { return static_cast<Eigen::Index>(begin_.size()) - 1; }
  /// Block b holds rows begin(b) .. end(b) - 1 of points().
  Eigen::Index begin(Eigen::Index b) const { return begin_[static_cast<std::size_t>(b)]; }
  Eigen::Index end(Eigen::Index b) const { return begin_[static_cast<std::size_t>(b) + 1]; }
  /// The points in block order (row r is the input's row index(r)).
  const StateMatrix& points() const { return points_; }
  Eigen::Index index(Eigen::Index r) const { return order_[static_cast<std::size_t>(r)]; }
  /// Block b's bounding box.
  auto lower(Eigen::Index b) const { return lower_.row(b); }
  auto upper(Eigen::Index b) const { return upper_.row(b); }
  /// `values` (one per input row) in block order.
  Eigen::VectorXd reorder(ConstVectorRef values) const;

 private:
  /// lo, hi: scratch for the range's bounding box (allocated once).
  void split(Eigen::Index from, Eigen::Index to, const Eigen::VectorXd& scale, Eigen::Index leaf,
             ConstStatesRef points, Eigen::VectorXd& lo, Eigen::VectorXd& hi);

  std::vector<Eigen::Index> order_, begin_;
  StateMatrix points_, lower_, upper_;
};

/// Smallest squared distance between a point of box a and one of box b moved
/// by `shift`, each dimension divided by `scale` (a lower bound for every pair).
double box_gap_squared(ConstStateRef a_lo, ConstStateRef a_hi, ConstStateRef b_lo,
                       ConstStateRef b_hi, const Eigen::VectorXd& shift,
                       const Eigen::VectorXd& scale);

/// The box kernel's pair sum: acc[i] += sum of the weights w[l] of the
/// samples within `half_width` of point i in every dimension (the prior of a
/// uniform random walk, Eq. 5.28, up to its constant). Points, samples,
/// weights and acc all in their blocks' order. A pair of blocks apart in one
/// dimension adds nothing, one whose union fits adds its whole weight; the
/// rest is tested pair by pair, stopping at the first dimension outside.
void add_box_sums(const PointBlocks& points, const PointBlocks& samples, ConstVectorRef w,
                  const Eigen::VectorXd& half_width, VectorRef acc, ThreadPool& pool);

}  // namespace vitruvian::optim
