// `vitruvian bench localize`: Table 6.1 on rendered scenes (with and without
// velocity), CLEAR MOT, the stereo matchers on real pairs with true
// disparity, and frames per second of both sensor paths.
#pragma once

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "evaluation/localize_metrics.hpp"

namespace vitruvian::evaluation {

struct SceneRun {
  LocalizeScore score;
  int frames = 0;
  double ms_per_frame = 0.0;  ///< mean over frames after the first
};

/// Runs the localization pipeline over a rendered scene folder (synth
/// scenes): "stereo" (left/, right/, stereo.yml) or "tof" (depth/,
/// amplitude/, tof.yml), with its localize.toml, scored against gt.jsonl.
SceneRun run_localize_scene(const std::filesystem::path& dir, const std::string& sensor,
                            bool use_velocity, int max_frames = 0);

struct StereoPair {
  std::string name;
  std::filesystem::path left, right, truth;
  double truth_scale = 1.0;  ///< PNG value per pixel of disparity
  int max_disparity = 64;
  double downscale = 1.0;  ///< images (and disparities) shrunk by this factor first
};

/// The data folder's pairs with true disparity (Middlebury cones, OpenCV's aloe).
std::vector<StereoPair> standard_stereo_pairs(const std::string& data_dir);

/// pair -> method (block, bm, sgbm) -> bad1, bad2, density, ms; bm and sgbm
/// also on_block_pixels: their scores over the pixels the block matcher matched.
nlohmann::json stereo_accuracy(const std::vector<StereoPair>& pairs);

}  // namespace vitruvian::evaluation
