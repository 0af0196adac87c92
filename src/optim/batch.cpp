#include "optim/batch.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "core/check_option.hpp"
#include "core/error.hpp"

namespace vitruvian::optim {

void BatchOptions::check() const {
  VITRUVIAN_CHECK_OPTION_GE(threads, 0, "0 = all hardware threads");
}

void evaluate_batch(ThreadPool& pool, const BatchObservation& observation, ConstStatesRef states,
                    VectorRef values, std::size_t rows_per_call, bool non_negative) {
  const auto n = static_cast<std::size_t>(states.rows());
  if (static_cast<std::size_t>(values.size()) != n)
    throw std::logic_error("evaluate_batch: values and states differ in length");
  const std::size_t grain = rows_per_call == 0 ? n : rows_per_call;
  pool.parallel_for(n, grain, [&](std::size_t begin, std::size_t end) {
    const auto b = static_cast<Eigen::Index>(begin);
    const auto len = static_cast<Eigen::Index>(end - begin);
    observation(states.middleRows(b, len), values.segment(b, len));
  });
  for (std::size_t i = 0; i < n; ++i) {
    const double v = values[static_cast<Eigen::Index>(i)];
    if (std::isnan(v) || (non_negative && v < 0.0))
      throw std::runtime_error("observation returned " + std::to_string(v) + " for state " +
                               std::to_string(i) + (non_negative ? " (must be >= 0)" : ""));
  }
}

}  // namespace vitruvian::optim
