// The localization configuration (TOML): sensor preprocessing, clustering,
// the cylinder kernels, the object tracker and the safety zones. Unknown
// keys, wrong types and out-of-range values name the file and the key.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "depth/cloud_builder.hpp"
#include "localize/clustering.hpp"
#include "localize/object_tracker.hpp"
#include "localize/safety.hpp"

namespace vitruvian::localize {

struct LocalizeConfig {
  double fps = 10.0;  ///< frame rate of image folders (videos give their own)
  /// Camera pose above the floor; empty: the floor is found by RANSAC.
  std::optional<double> ground_height, ground_pitch_deg;
  double ground_roll_deg = 0.0;
  /// One section each, whichever sensor is used ([scene], [spacetime], [merge]
  /// serve stereo and depth cameras alike); the pipeline assembles the
  /// builder options of its sensor from them.
  depth::SceneFilterOptions scene{};
  depth::BlockMatcherOptions block{};
  depth::SpacetimeOptions spacetime{};
  depth::VelocityMergeOptions merge{};
  int stereo_stride = depth::StereoCloudOptions{}.stride;
  depth::TofFilterOptions tof{};
  depth::FlowOptions flow{};
  ClusteringOptions cluster{};
  ObjectTrackerOptions tracker{};
  SafetyOptions safety{};
  /// "spacetime", "flow" (depth only) or "none"; empty: spacetime for stereo, flow for depth.
  std::string velocity;
  /// Off: the whole pipeline without velocities (Table 6.1, "without velocity").
  bool use_velocity = true;
  void check() const;
  /// The ground plane, when the config gives one.
  std::optional<depth::GroundPlane> ground() const;
};

LocalizeConfig parse_localize_config(std::string_view text, const std::string& origin);
LocalizeConfig load_localize_config(const std::filesystem::path& path);

}  // namespace vitruvian::localize
