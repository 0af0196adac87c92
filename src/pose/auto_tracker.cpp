#include "pose/auto_tracker.hpp"

#include <chrono>
#include <opencv2/imgproc.hpp>

#include "body/kinematics.hpp"
#include "body/projection.hpp"
#include "core/enum_names.hpp"
#include "core/error.hpp"

namespace vitruvian::pose {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

}  // namespace

const char* track_status_name(TrackStatus s) {
  static constexpr EnumNames<TrackStatus, 3> kNames{{{TrackStatus::kSearching, "searching"},
                                                     {TrackStatus::kTracking, "tracking"},
                                                     {TrackStatus::kLost, "lost"}}};
  return enum_name(kNames, s);
}

void AutoTrackerOptions::check() const {
  init.check();
  require(recovery_interval >= 1, "auto.recovery_interval", "must be >= 1");
  require(full_search_interval >= 1, "auto.full_search_interval", "must be >= 1");
  require(lost_after >= 1, "auto.lost_after", "must be >= 1");
  require(min_head_skin >= 0 && min_head_skin <= 1, "auto.min_head_skin", "must lie in [0, 1]");
  require(confirm_frames >= 1, "auto.confirm_frames", "must be >= 1");
  require(search_after_lost >= 0, "auto.search_after_lost", "must be >= 0");
  require(std::isfinite(restart_distance) && restart_distance > 0, "auto.restart_distance",
          "must be > 0");
}

AutoTracker::AutoTracker(body::BodyModel model, body::Camera camera, TrackerOptions tracker,
                         AutoTrackerOptions options, bool automatic)
    : model_(std::move(model)),
      camera_(std::move(camera)),
      tracker_options_((tracker.check(), tracker)),
      options_((options.check(), options)) {
  if (automatic) {
    AutoInitOptions init = options_.init;
    init.seed = tracker_options_.seed;
    init_ = std::make_unique<AutoInitializer>(model_, camera_, init);
  }
}

void AutoTracker::start(const body::State& pose, const cv::Mat& frame,
                        const imaging::FeatureMaps* maps) {
  tracker_ = std::make_unique<PoseTracker>(model_, camera_, tracker_options_);
  tracker_->initialize(pose, frame, maps);
  last_ = pose;
  status_ = TrackStatus::kTracking;
  misses_ = lost_frames_ = far_faces_ = 0;
}

void AutoTracker::restart(const InitialDensity& density, const cv::Mat& frame) {
  // The start pose fitted to the frame's edges, ridges and skin (no colours
  // learned yet), then all particles at it: the density's spread in depth
  // (5.5.3: "it covers a wider range in the depth direction") would let the
  // first frame's cues pick a depth the face's size has ruled out.
  const imaging::FeatureMaps maps(frame, tracker_options_.features);
  const cv::Mat skin_mask = density.skin.widened(options_.init.hand_skin_spread).segment(frame);
  CueParameters cues = tracker_options_.cues;
  cues.torso_top_points = std::max(cues.torso_top_points, options_.init.shoulder_line_points);
  PoseLikelihood bare(model_, camera_, cues);
  bare.set_frame(&maps, &skin_mask);
  AutoInitOptions init = options_.init;
  init.seed = tracker_options_.seed;
  start(fit_start_pose(bare, density, init), frame, &maps);
}

cv::Rect AutoTracker::face_box(const body::State& pose) const {
  const auto posed = body::forward_kinematics(model_, pose);
  const Eigen::Vector2d c =
      camera_.project(posed.to_world(body::LimbId::kHead, AutoInitializer::face_point()));
  const double w = expected_face_px(posed);
  if (!c.allFinite() || !std::isfinite(w)) return {};
  return {int(std::lround(c.x() - w / 2)), int(std::lround(c.y() - w / 2)),
          std::max(1, int(std::lround(w))), std::max(1, int(std::lround(w)))};
}

double AutoTracker::expected_face_px(const body::PosedBody& posed) const {
  const Eigen::Vector3d face = posed.to_world(body::LimbId::kHead, AutoInitializer::face_point());
  return init_->face_width_px(camera_.to_camera(face).z());
}

bool AutoTracker::head_shows_person(const cv::Mat& frame, const cv::Mat& search,
                                    const body::State& pose, bool* face_seen) const {
  const auto posed = body::forward_kinematics(model_, pose);
  const auto polys = body::project_limbs(model_, posed, camera_);
  const auto& head = polys[static_cast<std::size_t>(body::LimbId::kHead)];
  std::vector<cv::Point> pts;
  for (int k : {0, 1, 3, 2})
    pts.emplace_back(int(std::lround(head.corners[static_cast<std::size_t>(k)].x())),
                     int(std::lround(head.corners[static_cast<std::size_t>(k)].y())));
  const cv::Rect box = cv::boundingRect(pts) & cv::Rect(0, 0, frame.cols, frame.rows);
  if (box.area() < 16) {  // the head left the frame
    *face_seen = false;
    return false;
  }
  // Skin where the head is (a turned or bowed head still shows some): cheap,
  // so asked first; the face search near the head only when it fails.
  *face_seen = false;
  const cv::Mat& skin = tracker_->skin_mask();
  if (!skin.empty()) {
    cv::Mat mask(box.size(), CV_8U, cv::Scalar(0));
    std::vector<cv::Point> local;
    for (const auto& p : pts) local.emplace_back(p.x - box.x, p.y - box.y);
    cv::fillConvexPoly(mask, local, cv::Scalar(1));
    const double area = cv::countNonZero(mask);
    cv::Mat both;
    cv::bitwise_and(mask, skin(box), both);
    if (area > 0 && cv::countNonZero(both) >= options_.min_head_skin * area) return true;
  }
  if (!init_) return skin.empty();
  // A face near the head: the search region is the head's box grown by half.
  const int gx = box.width / 2, gy = box.height / 2;
  const cv::Rect roi(box.x - gx, box.y - gy, box.width + 2 * gx, box.height + 2 * gy);
  *face_seen = !init_->faces(frame, search, roi, expected_face_px(posed)).empty();
  return *face_seen;
}

void AutoTracker::search(const cv::Mat& frame, const cv::Mat& search, int f,
                         AutoTrackedFrame& out) {
  const auto t0 = Clock::now();
  // A face confirmed by eyes or the LBP cascade starts at once; one trusted
  // by its skin colour alone must be found again, in place, in one of the
  // next confirm_frames frames (a face-like pattern on a skin-coloured
  // curtain rarely holds still).
  // A face seen in the last frames is looked for again in place, at its
  // size, first; the whole frame only where none is found again.
  // Lost, the person is most likely where the head was: near it every
  // frame, the whole frame every recovery_interval frames (a 1280x720
  // search each frame would hold a lost track far below real time).
  const bool lost = status_ == TrackStatus::kLost;
  std::vector<imaging::Face> faces;
  std::vector<cv::Rect> near_of = std::move(hints_), searched;
  hints_.clear();
  if (const cv::Rect head = lost ? face_box(last_) : cv::Rect(); head.area() > 0)
    near_of.push_back(head);
  for (const auto& [c, seen] : candidates_) near_of.push_back(c);
  // (An empty box would search the whole frame: faces() reads it as no region.)
  std::erase_if(near_of, [](const cv::Rect& r) { return r.area() <= 0; });
  for (const cv::Rect& c : near_of) {
    if (std::any_of(searched.begin(), searched.end(),
                    [&](const cv::Rect& r) { return (r & c).area() > 0.3 * c.area(); }))
      continue;
    searched.push_back(c);
    const cv::Rect near(c.x - c.width / 2, c.y - c.height / 2, 2 * c.width, 2 * c.height);
    for (const auto& face : init_->faces(frame, search, near, c.width))
      if ((face.box & c).area() > 0.3 * face.box.area()) faces.push_back(face);
  }
  if (faces.empty() && (!lost || f % options_.recovery_interval == 0))
    faces = init_->faces(frame, search);
  const imaging::Face* chosen = nullptr;
  for (const auto& face : faces) {
    bool again = face.eyes > 0 || face.confirmed_by_lbp;
    for (const auto& [c, seen] : candidates_)
      again = again || (face.box & c).area() > 0.3 * face.box.area();
    if (again) {
      chosen = &face;
      break;
    }
  }
  std::erase_if(candidates_,
                [&](const auto& c) { return f - c.second >= options_.confirm_frames; });
  for (const auto& face : faces) candidates_.emplace_back(face.box, f);
  InitialDensity d;
  if (chosen) d = init_->estimate_from_face(frame, *chosen);
  out.ms_init = ms_since(t0);
  if (d.found) {
    out.face_seen = true;
    density_ = std::move(d);
    restart(density_, frame);
    out.started = true;
    candidates_.clear();
  } else if (status_ == TrackStatus::kLost && ++lost_frames_ > options_.search_after_lost) {
    status_ = TrackStatus::kSearching;
  }
}

void AutoTracker::recover(const cv::Mat& frame, const cv::Mat& search, int f,
                          AutoTrackedFrame& out) {
  // The whole frame now and then, and often while the head shows no face.
  const bool full = f % options_.full_search_interval == 0 ||
                    (misses_ > 0 && f % options_.recovery_interval == 0);
  if (!full && f % options_.recovery_interval != 0) return;
  const auto t0 = Clock::now();
  const auto posed = body::forward_kinematics(model_, last_);
  const Eigen::Vector2d head =
      camera_.project(posed.to_world(body::LimbId::kHead, AutoInitializer::face_point()));
  // Near the head: a region of about four head heights around it.
  const auto polys = body::project_limbs(model_, posed, camera_);
  const double h =
      std::max(8.0, polys[static_cast<std::size_t>(body::LimbId::kHead)].axis_length());
  const cv::Rect near(int(head.x() - 2 * h), int(head.y() - 2 * h), int(4 * h), int(4 * h));
  InitialDensity d =
      init_->estimate(frame, search, full ? cv::Rect() : near, expected_face_px(posed));
  out.ms_init += ms_since(t0);
  if (!d.found) return;
  const Eigen::Vector2d face(d.face.box.x + 0.5 * d.face.box.width,
                             d.face.box.y + 0.5 * d.face.box.height);
  const bool far = !((head - face).norm() < options_.restart_distance * d.face.box.width);
  far_faces_ = far ? far_faces_ + 1 : 0;
  density_ = std::move(d);
  if (far && (far_faces_ >= 2 || misses_ > 0)) {  // the track holds no face: move to this one
    restart(density_, frame);
    out.started = true;
  } else if (!far) {
    tracker_->set_recovery_poses({density_.best});
  }
}

AutoTrackedFrame AutoTracker::step(const cv::Mat& frame, const cv::Mat& original) {
  const cv::Mat& search_in = original.empty() ? frame : original;
  AutoTrackedFrame out;
  const int f = frame_++;
  // Searching (and lost): look for a trusted face in the whole frame.
  if (status_ != TrackStatus::kTracking) {
    if (!init_) {
      if (!tracker_) throw std::logic_error("AutoTracker: start() first, or make it automatic");
    } else {
      search(frame, search_in, f, out);
    }
    if (status_ != TrackStatus::kTracking) {
      out.status = status_;
      return out;
    }
  }
  // Tracking: every recovery_interval frames the initial density's best pose
  // enters as recovery particles (Eq. 5.33); a face far from the head twice
  // in a row restarts the tracker there.
  if (init_ && !out.started) recover(frame, search_in, f, out);
  TrackedFrame r = tracker_->track(frame);
  last_ = r.pose;
  bool face = false;
  const auto th = Clock::now();
  const bool person = head_shows_person(frame, search_in, r.pose, &face);
  out.ms_init += ms_since(th);  // a face search near the head where it shows no skin
  out.face_seen = face;
  misses_ = person || !init_ ? 0 : misses_ + 1;  // without a face search: never lost
  if (misses_ >= options_.lost_after) {
    status_ = TrackStatus::kLost;
    lost_frames_ = 0;
    out.status = status_;
    return out;
  }
  out.status = TrackStatus::kTracking;
  out.tracked = std::move(r);
  return out;
}

}  // namespace vitruvian::pose
