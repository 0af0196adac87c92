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

void BM_MeanShiftStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), d = 14;
  const StateMatrix s = random_states(n, d);
  const Eigen::VectorXd w = Eigen::VectorXd::Ones(n);
  StateMatrix out(n, d);
  ThreadPool pool(static_cast<int>(state.range(1)));
  for (auto _ : state) {
    mean_shift_step(Kernel(KernelType::kEpanechnikov), s, w, Eigen::VectorXd::Constant(d, 3.0), s,
                    out, pool);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * n * n);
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
  const int n = static_cast<int>(state.range(0)), d = 14;
  StateMatrix s = random_states(n, d);
  for (int i = 0; i < n; ++i) s.row(i) = 0.5 * s.row(i).array() + 6.0 * (i % 4);
  const Eigen::VectorXd w = Eigen::VectorXd::Ones(n);
  StateMatrix out(n, d);
  ThreadPool pool(static_cast<int>(state.range(1)));
  for (auto _ : state) {
    mean_shift_step(Kernel(KernelType::kEpanechnikov), s, w, Eigen::VectorXd::Constant(d, 1.0), s,
                    out, pool);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * n * n);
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
