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
  // 1. GA on the scaled Levy No. 5 (Fig. 6.15), the thesis' setting.
  int levy_runs = 30;          ///< runs per mutation rate, >= 1 (Fig. 6.15: 30)
  int levy_generations = 100;  ///< >= 1 (Fig. 6.15: 100)
  int levy_population = 10;    ///< >= 2 (Fig. 6.15: 10)
  std::vector<double> mutation_rates{0.01, 0.05, 0.10};  ///< p_m, each in [0, 1] (Fig. 6.15b)
  // 2. Mean shift on Gaussian mixtures.
  std::vector<int> mean_shift_dims{2, 6, 14};  ///< dimensions, each >= 1; 14: the pose's
  int mean_shift_trials = 5;                   ///< mixtures per dimension, >= 1
  // 3. KPF against CONDENSATION on a 14-D track with false peaks.
  std::vector<int> particle_counts{100, 250, 500, 1000};  ///< each >= 2 (Table 6.2's range)
  int kpf_seeds = 10;                                     ///< runs per particle count, >= 1
  int kpf_frames = 60;                                    ///< frames per run, >= 10
  int kpf_iterations = 3;  ///< I of the KPF, >= 1 (the tracker's default)
  /// h of the KPF bandwidth H_0 = h B (5.4.1); B is the motion noise; > 0.
  /// 1.0 is the thesis' starting value (6.3.2); a larger h pulls the whole set
  /// onto one point within a frame here, and a collapsed set keeps no memory
  /// of the posterior from one frame to the next.
  double kpf_bandwidth_scale = 1.0;
  int threads = 0;  ///< >= 0; 0: all hardware threads (never changes a figure but the timings)
  std::uint64_t seed = 1;  ///< of every run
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
