// 2D body keypoints in COCO-17 order, as modern 2D pose estimators write them,
// and where each sits on the 14-DOF model: the common currency of the
// keypoint initialisation (keypoint_init.hpp), the 2D evaluation against
// reference keypoints (evaluation/keypoint_errors.hpp) and the tracker's own
// per-frame output, which carries the same 17 points.
//
// Files read (one frame or a sequence):
//   - JSON Lines with a header {"type": "keypoints", "format": "coco-17",
//     "width", "height", ...} and one {"frame": N, "keypoints": [[x, y, s] x 17]
//     | [51 numbers] | null} per frame (null: nobody in that frame);
//   - the tracker's poses.jsonl (type "poses"): "keypoints_px" per frame;
//   - COCO results JSON: [{"image_id": N, "keypoints": [51], "score"}], the
//     best-scored person per image, image_id as the frame number;
//   - MediaPipe-style JSON: a list (or {"frames": [...]}) of entries with
//     "landmarks" (or "pose_landmarks") of 33 {x, y, visibility}; normalised
//     coordinates (all within [0, 1.5]) are scaled by the file's "width" and
//     "height" or by the frame size the caller gives;
//   - a single frame: one object with "keypoints", an OpenPose-style
//     {"people": [{"pose_keypoints_2d": [51]}]}, or clicked points
//     {"points": {"nose": [x, y], "right_wrist": [x, y], ...}}.
// "left" is the person's left throughout (COCO's convention).
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "body/camera.hpp"
#include "body/model.hpp"

namespace vitruvian::pose {

constexpr int kCocoKeypointCount = 17;

/// COCO-17 indices of the points the upper-body model carries.
namespace coco {
constexpr int kNose = 0, kLeftEye = 1, kRightEye = 2, kLeftEar = 3, kRightEar = 4,
              kLeftShoulder = 5, kRightShoulder = 6, kLeftElbow = 7, kRightElbow = 8,
              kLeftWrist = 9, kRightWrist = 10, kLeftHip = 11, kRightHip = 12;
}

/// COCO-17 names in their order (nose, left_eye, ..., right_ankle); "?" out of range.
const char* coco_keypoint_name(int index);

/// Coordinates beyond this many pixels from the origin are refused as corrupt
/// (no camera has a frame 100 000 px wide).
constexpr double kMaxKeypointPx = 1e5;

struct Keypoints2D {
  std::array<Eigen::Vector2d, kCocoKeypointCount> px{};
  std::array<double, kCocoKeypointCount> confidence{};  ///< [0, 1]; 0: not seen
  /// Seen with at least this confidence (and finite).
  bool seen(int i, double min_confidence) const {
    return confidence[static_cast<std::size_t>(i)] >= min_confidence &&
           confidence[static_cast<std::size_t>(i)] > 0 &&
           !px[static_cast<std::size_t>(i)].hasNaN();
  }
};

/// A keypoint file's frames; `keypoints[i]` is empty where nobody was found.
struct KeypointSequence {
  std::string format = "coco-17";
  int width = 0, height = 0;  ///< the frame size the file states, 0 when it does not
  std::string source;         ///< the estimator, when the file says
  std::vector<int> frames;    ///< ascending
  std::vector<std::optional<Keypoints2D>> keypoints;
  /// The entry of frame `frame`, or nullptr when the file has no such frame
  /// (an empty optional when it has the frame with nobody in it).
  const std::optional<Keypoints2D>* at(int frame) const;
};

/// Reads any of the formats above. `frame_width`/`frame_height` (0: unknown)
/// scale normalised MediaPipe coordinates when the file states no size.
/// Throws FileError naming the file (and line) for anything malformed:
/// not COCO-17, non-numeric or non-finite values, coordinates beyond
/// kMaxKeypointPx, confidences outside [0, 2] (COCO's visibility flags),
/// frames out of order or repeated.
KeypointSequence read_keypoint_sequence(const std::filesystem::path& path, int frame_width = 0,
                                        int frame_height = 0);

/// The keypoints of one frame of such a file (`frame` < 0: the first frame
/// in which somebody was found). FileError when the file has no such frame.
Keypoints2D read_keypoints(const std::filesystem::path& path, int frame = -1);

/// Where a COCO keypoint sits on `model`: a point in a limb's frame (mm;
/// the person's right is -x, the front -z). Knees and ankles: nowhere. The
/// hips follow the torso's width at its base.
struct KeypointAnchor {
  body::LimbId limb;
  Eigen::Vector3d local;
  bool torso;  ///< fixed by the torso's pose alone (head, shoulders, hips)
};
std::optional<KeypointAnchor> keypoint_anchor(int index, const body::BodyModel& model);

/// The COCO-17 keypoints a pose projects to (confidence 1, 0 for the legs
/// and for points behind the camera).
Keypoints2D project_keypoints(const body::BodyModel& model, const body::Camera& camera,
                              const body::State& pose);

}  // namespace vitruvian::pose
