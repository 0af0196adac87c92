// Tracking a whole input (video file, image folder, camera) the way a user
// runs it: frames read and brought to the working size (large inputs are
// tracked at, by default, 640 px on the longer side; faces are searched at up
// to 1280 px, where a person across a room still shows a 30 px face), the
// start from a known pose, from 2D keypoints (with the person's proportions,
// keypoint_init.hpp) or automatic (auto_tracker.hpp), and results in the
// input's pixels. `vitruvian track` and `vitruvian bench real` both run this.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "io/frame_source.hpp"
#include "pose/auto_tracker.hpp"
#include "pose/keypoint_init.hpp"

namespace vitruvian::pose {

struct VideoRunOptions {
  TrackerOptions tracker{};
  AutoTrackerOptions automatic{};
  KeypointFitOptions keypoint_fit{};
  /// The longer side (px) that larger inputs are tracked at; 0: the input's
  /// size. 640: the tracker's speed figures are for 640 x 480, and a person
  /// filling a 1080p frame keeps limbs 10-40 px wide there.
  int working_size = 640;
  /// A person the start shows small (shoulders under this many px at the
  /// working size) is tracked at a larger working size, up to
  /// max_working_size and the input's own: with shoulders 25 px wide a
  /// forearm is 4 px, at the edge of what the edge and ridge cues resolve
  /// (ntu-drink, 1080p at 640: 0.31 shoulder widths on the arms from the
  /// reference; at 1280: 0.26). The cost follows the person's region
  /// (TrackerOptions::person_region), not the frame. 0: off. A keypoint or
  /// pose start knows the shoulders; an automatic one (start_automatically)
  /// judges them from the first frame's largest face and the model's
  /// shoulders-to-face ratio, which is wider than most real people's (1.9
  /// face boxes; 1.4 and 1.6 on the two real dev clips), hence 70 and not
  /// less: at 50 ntu-drink's automatic start tracked at 960 px, 0.38 shoulder
  /// widths on the arms, at 1280 0.32 (seeds 1-5).
  double person_width_px = 70.0;
  int max_working_size = 1280;
  int start_frame = 0;  ///< the input's frames before this one are skipped (files)
  int max_frames = 0;   ///< stop after this many frames; 0: the whole input
  /// Horizontal field of view (degrees, ]5, 170[) of an uncalibrated camera:
  /// 58 is a typical webcam's.
  double fov_deg = 58.0;
  void check() const;
};

/// One frame as run() hands it over: the input frame (input size) and its result.
struct VideoFrame {
  int index = 0;  ///< in the input
  const cv::Mat* input = nullptr;
  const AutoTrackedFrame* result = nullptr;
  const PoseTracker* tracker = nullptr;  ///< null before the first start
  /// The body model this frame was tracked with: the start's, or the one the
  /// body-size adaptation ([size]) has reached. Poses are projected with it.
  const body::BodyModel* model = nullptr;
};

/// What a run did (Ceres-style: prints itself).
struct VideoRunSummary {
  int frames = 0, tracking = 0, searching = 0, lost = 0, starts = 0;
  int first_lock = -1;     ///< the first tracking frame of the input, -1: none
  double ms_track = 0.0;   ///< the tracker's milliseconds, over the tracked frames
  double ms_search = 0.0;  ///< face search and initial densities, over all frames
  double ms_wall = 0.0;    ///< everything, reading and resizing included
  int tracked_steps = 0;   ///< frames the tracker stepped (a given start's frame is not)
  /// "102 tracking, 1 searching, 0 lost, 1 start(s); first lock at frame 1; 22.4 ms ..."
  std::string brief_report() const;
};

class VideoRun {
 public:
  /// Opens the input (io::open_frames), skips to the start frame and reads it;
  /// `camera` (else one of fov_deg) must match the input's size.
  VideoRun(const std::string& input, body::BodyModel model, VideoRunOptions options,
           std::optional<body::Camera> camera = std::nullopt);

  /// Starts at a pose of the first frame (an init file); the model may be the
  /// person's (adapted proportions).
  void start_at(const body::State& pose);
  /// Fits the start to 2D keypoints of the first frame (input pixels) with
  /// the person's proportions, and tracks with that model.
  KeypointFit start_from_keypoints(const Keypoints2D& input_px);
  /// Without a start_* call, the run starts by itself (needs the cascades).
  /// For a run that starts by itself (no start_at, no start_from_keypoints):
  /// the working size for the first frame's largest trusted face
  /// (VideoRunOptions::person_width_px); nobody found keeps it. Call before
  /// run(); FileError when the face cascades are missing.
  void start_automatically();
  /// `on_frame` sees every frame; returning false stops the run.
  VideoRunSummary run(const std::function<bool(const VideoFrame&)>& on_frame = {});

  const body::BodyModel& model() const { return model_; }
  const body::Camera& camera() const { return camera_; }    ///< the input's
  const body::Camera& working() const { return working_; }  ///< at the working size
  cv::Size working_size() const { return working_size_; }
  const cv::Mat& first_frame() const { return first_; }
  double fps() const { return source_->fps() > 0 ? source_->fps() : 15.0; }
  int frame_count() const { return source_->count(); }  ///< -1: unknown (camera)
  std::string describe() const { return source_->describe(); }
  /// Why the input ended early, once run() returned (io::FrameSource::ended_early).
  std::string ended_early() const { return source_->ended_early(); }
  const VideoRunOptions& options() const { return options_; }

 private:
  cv::Mat resized(const cv::Mat& frame, cv::Size size) const;
  /// The working size for a person whose shoulders are `shoulder_px` apart
  /// in the input (VideoRunOptions::person_width_px).
  void size_for_person(double shoulder_px);

  std::string input_;
  body::BodyModel model_;
  VideoRunOptions options_;
  std::unique_ptr<io::FrameSource> source_;
  cv::Mat first_;
  body::Camera camera_, working_;
  cv::Size working_size_;
  std::optional<body::State> start_;
  /// The automatic start's faces in the first frame (input px), where the
  /// tracker's first search looks first.
  std::vector<cv::Rect> first_faces_;
};

}  // namespace vitruvian::pose
