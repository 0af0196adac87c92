// `vitruvian bench real`: the pose tracker on real footage, measured against
// reference 2D keypoints (keypoint_errors.hpp). Every clip folder under the
// clips folder (by default the data folder's video/) holds one video and its
// reference.jsonl (COCO-17 JSON Lines, ../shared/data/README.md). Each clip
// runs twice: started from the reference's first frame with a person (the
// keypoint fit, with the person's proportions) and started automatically
// (thesis 5.5). Per run: the arm error in shoulder widths, the share of
// frames under 0.5, the frames until the automatic start locks, and speed.
#pragma once

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "evaluation/keypoint_errors.hpp"
#include "pose/video_run.hpp"

namespace vitruvian::evaluation {

struct RealSuiteOptions {
  std::filesystem::path clips_dir;  ///< required: a folder of clip folders
  std::filesystem::path out_dir;    ///< poses of every run (CLIP_MODE.jsonl); empty: none
  pose::VideoRunOptions run{};      ///< tracker, working size, ... (start_frame is ignored)
  bool reference_start = true;
  bool automatic_start = true;
  /// Runs per clip and start, with the tracker's seeds seed, seed + 1, ...
  /// (>= 1): one run's arms error varies with the seed by some 0.02-0.1 sw on
  /// the dev clips, more than the differences worth measuring. Each start's
  /// record is its first seed's (its poses are the ones written), with
  /// "seeds": every run's arms error, frames to lock and fps, and their
  /// "arms_sw_mean" and "arms_sw_sd".
  int seeds = 1;
  KeypointErrorOptions errors{};
  std::function<void(const std::string& stage, int done, int total)> progress;
};

/// {"clips": {NAME: {"frames", "width", "height", "reference": {...}, "automatic": {...}}},
///  "config": {...}}; each run: arms_sw, share_arms_under, per_joint_sw, first_lock,
///  frames_to_lock, tracking/searching/lost, ms_per_frame, fps (and with seeds
///  > 1 the runs of every seed, see RealSuiteOptions::seeds). FileError for a
///  clip folder without a video or reference; OptionError for seeds < 1.
nlohmann::ordered_json run_real_suite(const RealSuiteOptions& options);
/// A table of the result with the targets beside it.
std::string summarize_real_suite(const nlohmann::ordered_json& result);

}  // namespace vitruvian::evaluation
