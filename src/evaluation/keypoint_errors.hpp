// 2D evaluation against reference keypoints (real footage, where no 3D truth
// exists): per frame and joint, the pixel distance between the tracker's
// projected keypoints and a reference's (a modern 2D estimator's), also in
// shoulder widths of the reference in that frame, which makes clips of any
// size and distance comparable. The thesis' own 2D measure (Table 6.9, RMSE
// of head and hands in pixels) is pose_errors.hpp's; this one follows the
// reference keypoints users have.
#pragma once

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "pose/keypoints.hpp"

namespace vitruvian::evaluation {

/// The joints compared: the head (the mean of the face points both sides
/// have: nose, eyes, ears), shoulders, elbows and wrists.
constexpr int kKeypointJointCount = 7;
namespace keypoint_joint {
constexpr int kHead = 0, kShoulderRight = 1, kShoulderLeft = 2, kElbowRight = 3, kElbowLeft = 4,
              kWristRight = 5, kWristLeft = 6;
}
const char* keypoint_joint_name(int joint);

struct KeypointErrorOptions {
  /// Reference points below this confidence are not scored (an estimator's
  /// guess at a hidden or blurred point). [0, 1]; 0.3 keeps what both dev
  /// references mark as seen and drops their guesses at points outside the frame.
  double min_confidence = 0.3;
  /// An arm error (mean over elbows and wrists) below this many shoulder
  /// widths counts as a frame tracked; 0.5 is about half a forearm's length.
  double arm_threshold = 0.5;
  /// Frames before this one are not scored (e.g. a run started later). >= 0.
  int first_frame = 0;
  void check() const;
};

struct KeypointErrors {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  /// Frames scored: the reference sees a person with both shoulders there.
  std::vector<int> frames;
  /// Per scored frame and joint; NaN where either side lacks the point.
  std::vector<std::array<double, kKeypointJointCount>> per_frame_px, per_frame_sw;
  /// Per scored frame: the mean over the elbows and wrists scored (NaN: none,
  /// or no estimate in that frame).
  std::vector<double> arms_sw;
  std::vector<double> shoulder_width_px;  ///< the reference's, per scored frame
  /// Means over the frames where both sides have the joint.
  std::array<double, kKeypointJointCount> mean_px{}, mean_sw{};
  double arms_px = kNaN, arms_sw_mean = kNaN;  ///< the mean arm error over frames with one
  /// Share of the scored frames whose arm error is under the threshold (a
  /// frame without an estimate counts as not under).
  double share_arms_under = kNaN;
  double arm_threshold = 0.5;
  int frames_reference = 0;  ///< frames of the reference that show a person with both shoulders
  int frames_estimated = 0;  ///< of those, frames the estimate has a person in
  int frames_missing = 0;    ///< of those, frames without an estimate (searching, lost, absent)
  int frames_spurious = 0;   ///< frames with an estimate where the reference sees nobody
  /// One line: "arms 0.21 sw (4.3 px), 93 % of 41 frames under 0.5 sw, ...".
  std::string brief_report() const;
};

/// Compares `estimate` with `reference` frame by frame (by frame number).
KeypointErrors evaluate_keypoints(const pose::KeypointSequence& reference,
                                  const pose::KeypointSequence& estimate,
                                  const KeypointErrorOptions& options = {});

}  // namespace vitruvian::evaluation
