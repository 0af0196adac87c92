// Running a batch observation over N states in parallel row blocks.
#pragma once

#include <cstddef>

#include "optim/parallel.hpp"
#include "optim/types.hpp"

namespace vitruvian::optim {

/// How the engine hands batches to an observation.
struct BatchOptions {
  /// Rows per call of the observation; 0 hands the whole batch to one call
  /// (for an observation that parallelises itself, e.g. on a GPU).
  std::size_t rows_per_call = 32;
  /// Threads that call the observation (0: every hardware thread).
  int threads = 0;
  void check() const;
};

/// values = observation(states), evaluated in blocks of rows_per_call rows on
/// the pool. Throws std::runtime_error if a value is NaN, or negative when
/// `non_negative`.
void evaluate_batch(ThreadPool& pool, const BatchObservation& observation, ConstStatesRef states,
                    VectorRef values, std::size_t rows_per_call, bool non_negative);

}  // namespace vitruvian::optim
