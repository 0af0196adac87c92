// Tracker configurations on the command line: --config, --preset, and
// `vitruvian config`, which prints a full configuration to copy and edit.
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "commands.hpp"
#include "core/error.hpp"
#include "pose/tracker_config.hpp"

namespace vitruvian::app {

namespace {

/// Where presets live: $VITRUVIAN_PRESETS, next to an installed binary, and the source tree.
std::vector<std::filesystem::path> preset_dirs() {
  std::vector<std::filesystem::path> dirs;
  if (const char* env = std::getenv("VITRUVIAN_PRESETS"); env && *env) dirs.emplace_back(env);
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back(exe.parent_path().parent_path() / "share" / "vitruvian" / "presets");
  dirs.emplace_back(VITRUVIAN_PRESET_DIR);
  return dirs;
}

}  // namespace

void add_tracker_config_options(CLI::App& cmd, std::string& config, std::string& preset) {
  auto* c = cmd.add_option("--config", config,
                           "Tracker configuration TOML (`vitruvian config` prints one to edit)")
                ->check(CLI::ExistingFile);
  cmd.add_option("--preset", preset,
                 "Named configuration: thesis-accuracy, thesis-speed, realtime (presets/)")
      ->excludes(c);
}

pose::TrackerConfig tracker_config(const std::string& config, const std::string& preset) {
  if (!config.empty()) return pose::load_tracker_config(config);
  if (!preset.empty()) return pose::load_tracker_config(pose::find_preset(preset, preset_dirs()));
  return {};
}

void register_config(CLI::App& app, Action& action) {
  struct Args {
    std::string config, preset;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "config", "Print a complete tracker configuration (defaults, a preset or a file) as TOML");
  add_tracker_config_options(*cmd, args->config, args->preset);
  cmd->callback([&action, args] {
    action = [args] {
      const auto o = tracker_config(args->config, args->preset);
      const std::string from = !args->config.empty()   ? args->config
                               : !args->preset.empty() ? "preset " + args->preset
                                                       : std::string("the built-in defaults");
      std::fputs(pose::format_tracker_config(o, "from " + from).c_str(), stdout);
      return 0;
    };
  });
}

}  // namespace vitruvian::app
