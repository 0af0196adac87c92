// Subcommands of the vitruvian binary. Each registers its options on the
// parser and returns the action to run once parsing succeeded.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace vitruvian::app {

using Action = std::function<int()>;

/// `vitruvian bench ...`: benchmarks that print figures.
void register_bench(CLI::App& app, Action& action);

}  // namespace vitruvian::app
