// Tracker configuration files (TOML): every option of the tracker, its
// motion models, cues and features, so that a preset (thesis-accuracy,
// thesis-speed, realtime) is a file a user can copy and edit. Keys left out
// keep their defaults; an unknown key, a value of the wrong type or out of
// range is an error naming the file and the key.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "pose/auto_tracker.hpp"
#include "pose/tracker.hpp"

namespace vitruvian::pose {

/// Everything a tracking run reads from its configuration file: the
/// tracker's options and the automatic start's ([auto], [init], [face]).
struct TrackerConfig {
  TrackerOptions tracker{};
  AutoTrackerOptions automatic{};
};

/// Parses a configuration; `origin` names the file in errors. Starts from `base`.
TrackerConfig parse_tracker_config(std::string_view text, const std::string& origin,
                                   const TrackerConfig& base = {});
TrackerConfig load_tracker_config(const std::filesystem::path& path,
                                  const TrackerConfig& base = {});
/// Every key with its value, commented; parse_tracker_config reads it back.
std::string format_tracker_config(const TrackerConfig& config, std::string_view title = {});

/// The same keys and values as one JSON object (for result-file headers).
std::string tracker_config_json(const TrackerConfig& config);

/// The file of a named preset: <dir>/<name>.toml in the first of `dirs` that
/// has it; FileError listing the presets found otherwise.
std::filesystem::path find_preset(const std::string& name,
                                  const std::vector<std::filesystem::path>& dirs);

}  // namespace vitruvian::pose
