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

#include "pose/tracker.hpp"

namespace vitruvian::pose {

/// Parses a configuration; `origin` names the file in errors. Starts from `base`.
TrackerOptions parse_tracker_config(std::string_view text, const std::string& origin,
                                    const TrackerOptions& base = {});
TrackerOptions load_tracker_config(const std::filesystem::path& path,
                                   const TrackerOptions& base = {});
/// Every key with its value, commented; parse_tracker_config reads it back.
std::string format_tracker_config(const TrackerOptions& options, std::string_view title = {});

/// The same keys and values as one JSON object (for result-file headers).
std::string tracker_config_json(const TrackerOptions& options);

/// The file of a named preset: <dir>/<name>.toml in the first of `dirs` that
/// has it; FileError listing the presets found otherwise.
std::filesystem::path find_preset(const std::string& name,
                                  const std::vector<std::filesystem::path>& dirs);

}  // namespace vitruvian::pose
