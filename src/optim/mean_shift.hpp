// Mean shift mode seeking (thesis 3.2.2, Eq. 3.11-3.12, 3.28).
//
// Points climb the kernel density estimate of a weighted sample set: each
// point moves to the g-weighted mean of the samples around it, with g the
// shadow profile of the density kernel (Eq. 3.12; with sample weights as in
// Eq. 3.28). The bandwidth is per dimension and shrinks every iteration.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "optim/kernels.hpp"
#include "optim/parallel.hpp"
#include "optim/types.hpp"

namespace vitruvian::optim {

/// Bandwidth annealing: h_i for iteration i = 0, 1, ...
struct BandwidthSchedule {
  enum class Kind {
    kConstant,   ///< h_i = h_0
    kGeometric,  ///< h_i = factor^i h_0 (factor 0.8 in the thesis' KPF, 3.3.2)
    kPower,      ///< h_i = (i + 1)^-lambda h_0 (the "h = i^lambda" variant of 3.2.2)
  };
  Kind kind = Kind::kGeometric;
  double factor = 0.8;  ///< kGeometric
  double lambda = 0.8;  ///< kPower, in ]0, 1[

  /// Scale of iteration i relative to h_0.
  double scale(int iteration) const;
  void check(const std::string& prefix) const;
};

struct MeanShiftOptions {
  Kernel kernel{KernelType::kEpanechnikov};  ///< density kernel K; weights use its shadow
  BandwidthSchedule schedule{};
  int max_iterations = 30;
  /// Stop when every point moved less than this, in units of the current
  /// bandwidth (||shift ./ h_i||), for `consecutive` iterations in a row.
  double tolerance = 1e-3;
  int consecutive = 1;
  /// Converged points closer than this (in units of the final bandwidth) are
  /// one mode.
  double merge_radius = 0.5;
  int threads = 0;  ///< 0: all hardware threads
  void check() const;
};

/// A mode of the density: where points converged, and who converged there.
struct Mode {
  Eigen::VectorXd position;  ///< weighted mean of the members' converged positions
  double weight = 0.0;       ///< sum of the members' weights
  std::vector<int> members;  ///< indices of the points that converged here
};

struct MeanShiftReport {
  int iterations = 0;
  std::size_t kernel_evaluations = 0;
  double last_max_shift = 0.0;  ///< in bandwidth units
  StopReason reason = StopReason::kIterationCap;
  /// One line: "mean shift: 12 iterations, 4800 kernel evaluations, ...".
  std::string brief_report() const;
};

struct MeanShiftResult {
  StateMatrix points;       ///< converged positions, one per start point
  std::vector<Mode> modes;  ///< sorted by weight, heaviest first
  Eigen::VectorXd final_bandwidth;
  MeanShiftReport report;
  /// The report's line, then the modes (position, weight, members) and the final bandwidth.
  std::string full_report() const;
};

/// One mean-shift step, Eq. 3.12/3.28: shifted.row(n) = sum_i g(||(x_n - s_i)./h||^2) w_i s_i
///   / sum_i g(.) w_i. A point with no sample in its window stays where it is.
/// Returns the largest move in bandwidth units.
double mean_shift_step(const Kernel& kernel, ConstStatesRef samples, ConstVectorRef weights,
                       ConstVectorRef bandwidth, ConstStatesRef points, StatesRef shifted,
                       ThreadPool& pool);

/// Kernel density sum_i w_i K_H(x_n - s_i) at every point (Eq. 3.4, 3.26, 3.30);
/// pass empty weights for unweighted samples.
void kernel_density(const Kernel& kernel, ConstStatesRef samples, ConstVectorRef weights,
                    ConstVectorRef bandwidth, ConstStatesRef points, VectorRef density,
                    ThreadPool& pool);

/// Groups points into modes: greedy, in index order, each point joins the
/// first mode whose position is within `radius` (per-dimension bandwidth
/// units), else opens a new one. Deterministic.
std::vector<Mode> group_modes(ConstStatesRef points, ConstVectorRef weights,
                              ConstVectorRef bandwidth, double radius);

class MeanShift {
 public:
  explicit MeanShift(MeanShiftOptions options = {});
  const MeanShiftOptions& options() const { return options_; }

  /// Moves `start` points uphill on the KDE of (samples, weights) with the
  /// initial bandwidth h0. weights may be empty (all one); the modes' weights
  /// then count points.
  MeanShiftResult run(ConstStatesRef samples, ConstVectorRef weights, ConstStatesRef start,
                      ConstVectorRef h0) const;

 private:
  MeanShiftOptions options_;
  std::unique_ptr<ThreadPool> pool_;
};

}  // namespace vitruvian::optim
