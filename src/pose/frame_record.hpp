// The tracker's result records (poses.jsonl): a header with what produced
// the file, then one JSON object per frame. A frame carries its status; a
// tracked frame also its state, the model's markers in mm and px, the 17
// COCO keypoints the pose projects to (so that the file reads wherever
// COCO-17 keypoints are read, evaluation included) and the filter's figures.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "body/camera.hpp"
#include "body/model.hpp"
#include "pose/auto_tracker.hpp"
#include "pose/tracker.hpp"
#include "pose/tracker_config.hpp"

namespace vitruvian::pose {

struct PosesHeaderInfo {
  std::string input;  ///< the video, folder or camera
  double fps = 0.0;   ///< the input's frame rate
  std::uint64_t seed = 1;
  std::string config;   ///< config file or preset name
  std::string init;     ///< how the tracker started: "automatic", "keypoints FILE", ...
  int start_frame = 0;  ///< the input's frames before this were skipped
  int working_width = 0, working_height = 0;  ///< the size tracked at
};

/// {"type": "poses", "fps", "model", "width", "height", "camera", ..., "options"}.
nlohmann::ordered_json poses_header(const body::BodyModel& model, const body::Camera& camera,
                                    const TrackerConfig& options, const PosesHeaderInfo& info);

/// One frame: {"frame", "status"} and, when `tracked` is given, the pose's
/// record with markers and keypoints projected by `camera` (the input's).
nlohmann::ordered_json frame_record(int frame, TrackStatus status, const TrackedFrame* tracked,
                                    const body::BodyModel& model, const body::Camera& camera);

/// {"predict": ms, "likelihood": ..., "mean_shift", "prior", "proposal"}.
nlohmann::ordered_json stage_times_json(const optim::FilterStageTimes& t);

}  // namespace vitruvian::pose
