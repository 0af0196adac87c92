#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "core/data_dir.hpp"
#include "core/error.hpp"
#include "evaluation/real_suite.hpp"
#include "io/atomic_file.hpp"
#include "progress.hpp"

namespace vitruvian::app {

namespace {

struct BenchRealArgs {
  std::string clips, data, config, preset;
  std::string out = "vitruvian-out/bench-real";
  std::optional<int> particles;
  int max_frames = 0, working_size = 640, threads = 0;
  std::uint64_t seed = 1;
  int seeds = 1;
  bool json = false, no_progress = false, reference_only = false, automatic_only = false;
};

int run_bench_real(const BenchRealArgs& a) {
  evaluation::RealSuiteOptions o;
  if (!a.clips.empty()) {
    o.clips_dir = a.clips;
  } else {
    const std::string data = find_data_dir(a.data);
    if (data.empty() || !std::filesystem::is_directory(std::filesystem::path(data) / "video")) {
      std::printf(
          "bench real: skipped, no clips (give --clips DIR, or --data / VITRUVIAN_DATA "
          "with a video/ folder)\n");
      return 0;
    }
    o.clips_dir = std::filesystem::path(data) / "video";
  }
  if (a.reference_only && a.automatic_only)
    throw OptionError("--reference-only/--automatic-only", "give at most one");
  o.reference_start = !a.automatic_only;
  o.automatic_start = !a.reference_only;
  const pose::TrackerConfig config = tracker_config(a.config, a.preset);
  o.run.tracker = config.tracker;
  o.run.automatic = config.automatic;
  if (a.particles) o.run.tracker.particles = *a.particles;
  o.run.tracker.seed = a.seed;
  o.seeds = a.seeds;
  o.run.tracker.threads = a.threads;
  o.run.keypoint_fit.seed = a.seed;
  o.run.keypoint_fit.threads = a.threads;
  o.run.max_frames = a.max_frames;
  o.run.working_size = a.working_size;
  o.out_dir = a.out;
  make_output_dir(a.out);
  Progress progress(!a.no_progress);
  o.progress = [&](const std::string& stage, int done, int total) {
    progress.update(stage, done, total);
  };
  const auto result = evaluation::run_real_suite(o);
  progress.finish();
  const auto file = std::filesystem::path(a.out) / "bench-real.json";
  io::write_text_file(file, result.dump(2) + "\n");
  if (a.json)
    std::cout << result.dump() << std::endl;
  else
    std::cout << evaluation::summarize_real_suite(result) << "Wrote " << file.string() << "\n";
  return 0;
}

}  // namespace

void register_bench_real(CLI::App& bench, Action& action) {
  auto args = std::make_shared<BenchRealArgs>();
  auto* cmd = bench.add_subcommand(
      "real",
      "The pose tracker on real clips against reference 2D keypoints (started from the "
      "reference, and automatically)");
  cmd->add_option("--clips", args->clips,
                  "Folder of clip folders (one video and its reference.jsonl each); default: "
                  "the data folder's video/");
  cmd->add_option("--data", args->data, "Data folder (default: $VITRUVIAN_DATA, ../shared/data)");
  add_tracker_config_options(*cmd, args->config, args->preset);
  cmd->add_option("--particles", args->particles, "Particles (overrides the configuration)")
      ->check(CLI::Range(2, 100000));
  cmd->add_option("--max-frames", args->max_frames, "Cut every clip to this many frames")
      ->check(CLI::Range(1, 10000000));
  cmd->add_option("--working-size", args->working_size,
                  "Track at this many pixels on the longer side (0: the input's size); "
                  "a person whose shoulders would be under 70 px goes up to 1280")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--threads", args->threads, "Threads (0: all)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1024));
  cmd->add_option("--seed", args->seed, "Seed")->capture_default_str();
  cmd->add_option("--seeds", args->seeds,
                  "Runs per clip and start, seeds --seed, --seed + 1, ... (the table gives the "
                  "first's figures and the arms' mean and spread over all)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--out", args->out, "Folder for bench-real.json and every run's poses")
      ->capture_default_str();
  cmd->add_flag("--reference-only", args->reference_only,
                "Only the runs started from the reference");
  cmd->add_flag("--automatic-only", args->automatic_only, "Only the automatic starts");
  cmd->add_flag("--json", args->json, "Print one JSON object instead of the table");
  cmd->add_flag("--no-progress", args->no_progress, "No progress lines on stderr");
  cmd->callback([&action, args] { action = [args] { return run_bench_real(*args); }; });
}

}  // namespace vitruvian::app
