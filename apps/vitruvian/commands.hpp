// Subcommands of the vitruvian binary. Each registers its options on the
// parser and returns the action to run once parsing succeeded.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace vitruvian::app {

using Action = std::function<int()>;

/// `vitruvian bench ...`: benchmarks that print figures.
void register_bench(CLI::App& app, Action& action);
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
/// `vitruvian likelihood`: cue surfaces over two degrees of freedom.
void register_likelihood(CLI::App& app, Action& action);

}  // namespace vitruvian::app
