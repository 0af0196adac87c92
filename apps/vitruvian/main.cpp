// vitruvian: one binary, one subcommand per job.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <opencv2/core/utils/logger.hpp>

#include "commands.hpp"
#include "core/error.hpp"

namespace {

/// One rule for every number on the command line, whatever its range check:
/// a FLOAT option must be finite (CLI11's ranges let NaN through, as every
/// comparison with NaN is false) and a UINT option must not be negative
/// (CLI11 would wrap -1 to 2^64 - 1).
void guard_numeric_options(CLI::App& app) {
  for (CLI::Option* opt : app.get_options()) {
    const std::string type = opt->get_type_name();
    if (type.rfind("FLOAT", 0) == 0)
      opt->check(CLI::Validator(
          [](std::string& v) {
            char* end = nullptr;
            const double x = std::strtod(v.c_str(), &end);
            return end != v.c_str() && !std::isfinite(x) ? "must be a finite number, not " + v
                                                         : std::string();
          },
          ""));
    else if (type.rfind("UINT", 0) == 0)
      opt->check(CLI::Validator(
          [](std::string& v) {
            return v.find('-') != std::string::npos ? "must be >= 0, not " + v : std::string();
          },
          ""));
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    guard_numeric_options(*sub);
}

}  // namespace

int main(int argc, char** argv) {
  // One clear error line per failure: OpenCV's and FFmpeg's own log lines
  // (a probing backend's warnings, "moov atom not found") stay quiet; the
  // errors Vitruvian raises say what went wrong. OPENCV_LOG_LEVEL overrides.
  setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);  // AV_LOG_QUIET
  if (!std::getenv("OPENCV_LOG_LEVEL"))
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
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
  vitruvian::app::register_localize(app, action);
  guard_numeric_options(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // One line, as every other error (CLI11's own adds a second).
    std::fprintf(stderr, "vitruvian: error: %s (see --help)\n", e.what());
    return e.get_exit_code();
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
