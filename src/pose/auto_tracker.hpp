// A person tracker that starts by itself and says what it knows (thesis 5.5,
// Fig. 5.24): it searches frames for a trusted face until the initial
// density of auto_init.hpp gives a start pose, tracks with the kernel
// particle filter, draws recovery particles from the current initial density
// (Eq. 5.33) whenever the face is seen, and notices when the person is gone
// (neither a face nor skin where the head should be) to search again.
//
// Each frame ends in one of three states:
//   searching  no person is being tracked (before the first start, and again
//              once a lost person has not come back for `search_after_lost` frames);
//   tracking   a pose is reported;
//   lost       the person just left or hid: no pose is reported while the
//              tracker waits for them to reappear where they were.
#pragma once

#include <memory>
#include <optional>

#include "pose/auto_init.hpp"
#include "pose/tracker.hpp"

namespace vitruvian::pose {

enum class TrackStatus { kSearching, kTracking, kLost };
/// "searching", "tracking", "lost".
const char* track_status_name(TrackStatus status);

struct AutoTrackerOptions {
  AutoInitOptions init{};
  /// Frames between two searches of the initial density near the tracked
  /// head while tracking (>= 1): its recovery particles (Eq. 5.33) enter on
  /// those frames. A search costs some 20-50 ms on two cores (the face near
  /// the head, the hands, the reduced KPF): every tenth frame is a few ms a frame.
  /// Lost, the search looks near the lost head every frame and at the whole
  /// frame every recovery_interval frames.
  int recovery_interval = 10;
  /// Frames between two searches of the whole frame while tracking (>= 1),
  /// which notice a face away from the tracked head (see restart_distance).
  /// A whole 1280 x 720 frame costs some 100-300 ms on two cores.
  int full_search_interval = 60;
  /// Frames in a row without a face near the head and without skin on the
  /// head's region after which the person counts as lost (>= 1): a second at
  /// 15-30 fps rides out a turned head or a hand over the face.
  int lost_after = 10;
  /// The head region counts as showing skin when this share of its pixels is
  /// skin-coloured, in [0, 1]. A frontal face fills about half of the head's
  /// outline (hair, neck and background the rest); 0.1 still holds a face
  /// in profile.
  double min_head_skin = 0.1;
  /// A small face (trusted by its skin colour alone, too small for eyes)
  /// starts the tracker when it is found again, in place, within this many
  /// frames (>= 1): the cascades miss a 30 px face now and then.
  int confirm_frames = 5;
  /// Frames lost after which the tracker gives up the person and searches
  /// the whole frame on every frame again (>= 0); before, a face found near
  /// the lost head restarts at once, one elsewhere within recovery_interval
  /// frames.
  int search_after_lost = 30;
  /// A trusted face this many face widths away from the tracked head, twice
  /// in a row, restarts the tracker on it (> 0): the track has latched onto
  /// something else.
  double restart_distance = 1.5;
  void check() const;
};

struct AutoTrackedFrame {
  TrackStatus status = TrackStatus::kSearching;
  std::optional<TrackedFrame> tracked;  ///< set when status is tracking
  /// A trusted face was found near the head (searched only when the head's
  /// region shows no skin) or, while searching, anywhere.
  bool face_seen = false;
  bool started = false;  ///< the tracker (re)started on this frame
  double ms_init = 0.0;  ///< face search and initial density
};

class AutoTracker {
 public:
  /// `automatic`: search for the person (needs the face cascades); otherwise
  /// start() must give the first pose and the tracker never searches.
  AutoTracker(body::BodyModel model, body::Camera camera, TrackerOptions tracker,
              AutoTrackerOptions options, bool automatic);

  /// Starts tracking at a known pose in `frame` (an init file): status tracking.
  void start(const body::State& pose, const cv::Mat& frame) { start(pose, frame, nullptr); }
  /// One frame: search, start, track, or notice the loss. `original`, when
  /// given, is the same frame at a higher resolution (the input before it
  /// was brought to the working size), for the face search.
  AutoTrackedFrame step(const cv::Mat& frame, const cv::Mat& original = cv::Mat());
  /// Faces (boxes in the frames' pixels) that a search of the first frame
  /// found already (VideoRun's probe for the working size): the next search
  /// looks near them first, at their size, before the whole frame. Only
  /// where to look: a face trusted by its skin alone still needs a second
  /// frame.
  void look_first_at(std::vector<cv::Rect> boxes) { hints_ = std::move(boxes); }

  TrackStatus status() const { return status_; }
  /// The pose tracker (null before the first start).
  const PoseTracker* tracker() const { return tracker_.get(); }
  /// The initial density of the last search (empty before one).
  const InitialDensity& last_density() const { return density_; }

 private:
  bool head_shows_person(const cv::Mat& frame, const cv::Mat& search, const body::State& pose,
                         bool* face_seen) const;
  /// The face box's width (frame px) that the posed head would show: the
  /// face searches near a tracked person look at that size only.
  double expected_face_px(const body::PosedBody& posed) const;
  /// The face box (frame px) that the posed head would show.
  cv::Rect face_box(const body::State& pose) const;
  void restart(const InitialDensity& density, const cv::Mat& frame);
  /// start() with the frame's feature maps, when computed already.
  void start(const body::State& pose, const cv::Mat& frame, const imaging::FeatureMaps* maps);
  /// A searching or lost frame: a trusted face (re)starts the tracker.
  void search(const cv::Mat& frame, const cv::Mat& search, int f, AutoTrackedFrame& out);
  /// A tracked frame, every recovery_interval frames: the initial density
  /// near the head (or in the whole frame) gives recovery poses or a restart.
  void recover(const cv::Mat& frame, const cv::Mat& search, int f, AutoTrackedFrame& out);

  body::BodyModel model_;
  body::Camera camera_;
  TrackerOptions tracker_options_;
  AutoTrackerOptions options_;
  std::unique_ptr<AutoInitializer> init_;
  std::unique_ptr<PoseTracker> tracker_;
  InitialDensity density_;
  TrackStatus status_ = TrackStatus::kSearching;
  int frame_ = 0, misses_ = 0, lost_frames_ = 0, far_faces_ = 0;
  /// The faces of the last confirm_frames search frames: one trusted by its
  /// skin colour alone starts the tracker when it is found again, in place.
  std::vector<std::pair<cv::Rect, int>> candidates_;  ///< box, frame
  std::vector<cv::Rect> hints_;  ///< look_first_at's boxes, for the next search
  body::State last_ = body::State::Zero();
};

}  // namespace vitruvian::pose
