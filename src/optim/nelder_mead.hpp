// Nelder-Mead downhill simplex (thesis 3.2.1) with bounds, tolerances, an
// evaluation cap and random restarts. The simplex itself is NLopt's
// (NLOPT_LN_NELDERMEAD): a well-kept implementation that honours box bounds,
// which OpenCV's DownhillSolver does not.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "optim/types.hpp"

namespace vitruvian::optim {

struct NelderMeadOptions {
  Bounds bounds;           ///< required
  double xtol_rel = 1e-6;  ///< stop when a step changes x by less than this, relatively
  double ftol_abs = 0.0;   ///< ... or the value by less than this (0: off; NLopt stops on a step
                           ///< that keeps the best value)
  int max_evaluations = 2000;    ///< per start
  int restarts = 0;              ///< extra starts, uniform in the bounds
  Eigen::VectorXd initial_step;  ///< empty: a tenth of the bounds' extent
  bool maximize = false;
  std::uint64_t seed = 1;
  int threads = 0;  ///< starts run in parallel
  void check(int dims) const;
};

struct NelderMeadResult {
  Eigen::VectorXd x;
  double value = 0.0;
  std::size_t evaluations = 0;                 ///< over all starts
  int best_start = 0;                          ///< 0: the given start point
  std::vector<double> start_values;            ///< best value reached from each start
  StopReason reason = StopReason::kConverged;  ///< of the best start
  /// One line: "Nelder-Mead: value 0.0012 from start 2 of 4, 812 evaluations, converged".
  std::string brief_report() const;
  /// The line, the point and the best value of each start.
  std::string full_report() const;
};

/// Minimises (or maximises) the objective from `start`, then from `restarts`
/// random points; the best is returned (the lowest start index among ties).
/// The objective is called with one-row batches, concurrently for different
/// starts.
NelderMeadResult nelder_mead(const BatchObservation& objective, ConstVectorRef start,
                             const NelderMeadOptions& options);

}  // namespace vitruvian::optim
