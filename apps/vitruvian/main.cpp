// vitruvian: one binary, one subcommand per job.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Vitruvian: vision-based person localization and upper-body posture tracking"};
  app.set_version_flag("--version", "vitruvian 0.1.0");
  app.require_subcommand(1);
  vitruvian::app::Action action;
  vitruvian::app::register_bench(app, action);
  vitruvian::app::register_config(app, action);
  vitruvian::app::register_evaluate(app, action);
  vitruvian::app::register_model(app, action);
  vitruvian::app::register_motion(app, action);
  vitruvian::app::register_synth(app, action);
  vitruvian::app::register_track(app, action);
  vitruvian::app::register_likelihood(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return action ? action() : 0;
  } catch (const vitruvian::Error& e) {
    std::fprintf(stderr, "vitruvian: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vitruvian: internal error: %s\n", e.what());
    return 3;
  }
}
