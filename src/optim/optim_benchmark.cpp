// Micro-benchmarks of the engines' inner loops (Google Benchmark).
#include <benchmark/benchmark.h>

#include "optim/mean_shift.hpp"
#include "optim/random.hpp"

namespace vitruvian::optim {
namespace {

StateMatrix random_states(int n, int d) {
  StateMatrix s(n, d);
  for (int i = 0; i < n; ++i) {
    Rng rng(1, Purpose::kUser, 0, i);
    for (int j = 0; j < d; ++j) s(i, j) = rng.normal();
  }
  return s;
}

/// One Epanechnikov mean-shift step of the set onto itself, bandwidth h.
void time_mean_shift(benchmark::State& state, const StateMatrix& s, double h) {
  const Eigen::Index n = s.rows();
  const Eigen::VectorXd w = Eigen::VectorXd::Ones(n);
  StateMatrix out(n, s.cols());
  ThreadPool pool(static_cast<int>(state.range(1)));
  for (auto _ : state) {
    mean_shift_step(Kernel(KernelType::kEpanechnikov), s, w, Eigen::VectorXd::Constant(s.cols(), h),
                    s, out, pool);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * n * n);
}

void BM_MeanShiftStep(benchmark::State& state) {
  time_mean_shift(state, random_states(static_cast<int>(state.range(0)), 14), 3.0);
}
BENCHMARK(BM_MeanShiftStep)
    ->Args({250, 1})
    ->Args({1000, 1})
    ->Args({1000, 2})
    ->Unit(benchmark::kMillisecond);

// The kernel particle filter's situation: the particles gathered at a few
// modes, a bandwidth of the order of their spread; the point blocks skip the
// pairs of blocks beyond the kernel's reach.
void BM_MeanShiftStepClustered(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  StateMatrix s = random_states(n, 14);
  for (int i = 0; i < n; ++i) s.row(i) = 0.5 * s.row(i).array() + 6.0 * (i % 4);
  time_mean_shift(state, s, 1.0);
}
BENCHMARK(BM_MeanShiftStepClustered)
    ->Args({1000, 1})
    ->Args({1000, 2})
    ->Unit(benchmark::kMillisecond);

void BM_Philox(benchmark::State& state) {
  Rng rng(1, 2);
  for (auto _ : state) benchmark::DoNotOptimize(rng.uniform());
}
BENCHMARK(BM_Philox);

}  // namespace
}  // namespace vitruvian::optim
