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
  /// Camera pose above the floor ([ground]): `height` (m) with either
  /// `pitch_deg` (below the horizon, 90 straight down) and `roll_deg`, or the
  /// full `rotation` (world_from_camera, three rows; world z up, camera x
  /// right, y down, z forward), as the run's written config gives it.
  /// Empty: the floor is found by RANSAC over the first frames.
  std::optional<double> ground_height, ground_pitch_deg;
  double ground_roll_deg = 0.0;
  std::optional<Eigen::Matrix3d> ground_rotation;
  /// One section each, whichever sensor is used ([scene], [spacetime], [merge]
  /// serve stereo and depth cameras alike); the pipeline assembles the
  /// builder options of its sensor from them.
  depth::SceneFilterOptions scene{};
  depth::BlockMatcherOptions block{};
  depth::SpacetimeOptions spacetime{};
  depth::VelocityMergeOptions merge{};
  int stereo_stride = depth::StereoCloudOptions{}.stride;
  /// [stereo]: matcher ("sgbm" or "block", thesis 4.3.1), max_disparity, max_width.
  std::string stereo_matcher = "sgbm";
  int stereo_max_disparity = depth::StereoCloudOptions{}.max_disparity;
  int stereo_max_width = depth::StereoCloudOptions{}.max_width;
  double stereo_floor_margin_px = depth::StereoCloudOptions{}.floor_margin_px;
  depth::OpenCvMatcherOptions sgbm{};
  depth::TofFilterOptions tof{};
  depth::FlowOptions flow{};
  ClusteringOptions cluster{};
  ObjectTrackerOptions tracker{};
  SafetyOptions safety{};
  /// "spacetime", "flow" (depth only) or "none"; empty: none for stereo, flow for depth.
  std::string velocity;
  /// [tracker] confirm_s / max_miss_s: an object is reported once seen for
  /// this long, and ends after missing for this long (seconds; the frame
  /// counts follow from fps: 2 and 3 frames at 10 fps, 6 and 9 at 30 fps).
  double tracker_confirm_s = 0.2, tracker_miss_s = 0.3;
  /// [tracker] drop_cut: objects the image border cuts in their middle are
  /// not reported (LocalizeFrame::cut, LocalizePipeline::cut_by_border);
  /// cut_border: how far inside the edges of what the sensor measures that
  /// middle counts as cut (a share of the image width). 0, the edge itself:
  /// on the rendered scenes anything more drops people the truth counts
  /// (industry1 97.1 -> 94.2 % tracked at 0.02), on the OAK-D recording it
  /// takes 0.072 false objects per frame to 0.052.
  bool drop_cut = true;
  double cut_border = 0.0;
  /// Off: the whole pipeline without velocities (Table 6.1, "without velocity").
  bool use_velocity = true;
  void check() const;
  /// The ground plane, when the config gives one.
  std::optional<depth::GroundPlane> ground() const;
};

LocalizeConfig parse_localize_config(std::string_view text, const std::string& origin);
/// The config text `text` (TOML, may be empty) with its [ground] section
/// replaced by `ground` (height and rotation), for a later run to reuse;
/// `note` becomes a comment above it.
std::string with_ground(std::string_view text, const depth::GroundPlane& ground,
                        const std::string& note);
LocalizeConfig load_localize_config(const std::filesystem::path& path);

}  // namespace vitruvian::localize
