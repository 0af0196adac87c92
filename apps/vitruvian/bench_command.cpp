#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <vector>

#include "commands.hpp"
#include "core/error.hpp"
#include "evaluation/optim_suite.hpp"
#include "io/atomic_file.hpp"
#include "progress.hpp"

namespace vitruvian::app {

namespace {

struct BenchOptimArgs {
  bool json = false;
  bool quick = false;
  std::string out = "vitruvian-out/bench-optim";
  std::uint64_t seed = 1;
  int threads = 0;
  int runs = 30;
  int seeds = 10;
  double kpf_h = 1.0;
  std::vector<int> particles{100, 250, 500, 1000};
  bool no_progress = false;
};

int run_bench_optim(const BenchOptimArgs& a) {
  evaluation::OptimSuiteOptions o;
  o.seed = a.seed;
  o.threads = a.threads;
  o.levy_runs = a.runs;
  o.kpf_seeds = a.seeds;
  o.kpf_bandwidth_scale = a.kpf_h;
  o.particle_counts = a.particles;
  if (a.quick) {  // a minute's worth on two cores: same experiments, fewer repetitions
    o.levy_runs = std::min(a.runs, 10);
    o.mean_shift_trials = 2;
    o.kpf_seeds = std::min(a.seeds, 2);
    o.kpf_frames = 30;
  }
  o.out_dir = a.out;
  // Fail before minutes of work, not after, when the folder cannot be made.
  make_output_dir(a.out);
  Progress progress(!a.no_progress);
  o.progress = [&](const std::string& stage, int done, int total) {
    progress.update(stage, done, total);
  };
  const auto result = evaluation::run_optim_suite(o);
  progress.finish();
  io::write_text_file(std::filesystem::path(a.out) / "bench-optim.json", result.dump(2) + "\n");
  if (a.json) {
    std::cout << result.dump() << std::endl;
  } else {
    std::cout << evaluation::summarize_optim_suite(result) << "Wrote "
              << (std::filesystem::path(a.out) / "bench-optim.json").string() << "\n";
  }
  return 0;
}

}  // namespace

void register_bench(CLI::App& app, Action& action) {
  auto* bench = app.add_subcommand("bench", "Benchmarks that print figures (JSON with --json)");
  bench->require_subcommand(1);

  auto args = std::make_shared<BenchOptimArgs>();
  auto* optim = bench->add_subcommand(
      "optim",
      "The chapter-3 engines: GA on Levy No. 5 (Fig. 6.15), mean-shift modes, KPF vs CONDENSATION, "
      "throughput");
  optim->add_flag("--json", args->json, "Print one JSON object instead of the summary");
  optim->add_flag("--quick", args->quick, "Fewer repetitions (about a minute on two cores)");
  optim->add_option("--out", args->out, "Folder for bench-optim.json and the PNG plots")
      ->capture_default_str();
  optim->add_option("--seed", args->seed, "Seed of every random stream")->capture_default_str();
  optim->add_option("--threads", args->threads, "Worker threads (0: all hardware threads)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1024));
  optim->add_option("--runs", args->runs, "GA runs per mutation rate (Fig. 6.15: 30)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  optim->add_option("--seeds", args->seeds, "Seeds per particle count for KPF vs PF")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  optim
      ->add_option("--kpf-h", args->kpf_h,
                   "KPF bandwidth H_0 = h B (thesis: 1.0 initially, 5.06 after GA tuning)")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 1e6));
  optim->add_option("--particles", args->particles, "Particle counts for KPF vs PF")
      ->delimiter(',')
      ->capture_default_str()
      ->check(CLI::Range(2, 1000000));
  optim->add_flag("--no-progress", args->no_progress, "No progress lines on stderr");
  optim->callback([&action, args] { action = [args] { return run_bench_optim(*args); }; });
  register_bench_track(*bench, action);
  register_bench_localize(*bench, action);
  register_bench_real(*bench, action);
}

}  // namespace vitruvian::app
