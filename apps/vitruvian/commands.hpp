// Subcommands of the vitruvian binary. Each registers its options on the
// parser and returns the action to run once parsing succeeded.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "body/model.hpp"
#include "core/error.hpp"
#include "pose/tracker.hpp"
#include "pose/tracker_config.hpp"

namespace vitruvian::app {

using Action = std::function<int()>;

/// The --model (or --from) option: a model file, or the built-in generic adult when empty.
inline body::BodyModel load_model_or_default(const std::string& path) {
  return path.empty() ? body::BodyModel::generic_adult() : body::BodyModel::load(path);
}

/// Creates the --out folder before any work, or throws OptionError("--out",
/// why): a file of that name, a folder that cannot be created or written.
void make_output_dir(const std::filesystem::path& out);

/// Before a run's first result: every one of `files` may be written
/// (io::check_output_path), and the previous run's files of those names are
/// removed, so that a folder never holds one run's poses beside another's
/// video (docs/reliability.md, "Outputs and interruptions").
void start_results(const std::vector<std::filesystem::path>& files);

/// The exit status of a long run whose results are all written: 128 + the
/// signal that stopped it (a line on stderr says so), an Error when the input
/// ended early (`ended`, from io::FrameSource::ended_early), else 0.
int finish_status(int signal, const std::string& ended, const std::string& input, int frames);

/// --config FILE and --preset NAME (thesis-accuracy, thesis-speed, realtime)
/// on a tracking command, and --print-config, which prints the resulting
/// configuration and exits.
void add_tracker_config_options(CLI::App& cmd, std::string& config, std::string& preset);
/// The configuration (the tracker's and the automatic start's options) of a
/// config file, a preset, or the defaults.
pose::TrackerConfig tracker_config(const std::string& config, const std::string& preset);

/// `vitruvian config`: print a full tracker configuration.
void register_config(CLI::App& app, Action& action);
/// `vitruvian bench ...`: benchmarks that print figures.
void register_bench(CLI::App& app, Action& action);
/// `vitruvian bench track` (registered by register_bench).
void register_bench_track(CLI::App& bench, Action& action);
/// `vitruvian bench localize` (registered by register_bench).
void register_bench_localize(CLI::App& bench, Action& action);
/// `vitruvian bench real` (registered by register_bench).
void register_bench_real(CLI::App& bench, Action& action);
/// `vitruvian evaluate`: error measures against ground truth.
void register_evaluate(CLI::App& app, Action& action);
/// `vitruvian model`: print, scale and write body model files.
void register_model(CLI::App& app, Action& action);
/// `vitruvian motion`: BVH import (retargeting) and export.
void register_motion(CLI::App& app, Action& action);
/// `vitruvian synth`: rendered benchmark sequences.
void register_synth(CLI::App& app, Action& action);
/// `vitruvian track`: monocular upper-body tracking.
void register_track(CLI::App& app, Action& action);
/// `vitruvian localize` and `vitruvian disparity` (chapter 4).
void register_localize(CLI::App& app, Action& action);
/// `vitruvian likelihood`: cue surfaces over two degrees of freedom.
void register_likelihood(CLI::App& app, Action& action);

}  // namespace vitruvian::app
