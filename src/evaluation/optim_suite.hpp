// `vitruvian bench optim`: the measurements of the chapter-3 engines.
//   1. GA on the scaled Levy No. 5 function, the experiment of Fig. 6.15.
//   2. Mean shift: share of the true modes of Gaussian mixtures found.
//   3. Kernel particle filter vs CONDENSATION on a multimodal 14-D track.
//   4. Throughput of the batch interface and of one mean-shift iteration.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace vitruvian::evaluation {

struct OptimSuiteOptions {
  int levy_runs = 30;  ///< per mutation rate (Fig. 6.15: 30)
  int levy_generations = 100;
  int levy_population = 10;
  std::vector<double> mutation_rates{0.01, 0.05, 0.10};
  std::vector<int> mean_shift_dims{2, 6, 14};
  int mean_shift_trials = 5;  ///< mixtures per dimension
  std::vector<int> particle_counts{100, 250, 500, 1000};
  int kpf_seeds = 10;
  int kpf_frames = 60;
  int kpf_iterations = 3;
  /// h of the KPF bandwidth H_0 = h B (5.4.1); B is the motion noise. 1.0 is the
  /// thesis' starting value (6.3.2); larger h collapses the set here (docs/results.md).
  double kpf_bandwidth_scale = 1.0;
  int threads = 0;
  std::uint64_t seed = 1;
  /// Where plots go; empty: no files.
  std::filesystem::path out_dir;
  /// Progress lines (stage, done, total); may be empty.
  std::function<void(const std::string&, int, int)> progress;
  void check() const;
};

/// Runs every benchmark and returns one JSON object with the keys `levy5`,
/// `mean_shift`, `kpf_vs_pf`, `throughput`, plus `config` and `machine`.
nlohmann::ordered_json run_optim_suite(const OptimSuiteOptions& options);

/// The human summary of a suite result.
std::string summarize_optim_suite(const nlohmann::ordered_json& result);

}  // namespace vitruvian::evaluation
