// Shared vocabulary of the optimization engines: state batches, observations,
// bounds. Eigen only: the engines know nothing of images (DESIGN.md).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace vitruvian::optim {

/// A batch of states, one state per row (N x D). Row-major so that a state is
/// contiguous and a block of consecutive rows is a view of its own.
using StateMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstStatesRef = Eigen::Ref<const StateMatrix>;
using StatesRef = Eigen::Ref<StateMatrix>;
using Vector = Eigen::VectorXd;
using ConstVectorRef = Eigen::Ref<const Eigen::VectorXd>;
using VectorRef = Eigen::Ref<Eigen::VectorXd>;
using StateRef = Eigen::Ref<Eigen::RowVectorXd>;
using ConstStateRef = Eigen::Ref<const Eigen::RowVectorXd>;

/// Rates a batch of states: values.size() == states.rows(). Called concurrently
/// on disjoint row blocks, so it must be safe to call from several threads.
/// For the filters the value is a likelihood (>= 0); for GA a fitness; for
/// Nelder-Mead a cost.
using BatchObservation = std::function<void(ConstStatesRef states, VectorRef values)>;

/// Axis-aligned box [lower, upper] of the feasible space.
struct Bounds {
  Vector lower;
  Vector upper;

  Bounds() = default;
  Bounds(Vector lo, Vector hi) : lower(std::move(lo)), upper(std::move(hi)) {}
  /// [lo, hi] in each of `dims` dimensions.
  static Bounds uniform(int dims, double lo, double hi) {
    return {Vector::Constant(dims, lo), Vector::Constant(dims, hi)};
  }
  int dims() const { return static_cast<int>(lower.size()); }
  bool empty() const { return lower.size() == 0; }
  bool contains(ConstStateRef x) const;
  void clamp(StateRef x) const;
  /// Throws OptionError(name) unless lower <= upper, finite, same sizes (and
  /// of `dims` dimensions when dims > 0).
  void check(const std::string& name, int dims = 0) const;
};

/// The distinct rows of a batch (equal bit for bit), in the order in which
/// they first occur: row first[g] is group g's first, group[r] the group of
/// row r. Identical states have identical likelihoods and densities, which
/// the kernel particle filter computes once per group.
struct DistinctRows {
  std::vector<Eigen::Index> first;
  std::vector<Eigen::Index> group;
  Eigen::Index count() const { return static_cast<Eigen::Index>(first.size()); }
};
DistinctRows distinct_rows(ConstStatesRef states);
/// Per group, the sum of its rows' weights (empty weights: 1 each, the row counts).
Vector group_sums(const DistinctRows& d, ConstVectorRef weights);
/// The rows `rows` of `states`, in that order.
StateMatrix gather_rows(ConstStatesRef states, const std::vector<Eigen::Index>& rows);

/// Why an iterative engine stopped.
enum class StopReason {
  kIterationCap,      ///< reached the iteration / generation / evaluation cap
  kConverged,         ///< moved or improved less than the tolerance
  kStagnated,         ///< mean fitness stopped improving (GA)
  kTargetReached,     ///< reached the target fitness (GA)
  kStoppedByCallback  ///< a per-step callback asked to stop
};
const char* to_string(StopReason reason);

}  // namespace vitruvian::optim
