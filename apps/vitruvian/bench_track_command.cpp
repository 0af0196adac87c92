// `vitruvian bench track`: tracker figures on the rendered corpus (thesis
// 6.2.3, Tables 6.2 and 6.8). Sequences missing from the corpus folder are
// rendered first.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <opencv2/core/utility.hpp>

#include "commands.hpp"
#include "core/data_dir.hpp"
#include "core/error.hpp"
#include "evaluation/track_suite.hpp"
#include "io/atomic_file.hpp"
#include "progress.hpp"
#include "synth/corpus.hpp"

namespace vitruvian::app {

namespace {

struct BenchTrackArgs {
  std::string out = "vitruvian-out/bench-track", corpus, data, config, preset;
  std::vector<std::string> sequences, study_sequences{"A", "B"};
  std::vector<std::string> presets{"default", "thesis-accuracy", "thesis-speed", "realtime"};
  std::vector<int> particles{100, 250, 500, 750, 1000};
  int seeds = 10, study_runs = 10, max_frames = 0, speed_frames = 40, threads = 0;
  std::uint64_t seed = 1;
  bool json = false, quick = false, no_progress = false;
};

int run_bench_track(BenchTrackArgs a) {
  if (a.quick) {  // minutes on two cores: the same experiments, shorter and fewer
    if (a.sequences.empty()) a.sequences = {"A", "B"};
    a.seeds = std::min(a.seeds, 2);
    a.study_runs = 1;
    a.particles = {100, 250};
    a.max_frames = a.max_frames > 0 ? a.max_frames : 30;
    a.speed_frames = std::min(a.speed_frames, 15);
  }
  const std::filesystem::path out(a.out);
  make_output_dir(out);
  const std::filesystem::path corpus =
      a.corpus.empty() ? out / "corpus" : std::filesystem::path(a.corpus);
  const std::string data = find_data_dir(a.data);
  auto specs = synth::standard_corpus(data, a.seed);
  if (a.sequences.empty())
    for (const auto& s : specs) a.sequences.push_back(s.name);

  evaluation::TrackSuiteOptions o;
  o.corpus_dir = corpus;
  o.sequences = a.sequences;
  o.seeds = a.seeds;
  o.study_runs = a.study_runs;
  o.study_sequences = a.particles.empty() ? std::vector<std::string>{} : a.study_sequences;
  o.particle_counts = a.particles;
  o.max_frames = a.max_frames;
  o.speed_frames = a.speed_frames;
  o.seed = a.seed;
  o.out_dir = out;
  o.tracker = tracker_config(a.config, a.preset).tracker;
  o.tracker.threads = a.threads;
  if (a.threads > 0) cv::setNumThreads(a.threads);  // the feature maps' OpenCV threads too
  for (const auto& p : a.presets) {
    pose::TrackerOptions t =
        p == "default" ? pose::TrackerOptions{} : tracker_config("", p).tracker;
    t.threads = a.threads;
    o.presets[p] = t;
  }
  o.speed_sequence = a.sequences.front();
  o.check();

  // Render what the corpus folder lacks (the frames the runs will read).
  std::vector<std::string> needed = a.sequences;
  for (const auto& s : o.study_sequences) needed.push_back(s);
  Progress progress(!a.no_progress);
  for (const auto& name : needed) {
    if (std::filesystem::exists(corpus / name / "gt.jsonl")) continue;
    auto it =
        std::find_if(specs.begin(), specs.end(), [&](const auto& s) { return s.name == name; });
    if (it == specs.end())
      throw OptionError("--sequences", "no sequence '" + name + "' in " + corpus.string() +
                                           " or the standard corpus");
    synth::SequenceSpec spec = *it;
    if (a.max_frames > 0) spec.max_frames = a.max_frames;
    synth::RenderOptions ro;
    ro.data_dir = data;
    ro.write_mp4 = false;
    ro.progress = [&](const std::string& n, int done, int total) {
      progress.update("render " + n, done, total);
    };
    synth::render_sequence(spec, corpus, ro);
  }
  o.progress = [&](const std::string& stage, int done, int total) {
    progress.update(stage, done, total);
  };
  const auto result = evaluation::run_track_suite(o);
  progress.finish();
  io::write_text_file(out / "bench-track.json", result.dump(2) + "\n");
  if (a.json) {
    std::cout << result.dump() << std::endl;
  } else {
    std::cout << evaluation::summarize_track_suite(result) << "Wrote "
              << (out / "bench-track.json").string()
              << (o.particle_counts.size() > 1 ? " and " + (out / "particle_study.png").string()
                                               : "")
              << "\n";
  }
  return 0;
}

}  // namespace

void register_bench_track(CLI::App& bench, Action& action) {
  auto a = std::make_shared<BenchTrackArgs>();
  auto* cmd = bench.add_subcommand(
      "track",
      "The pose tracker on the rendered corpus: mu_seq per sequence over seeds, the particle "
      "study (Table 6.2, Fig. 6.11), speed per preset");
  cmd->add_flag("--json", a->json, "Print one JSON object instead of the summary");
  cmd->add_flag("--quick", a->quick, "A, B, 30 frames, 2 seeds, 100/250 particles (minutes)");
  cmd->add_option("--out", a->out, "Folder for bench-track.json, the plot and a rendered corpus")
      ->capture_default_str();
  cmd->add_option("--corpus", a->corpus,
                  "Rendered corpus folder (default: OUT/corpus, rendered as needed)");
  cmd->add_option("--data", a->data,
                  "Data folder for textures and motion capture (or $VITRUVIAN_DATA)");
  cmd->add_option("--sequences", a->sequences, "Sequences (default: the whole standard corpus)")
      ->delimiter(',');
  cmd->add_option("--seeds", a->seeds, "Seeds per sequence")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  cmd->add_option("--particles", a->particles, "Particle counts of the study")
      ->delimiter(',')
      ->capture_default_str()
      ->check(CLI::Range(2, 100000));
  cmd->add_option("--study-sequences", a->study_sequences, "Sequences of the particle study")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--study-runs", a->study_runs, "Runs per particle count")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  cmd->add_option("--presets", a->presets, "Presets timed ('default': the built-in options)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--speed-frames", a->speed_frames, "Frames timed per preset")
      ->capture_default_str()
      ->check(CLI::Range(2, 100000));
  cmd->add_option("--max-frames", a->max_frames, "Frames per sequence (0: all)")
      ->check(CLI::Range(0, 1000000));
  add_tracker_config_options(*cmd, a->config, a->preset);
  cmd->add_option("--seed", a->seed, "First seed")->capture_default_str();
  cmd->add_option("--threads", a->threads, "Threads (0: all)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1024));
  cmd->add_flag("--no-progress", a->no_progress, "No progress lines on stderr");
  cmd->callback([&action, a] { action = [a] { return run_bench_track(*a); }; });
}

}  // namespace vitruvian::app
